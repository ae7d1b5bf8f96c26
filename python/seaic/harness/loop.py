"""The closed loop every arm experiment runs: the controller, the independent monitor and the simulated arm, one
period at a time."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np


@dataclass
class LoopStep:
    """What one period of the loop saw and did (handed to ``record``)."""

    k: int  #: the period's index
    t: float  #: its time, s (k · period)
    q: np.ndarray  #: the measured joint positions, rad
    qd: np.ndarray  #: the measured joint velocities, rad/s
    tau: np.ndarray  #: the torque sent, N m (gravity compensation included)
    reference: np.ndarray  #: H_v^0(t), 4×4, base frame
    external_force: np.ndarray  #: the force the simulator applies at the TCP this period, N, base frame
    clean: bool  #: the monitor saw no violation at this sample (True without a monitor)


def closed_loop(
    sim,
    ctrl,
    steps: int,
    period: float,
    reference: Callable[[float], np.ndarray],
    record: Callable[[LoopStep], None],
    monitor=None,
    before: Optional[Callable[[int, float], Any]] = None,
    torque_filter: Optional[Callable[[int, np.ndarray, np.ndarray, np.ndarray], np.ndarray]] = None,
    progress=None,
) -> float:
    """Runs ``steps`` periods of ``period`` s; each period k, at t = k · period:

    1. ``before(k, t)``: the experiment's schedule (limits switched, forces at the tip, a stop requested);
    2. the reference ``reference(t)`` to the controller and the arm's measured q, q̇ from the simulator;
    3. τ = ``ctrl.step(q, q̇)``, through ``torque_filter(k, τ, q, q̇)`` when given (a test double between the
       controller and the drive: what it returns is what is sent);
    4. the independent ``monitor`` (when given) on what was measured and sent, with the spring energy the controller
       reports;
    5. ``record(step)`` with what this period saw and did (``LoopStep``);
    6. the simulator advances one period with τ and the force at the TCP.

    ``progress`` (a tqdm bar, or None) is advanced once per period. The simulator and the controller are reset by
    the caller. Returns the loop's wall time, s.
    """
    wall0 = time.perf_counter()
    for k in range(steps):
        t = k * period
        if before is not None:
            before(k, t)
        q, qd = sim.joint_state()
        H = reference(t)
        ctrl.set_reference(H)
        tau = ctrl.step(q, qd)
        if torque_filter is not None:
            tau = np.asarray(torque_filter(k, tau.copy(), q, qd), dtype=float)
        clean = True
        if monitor is not None:
            clean = monitor.update(t, q, qd, tau, ctrl.telemetry.potential_energy)
        f_ext = sim.external_force()
        record(LoopStep(k, t, q, qd, tau, H, f_ext, clean))
        sim.step(tau, external_force=f_ext)
        if progress is not None:
            progress.update(1)
    return time.perf_counter() - wall0
