"""The paper's experiments (Section V) in PyBullet, and the 1-DOF case.

- ``comanipulation``: Fig. 7. Reference (30), the gains of Section V, three parts of equal length: limits
  off; limits on; limits on while a simulated hand pushes the end effector in changing directions.
- ``tanks``: Fig. 8. Limits on (after an initialisation phase with them off, as in the figure), a force of
  −10 N along the base y axis at the tool tip for 1 s from t = 15 s, tanks starting at 12 J.
- ``onedof``: the 1-DOF controller (eqs. 1-5, 24-26) on a mass, with reference steps and a push that make
  both limits and the tank act.

Each returns an ``ExperimentResult`` (time series, parts, summary); ``write_outputs`` writes the CSV, the
PNG plots and ``summary.json``.

Choices, documented here and in the README: the initial joint configuration is the well-conditioned
"elbow-low" inverse-kinematics solution [0, 101.29, 0, 81.86, 0, 70.57, 0] deg, which puts the flange exactly on
the reference at t = 0;
the simulated arm carries the drives' reflected rotor inertia (``seaic.robots.LWR4_DRIVE_INERTIA``, scaled by
``drive_inertia_scale``) because the paper's damping of 50 N m s/rad on the bare links is unstable at
1 kHz (b·Δt/I ≈ 700 on the last joint); the controller's model is the links only, as in the paper (its KDL
chain came from the URDF of the links), so its kinetic energy does not include the drives.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Union

import numpy as np

import seaic

from . import _core, robots
from .robots import ELBOW_LOW, LWR4_DRIVE_INERTIA  # noqa: F401  (ELBOW_LOW: re-exported, as before)
from .sim import Hand, Simulation, SimulationConfig

#: Reference (30): p = [−0.6, 0.3 sin(2πt/T), 0.6] m in the base frame, R = R_y(−90°), T = 4 s.
REFERENCE_PERIOD = 4.0

#: Fig. 7's tracking errors on the real robot: (mean, SD) of ‖e_t‖ (m) and ‖e_o‖ (rad) per part.
PAPER_FIG7 = {
    "limits off": {"position_error": (0.0220, 0.0076), "orientation_error": (0.2790, 0.1619)},
    "limits on": {"position_error": (0.0293, 0.084), "orientation_error": (0.2985, 0.1548)},
    "limits on + hand": {"position_error": (0.0795, 0.1143), "orientation_error": (0.3216, 0.1645)},
}
PAPER_LIMITS = {"E_max": 1.0, "P_max": 2.0, "tank_initial_energy": 12.0}


def paper_reference(t: float) -> np.ndarray:
    """H_v^0(t) of eq. (30), 4×4 (seaic/lwr4.hpp's, the one definition)."""
    return np.asarray(_core.lwr4_paper_reference(t))


@dataclass
class ExperimentResult:
    name: str
    columns: dict[str, np.ndarray]  #: time series, one entry per column
    parts: list[tuple[str, float, float]]  #: (label, start, end), s
    force_window: Optional[tuple[float, float]]  #: (start, end) of the external force pulse, s
    summary: dict = field(default_factory=dict)


class _Recorder:
    """Preallocated columns for a fixed number of steps."""

    def __init__(self, steps: int):
        self.steps = steps
        self.k = 0
        self.data: dict[str, np.ndarray] = {}

    def put(self, name: str, value) -> None:
        arr = self.data.get(name)
        if arr is None:
            value = np.asarray(value)
            arr = np.zeros((self.steps,) + value.shape, dtype=value.dtype if value.dtype == bool else float)
            self.data[name] = arr
        arr[self.k] = value

    def next(self) -> None:
        self.k += 1

    def columns(self) -> dict[str, np.ndarray]:
        return {k: v[: self.k] for k, v in self.data.items()}


def _progress(label: str, steps: int, enabled: bool):
    """A tqdm progress bar on stderr, shown only when asked for and stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(
        total=steps,
        desc=label,
        unit="step",
        unit_scale=True,
        leave=True,
        mininterval=0.5,
        disable=not enabled or not sys.stderr.isatty(),
    )


def _part_stats(cols: dict[str, np.ndarray], parts, settle: float = 0.0) -> dict[str, dict]:
    """Per part: mean and SD of the errors (the arm's ‖e_t‖ and ‖e_o‖, or the 1-DOF |x_d − x|), the largest
    total energy and controller power, the lowest tank."""
    t = cols["time"]
    errors = [("position_error", "m"), ("orientation_error", "rad")]
    out = {}
    for label, start, end in parts:
        m = (t >= start + settle) & (t < end)
        if not np.any(m):
            continue
        stats: dict = {"start_s": start, "end_s": end}
        for name, unit in errors:
            if name in cols:
                stats[f"{name}_mean_{unit}"] = float(np.mean(cols[name][m]))
                stats[f"{name}_sd_{unit}"] = float(np.std(cols[name][m]))
        stats["max_total_energy_J"] = float(np.max(cols["total_energy"][m]))
        stats["max_controller_power_W"] = float(np.max(cols["controller_power"][m]))
        stats["min_tank_energy_J"] = float(np.min(cols["tank_energy"][m]))
        out[label] = stats
    return out


@dataclass
class RunConfig:
    """What every arm experiment can be told. ``params`` None: the robot's gains (for the LWR 4+ the paper's;
    limits switched by the experiment's schedule)."""

    duration: Optional[float] = None  #: s; None: the experiment's default
    #: a preset name (``seaic.robots.names()``) or a ``seaic.robots.Robot`` (e.g. ``robots.from_urdf(...)``)
    robot: Union[str, robots.Robot] = "lwr4"
    drive_inertia_scale: float = 1.0  #: scale of the drives' rotor inertia, in the plant and the model
    #: the simulator: "pybullet" (drives as link tensors, an approximation) or "mujoco" (drives as armature, exact)
    backend: str = "pybullet"
    joint_friction: float = 0.0  #: Coulomb friction in every simulated joint, N m
    gui: bool = False
    progress: bool = False  #: a progress bar on stderr (only when it is a terminal)
    params: Optional[seaic.ControllerParams] = None
    #: A test double between controller and robot: ``torque_filter(step, tau, q, qd) -> tau`` is what is sent.
    torque_filter: Optional[Callable[[int, np.ndarray, np.ndarray, np.ndarray], np.ndarray]] = None
    #: record the simulated arm's own kinetic energy ½ q̇ᵀ M_sim q̇ (drives included) in "plant_kinetic_energy"
    record_plant_energy: bool = False
    #: the tank policy ("per_joint", "shared", "budgeted" or a seaic.TankPolicy); None: the params'
    tank_policy: Union[None, str, seaic.TankPolicy] = None
    tank_budget: Optional[float] = None  #: J (budgeted); None: the params'
    tank_refill_power: Optional[float] = None  #: W (budgeted); None: the params'
    task_energy_window: Optional[float] = None  #: s, the window of task_energy_rate; None: the params'
    #: record every k-th step only (long runs); the controller and the monitor still see every step
    record_every: int = 1


def _config(config: Optional[RunConfig], fields: dict) -> RunConfig:
    cfg = dataclasses.replace(config) if config is not None else RunConfig()
    for key, value in fields.items():
        if not hasattr(cfg, key):
            raise TypeError(f"unexpected keyword argument '{key}'")
        setattr(cfg, key, value)
    return cfg


def lwr4_paper_setup(drive_inertia_scale: float = 1.0):
    """The LWR 4+ of the paper's experiments: ``(model, params, drives)``. The simulated arm carries the drives'
    rotor inertia ``drives`` (kg m²); the controller's model knows it as armature, so that the sampled-data
    damping bound sees the inertia the drives really move, but its energy is the links' only, as in the paper
    (``params.kinetic_energy_includes_armature = False``); ``params`` are the paper's Section V values (no
    posture spring)."""
    drives = [drive_inertia_scale * v for v in LWR4_DRIVE_INERTIA]
    model = seaic.lwr4().with_armature(drives)
    params = seaic.ControllerParams.paper(model.dof)
    params.kinetic_energy_includes_armature = False
    return model, params, drives


@dataclass
class _Setup:
    """One experiment's arm: the controller's model and gains, the simulated drives, the start, the reference."""

    robot: robots.Robot
    model: seaic.RobotModel
    params: seaic.ControllerParams
    drives: list[float]
    reference: Callable[[float], np.ndarray]


def _setup(cfg: RunConfig) -> _Setup:
    from .sim import check_plant_value

    check_plant_value("drive_inertia_scale", cfg.drive_inertia_scale)
    check_plant_value("joint_friction", cfg.joint_friction)
    robot = robots.get(cfg.robot) if isinstance(cfg.robot, str) else cfg.robot
    if robot.name == "lwr4" and robot.absolute_reference:  # the paper's arm, as in the paper
        model, params, drives = lwr4_paper_setup(cfg.drive_inertia_scale)
    else:
        drives = [cfg.drive_inertia_scale * float(v) for v in robot.armature]
        model, params = robot.model.with_armature(drives), robot.params
    params = cfg.params.copy() if cfg.params is not None else params
    for name in ("tank_policy", "tank_budget", "tank_refill_power", "task_energy_window"):
        if getattr(cfg, name) is not None:
            setattr(params, name, getattr(cfg, name))
    params.validate(model.dof)
    return _Setup(robot, model, params, drives, _reference_for(robot, model))


def _reference_for(robot: robots.Robot, model: seaic.RobotModel) -> Callable[[float], np.ndarray]:
    """Reference (30): absolute for the LWR 4+ (its start pose is on it); for any other arm the same motion
    relative to the start pose: the tip's start pose moved by 0.3 sin(2πt/4) m along base y."""
    if robot.absolute_reference:
        return paper_reference
    H0 = model.forward_kinematics(robot.q0)

    def relative(t: float) -> np.ndarray:
        H = H0.copy()
        H[1, 3] += 0.3 * np.sin(2 * np.pi * t / REFERENCE_PERIOD)
        return H

    return relative


def _run_arm(
    name: str, cfg: RunConfig, schedule: Callable[[float], dict], parts, force_window, hand_factory=None
) -> ExperimentResult:
    setup = _setup(cfg)
    ctrl = seaic.Controller(setup.model, setup.params)
    monitor = seaic.EnergyMonitor(setup.model, seaic.MonitorConfig.from_params(setup.params))
    dt = setup.params.period
    assert cfg.duration is not None  # each experiment sets its default
    steps = int(round(cfg.duration / dt))
    every = int(cfg.record_every)
    if every < 1:
        raise ValueError(f"record_every: must be >= 1 (got {cfg.record_every})")
    q0 = setup.robot.q0
    sim = Simulation(
        SimulationConfig.for_model(
            setup.model,
            setup.robot.urdf_path,
            drive_inertia=setup.drives,
            tip_link=setup.robot.tip_link,
            gui=cfg.gui,
            time_step=dt,
            joint_friction=cfg.joint_friction,
            payload=setup.params.payload if setup.params.payload.mass > 0 else None,
            backend=cfg.backend,
        )
    )
    hand = hand_factory(setup.reference) if hand_factory is not None else None
    rec = _Recorder((steps + every - 1) // every)
    try:
        sim.reset(q0)
        ctrl.set_reference(setup.reference(0.0))
        ctrl.reset(q0)
        monitor.reset(q0)
        wall0 = time.perf_counter()
        with _progress(name, steps, cfg.progress) as bar:
            for k in range(steps):
                if cfg.record_plant_energy:
                    q, qd = sim.joint_state()
                    rec.put("plant_kinetic_energy", 0.5 * qd @ sim.mass_matrix(q) @ qd)
                _arm_step(k, k * dt, sim, ctrl, monitor, schedule, setup.reference, hand, cfg.torque_filter, rec, every)
                bar.update(1)
        wall = time.perf_counter() - wall0
    finally:
        sim.close()
    result = ExperimentResult(name, rec.columns(), parts, force_window)
    result.summary = _arm_summary(name, cfg, setup, result, monitor, wall, dt)
    return result


def _arm_step(k, t, sim, ctrl, monitor, schedule, reference, hand, torque_filter, rec, every=1) -> None:
    """One control period: schedule, measurement, controller, monitor, record (every ``every`` steps), plant."""
    phase = schedule(t)
    ctrl.set_energy_limit(phase["energy_limit"])
    ctrl.set_power_limit(phase["power_limit"])
    monitor.arm(phase["energy_limit"], phase["power_limit"])
    sim.set_tip_force(phase.get("tip_force", np.zeros(3)))
    sim.attach_hand(hand if phase.get("hand", False) else None)
    q, qd = sim.joint_state()
    H_ref = reference(t)
    ctrl.set_reference(H_ref)
    tau = ctrl.step(q, qd)
    if torque_filter is not None:
        tau = np.asarray(torque_filter(k, tau.copy(), q, qd), dtype=float)
    tel = ctrl.telemetry_dict()
    clean = monitor.update(t, q, qd, tau, tel["potential_energy"])
    f_ext = sim.external_force()
    if k % every == 0:
        _record_arm(rec, t, phase, q, qd, tau, tel, ctrl, monitor, clean, f_ext, sim, H_ref)
    sim.step(tau, external_force=f_ext)


def _record_arm(rec, t, phase, q, qd, tau, tel, ctrl, monitor, clean, f_ext, sim, H_ref) -> None:
    rec.put("time", t)
    rec.put("part", phase["part"])
    rec.put("q", q)
    rec.put("qd", qd)
    rec.put("tau", tau)
    for key, value in tel.items():
        if key not in ("torque", "fault_code", "tip_pose"):
            rec.put(key, value)
    rec.put("monitor_kinetic_energy", monitor.kinetic_energy)
    rec.put("monitor_delivered_power", monitor.delivered_power)
    rec.put("monitor_tank_ledger", monitor.tank_ledger)
    rec.put("monitor_delivered_energy", monitor.report.delivered_energy)
    rec.put("tank_refilled", ctrl.tank_refilled)
    rec.put("tank_discarded", ctrl.tank_discarded)
    rec.put("budget_spent", ctrl.budget_spent)
    rec.put("monitor_violation", not clean)
    rec.put("external_force", f_ext)
    rec.put("hand_force", sim.last_hand_force)
    rec.put("reference_position", H_ref[:3, 3])
    rec.put("tip_position", tel["tip_pose"][:3, 3])
    rec.next()


def _arm_summary(name, cfg, setup: _Setup, result, monitor, wall, dt) -> dict:
    cols, params = result.columns, setup.params
    return {
        "experiment": name,
        "robot": {
            "name": setup.robot.name,
            "urdf": setup.robot.urdf_path,
            "base_link": setup.model.base_link,
            "tip_link": setup.model.tip_link,
            "q0_rad": np.asarray(setup.robot.q0).tolist(),
            "reference": "eq. (30), absolute" if setup.robot.absolute_reference else "eq. (30) relative to q0's pose",
            "locked_joints": dict(setup.model.locked_joints),
            "lumped_links": list(setup.model.lumped_links),
        },
        "duration_s": cfg.duration,
        "wall_time_s": wall,
        "real_time_factor": cfg.duration / wall if wall > 0 else float("inf"),
        "time_step_s": dt,
        "simulator": cfg.backend,
        "drive_inertia_kgm2": list(setup.drives),
        "joint_friction_Nm": cfg.joint_friction,
        "controller_model": {
            "armature_kgm2": list(setup.drives),
            "kinetic_energy_includes_armature": params.kinetic_energy_includes_armature,
            "payload_kg": params.payload.mass,
        },
        "gains": {
            "K_t": np.asarray(params.K_t).tolist(),
            "K_o": np.asarray(params.K_o).tolist(),
            "K_c": np.asarray(params.K_c).tolist(),
            "B_diag": np.diag(params.B).tolist(),
            "K_q_diag": np.diag(params.K_q).tolist() if params.K_q is not None else [],
            "E_max_J": params.E_max,
            "P_max_W": params.P_max,
            "tank_initial_energy_J": params.tank_initial_energy,
            "tank_epsilon_J": params.tank_epsilon,
        },
        "tanks": _tank_summary(cols, params),
        "parts": _part_stats(cols, result.parts),
        "faults": int(np.sum(cols["fault"])),
        # Each tank against the monitor's ledger: H0 − Σ τ_o·Δq from the torques sent and the measured joints
        # (budgeted: plus the refills; see _tank_balance).
        "tank_balance_error_J": _tank_balance(cols, params),
        "tank_deficit_J": float(cols["total_tank_deficit"][-1]),
        "delivered_energy_J": float(cols["delivered_energy"][-1]),
        "damping_capped_steps": int(np.sum(cols["damping_capped"])),
        "monitor": monitor.report_dict(),
    }


def _tank_balance(cols: dict[str, np.ndarray], params) -> float:
    """The largest error of the tanks' energy balance, J. Per tank H_n = L_n + refilled_n (the monitor's ledger
    L_n = H_n(0) − Σ τ_o,n·Δq_n, capped like a tank; under shared both show the reservoir in every entry);
    budgeted with an upper bound, where the ledger's cap and the tank's differ, the totals
    Σ H = Σ H(0) − Σ τ_o·Δq − discarded + refilled (spent from the budget)."""
    if params.tank_policy == seaic.TankPolicy.budgeted and params.tank_max_energy is not None:
        H0 = float(np.sum(np.broadcast_to(np.asarray(params.tank_initial_energy, float), cols["q"].shape[1:])))
        expected = (
            H0
            - cols["monitor_delivered_energy"]
            - cols["tank_discarded"].sum(axis=1)
            + cols["tank_refilled"].sum(axis=1)
        )
        return float(np.max(np.abs(cols["total_tank_energy"] - expected)))
    return float(np.max(np.abs(cols["tank_energy"] - cols["monitor_tank_ledger"] - cols["tank_refilled"])))


def _tank_summary(cols: dict[str, np.ndarray], params) -> dict:
    """The tanks over the run: the policy and budget, when a tank first reached ε (the arm decouples there:
    law 28 fades its torque), the task's energy rate, what the budget paid."""
    t, depleted = cols["time"], np.any(cols["tank_depleted"], axis=1)
    first = float(t[np.argmax(depleted)]) if np.any(depleted) else None
    policy = params.tank_policy
    return {
        "policy": policy.name,
        "budget_J": params.tank_budget if policy == seaic.TankPolicy.budgeted else None,
        "refill_power_W": params.tank_refill_power if policy == seaic.TankPolicy.budgeted else None,
        "budget_spent_J": float(cols["budget_spent"][-1]),
        "first_depletion_s": first,
        "min_total_tank_energy_J": float(np.min(cols["total_tank_energy"])),
        "final_tank_energy_J": cols["tank_energy"][-1].tolist(),
        "task_energy_rate_final_W": float(cols["task_energy_rate"][-1]),
        "task_energy_window_s": params.task_energy_window,
    }


def verdict(results: list[ExperimentResult]) -> list[str]:
    """One line per broken guarantee (empty: nothing broke), the monitor's violations first in the order they
    began: a monitor violation, a tank balance error above 1e-9 J, a tank deficit, a fault."""
    lines = []
    for r in results:
        s = r.summary
        seen = []
        for kind, what in (
            ("energy", "energy above E_max"),
            ("power", "delivered power above P_max"),
            ("tank", "energy delivered beyond the tanks"),
        ):
            v = s.get("monitor", {}).get(kind)
            if v and v["count"]:
                seen.append(
                    (
                        v["first_step"],
                        f"{r.name}: the monitor saw {what} on {v['count']} steps, first at t = "
                        f"{v['first_time']:.3f} s (step {v['first_step']}), worst {v['worst_excess']:.3g}",
                    )
                )
        lines += [line for _, line in sorted(seen)]
        if not s.get("tank_balance_error_J", 0.0) <= 1e-9:
            lines.append(f"{r.name}: tank balance error {s['tank_balance_error_J']:.3g} J > 1e-9 J")
        if s.get("tank_deficit_J", 0.0) > 0.0:
            lines.append(f"{r.name}: tank deficit {s['tank_deficit_J']:.3g} J")
        if s.get("faults", 0):
            lines.append(f"{r.name}: {s['faults']} faulted steps")
    return lines


def run_comanipulation(config: Optional[RunConfig] = None, **fields) -> ExperimentResult:
    """Fig. 7: three parts of duration/3 each (default 60 s): limits off; limits on; limits on with the hand
    pushing. ``fields`` override RunConfig's."""
    cfg = _config(config, fields)
    cfg.duration = 60.0 if cfg.duration is None else cfg.duration
    duration = cfg.duration
    third = duration / 3.0
    parts = [("limits off", 0.0, third), ("limits on", third, 2 * third), ("limits on + hand", 2 * third, duration)]

    def schedule(t):
        part = 0 if t < third else (1 if t < 2 * third else 2)
        return {"part": part, "energy_limit": part > 0, "power_limit": part > 0, "hand": part == 2}

    def hand_factory(reference):
        return Hand(grasp=_pushing_hand(2 * third, reference), stiffness=300.0, damping=20.0, max_force=40.0)

    result = _run_arm("comanipulation", cfg, schedule, parts, None, hand_factory=hand_factory)
    on_the_papers_arm = result.summary["robot"]["name"] == "lwr4"
    for label, stats in result.summary["parts"].items():
        paper = PAPER_FIG7.get(label) if on_the_papers_arm else None
        if paper:
            stats["paper_position_error_mean_m"], stats["paper_position_error_sd_m"] = paper["position_error"]
            stats["paper_orientation_error_mean_rad"], stats["paper_orientation_error_sd_rad"] = paper[
                "orientation_error"
            ]
    result.summary["paper_note"] = "Fig. 7 ran on the real LWR 4+; the paper gives (mean, SD) of the errors per part."
    result.summary["hand"] = {
        "stiffness_N_per_m": 300.0,
        "damping_Ns_per_m": 20.0,
        "max_force_N": 40.0,
        "push_amplitude_m": PUSH_AMPLITUDE,
        "push_directions_base": [list(map(float, d)) for d in PUSH_DIRECTIONS],
        "push_interval_s": PUSH_INTERVAL,
    }
    return result


#: The simulated person of part 3: the grasp point follows the reference and is pushed, in turn, along
#: each of these base-frame directions for PUSH_INTERVAL seconds (smooth raised-cosine profiles).
PUSH_DIRECTIONS = np.array(
    [[1, 0, 0], [0, 0, -1], [0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, -1, 0], [1, 0, 1], [-1, 1, 0]], dtype=float
)
PUSH_DIRECTIONS /= np.linalg.norm(PUSH_DIRECTIONS, axis=1, keepdims=True)
PUSH_AMPLITUDE = 0.10  # m
PUSH_INTERVAL = 2.0  # s


def _pushing_hand(t_grasp: float, reference: Callable[[float], np.ndarray]) -> Callable[[float], np.ndarray]:
    def grasp(t: float) -> np.ndarray:
        s = max(0.0, t - t_grasp)
        i = int(s // PUSH_INTERVAL)
        phase = (s % PUSH_INTERVAL) / PUSH_INTERVAL
        amplitude = PUSH_AMPLITUDE * 0.5 * (1 - np.cos(2 * np.pi * phase))  # 0 → A → 0 within each push
        return reference(t)[:3, 3] + amplitude * PUSH_DIRECTIONS[i % len(PUSH_DIRECTIONS)]

    return grasp


def run_tanks(
    config: Optional[RunConfig] = None,
    force_start: float = 15.0,
    force_length: float = 1.0,
    init_phase: float = 5.0,
    **fields,
) -> ExperimentResult:
    """Fig. 8 (default 30 s): limits on after an initialisation phase; F = −10 N along base y at the tip for 1 s
    from 15 s. ``fields`` override RunConfig's."""
    cfg = _config(config, fields)
    cfg.duration = 30.0 if cfg.duration is None else cfg.duration
    duration = cfg.duration
    init_phase = min(init_phase, duration)
    force_start = min(force_start, duration)
    force_end = min(force_start + force_length, duration)
    parts = [
        ("initialisation (limits off)", 0.0, init_phase),
        ("limits on", init_phase, force_start),
        ("force pulse", force_start, force_end),
        ("after the pulse", force_end, duration),
    ]
    parts = [p for p in parts if p[2] > p[1]]

    def schedule(t):
        on = t >= init_phase
        pulse = force_start <= t < force_end
        part = 0 if not on else (2 if pulse else (1 if t < force_start else 3))
        return {
            "part": part,
            "energy_limit": on,
            "power_limit": on,
            "tip_force": np.array([0.0, -10.0, 0.0]) if pulse else np.zeros(3),
        }

    result = _run_arm("tanks", cfg, schedule, parts, (force_start, force_end))
    cols = result.columns
    t = cols["time"]
    before = int(np.searchsorted(t, force_start)) - 1
    after = min(int(np.searchsorted(t, force_end)), len(t) - 1)
    if before >= 0 and after > before:
        result.summary["tank_change_during_pulse_J"] = (
            cols["tank_energy"][after] - cols["tank_energy"][before]
        ).tolist()
    result.summary["tank_used_J"] = (cols["tank_energy"][0] - cols["tank_energy"][-1]).tolist()
    result.summary["paper_note"] = (
        "Fig. 8 (simulated in the paper): tanks start at 12 J; joints 1 and 3 slowly use "
        "energy, joint 2 (near-zero velocity) does not; the tank levels rise with the force."
    )
    return result


# ---------------------------------------------------------------------------- crosscheck
def run_crosscheck(duration_scale: float = 1.0, progress: bool = False) -> dict:
    """Fig. 7's three parts and Fig. 8's pulse on both simulators (PyBullet: drives as link tensors; MuJoCo:
    drives as armature, exact), the arm's own kinetic energy (drives included) recorded.
    Returns ``{"comanipulation": {backend: result}, "tanks": {backend: result}}``."""
    out: dict[str, dict[str, ExperimentResult]] = {"comanipulation": {}, "tanks": {}}
    for backend in ("pybullet", "mujoco"):
        cfg = RunConfig(backend=backend, record_plant_energy=True, progress=progress)
        out["comanipulation"][backend] = run_comanipulation(cfg, duration=60.0 * duration_scale)
        out["tanks"][backend] = run_tanks(cfg, duration=30.0 * duration_scale, force_start=15.0 * duration_scale)
    return out


def crosscheck_table(results: dict) -> tuple[str, dict]:
    """The side-by-side table (text) and its numbers (for summary.json)."""
    rows: list[tuple[str, dict[str, dict[str, float]]]] = []
    for experiment, by_backend in results.items():
        for label in by_backend["pybullet"].summary["parts"]:
            values = {}
            for backend, r in by_backend.items():
                part = r.summary["parts"][label]
                mask = (r.columns["time"] >= part["start_s"]) & (r.columns["time"] < part["end_s"])
                values[backend] = {
                    "position_error_mean_m": part["position_error_mean_m"],
                    "max_controller_power_W": part["max_controller_power_W"],
                    "max_plant_kinetic_energy_J": float(np.max(r.columns["plant_kinetic_energy"][mask])),
                    "min_tank_energy_J": part["min_tank_energy_J"],
                }
            rows.append((f"{experiment} / {label}", values))
    keys = [
        ("position_error_mean_m", "|e_t| mean m", "{:.4f}"),
        ("max_controller_power_W", "max P_c W", "{:.2f}"),
        ("max_plant_kinetic_energy_J", "max arm T J", "{:.3f}"),
        ("min_tank_energy_J", "min tank J", "{:.3f}"),
    ]
    head = f"{'experiment / part':<42}" + "".join(f" {title + ' PB / MJ':>26}" for _, title, _ in keys)
    lines = [head, "-" * len(head)]
    for label, values in rows:
        cells = "".join(
            f" {fmt.format(values['pybullet'][k]) + ' / ' + fmt.format(values['mujoco'][k]):>26}" for k, _, fmt in keys
        )
        lines.append(f"{label:<42}{cells}")
    return "\n".join(lines), {label: values for label, values in rows}


# ---------------------------------------------------------------------------- 1-DOF
ONEDOF = {
    "mass": 2.0,
    "stiffness": 200.0,
    "damping": 10.0,
    "E_max": 1.0,
    "P_max": 2.0,
    "tank_initial_energy": 1.5,
    "tank_epsilon": 0.3,
    "step": 0.2,
    "step_period": 4.0,
    "plant_friction": 4.0,
    "push_force": 15.0,
    "push_start": 12.0,
    "push_length": 1.0,
}


#: The 1-DOF telemetry recorded per step (OneDofTelemetry's fields).
_ONEDOF_COLUMNS = (
    "kinetic_energy",
    "initial_potential_energy",
    "potential_energy",
    "total_energy",
    "stiffness",
    "energy_scale",
    "damping",
    "damping_scale",
    "controller_power",
    "tank_energy",
    "force_before_tank",
    "force",
    "energy_limit_active",
    "power_limit_active",
    "tank_depleted",
    "fault",
)


def run_onedof(duration: float = 20.0, progress: bool = False, **overrides) -> ExperimentResult:
    """A mass on a line (exact zero-order-hold integration) driven by OneDofController.

    The reference steps between 0 and ``step`` every ``step_period/2`` (a step of 0.2 m at 200 N/m is 4 J in
    the spring: the energy limit acts); moving towards it the power limit acts. The plant has viscous
    friction (``plant_friction``, N s/m), so every move costs the tank energy (without it the tank would
    only exchange the mass's kinetic energy): its small initial energy runs out, the controller is
    decoupled (law 26), and a push of ``push_force`` away from the reference for ``push_length`` s puts
    energy back into the tank. The period is the params' (1 ms).
    """
    cfg = dict(ONEDOF, **overrides)
    params = _onedof_params(cfg)
    ctrl = seaic.OneDofController(params)
    dt = params.period
    steps = int(round(duration / dt))
    rec = _Recorder(steps)
    x, v, paid = 0.0, 0.0, 0.0
    ctrl.reset(x)
    push_end = cfg["push_start"] + cfg["push_length"]
    wall0 = time.perf_counter()
    with _progress("onedof", steps, progress) as bar:
        for k in range(steps):
            t = k * dt
            x_d = cfg["step"] if (t % cfg["step_period"]) < cfg["step_period"] / 2 else 0.0
            ctrl.set_reference(x_d)
            F = ctrl.step(x, v)
            pushing = cfg["push_start"] <= t < push_end
            f_ext = -cfg["push_force"] * np.sign(x_d - x if x_d != x else 1.0) if pushing else 0.0
            _record_onedof(rec, t, x, v, x_d, ctrl.telemetry, paid, f_ext)
            x_new, v_new = _mass_with_friction(x, v, F + f_ext, cfg["mass"], cfg["plant_friction"], dt)
            paid += F * (x_new - x)
            x, v = x_new, v_new
            bar.update(1)
    wall = time.perf_counter() - wall0
    cols = rec.columns()
    cols["position_error"] = np.abs(cols["reference"] - cols["x"])
    parts = [
        ("reference steps", 0.0, cfg["push_start"]),
        ("push", cfg["push_start"], min(push_end, duration)),
        ("after the push", min(push_end, duration), duration),
    ]
    parts = [p for p in parts if p[2] > p[1]]
    result = ExperimentResult("onedof", cols, parts, (cfg["push_start"], min(push_end, duration)))
    result.summary = _onedof_summary(cfg, cols, parts, duration, wall, dt)
    return result


def _onedof_params(cfg: dict) -> seaic.OneDofParams:
    return seaic.OneDofParams(
        mass=cfg["mass"],
        stiffness=cfg["stiffness"],
        damping=cfg["damping"],
        E_max=cfg["E_max"],
        P_max=cfg["P_max"],
        tank_initial_energy=cfg["tank_initial_energy"],
        tank_epsilon=cfg["tank_epsilon"],
    )


def _mass_with_friction(x: float, v: float, u: float, m: float, c: float, dt: float) -> tuple[float, float]:
    """Exact integration of m ẍ = u − c ẋ over dt with u held (zero-order hold): (x, ẋ) at the end."""
    if c > 0:
        decay = np.exp(-c / m * dt)
        v_new = v * decay + u / c * (1 - decay)
        return x + (m / c) * (v - u / c) * (1 - decay) + u / c * dt, v_new
    return x + v * dt + 0.5 * u / m * dt * dt, v + u / m * dt


def _record_onedof(rec: _Recorder, t, x, v, x_d, tel, paid, f_ext) -> None:
    rec.put("time", t)
    rec.put("x", x)
    rec.put("xd", v)
    rec.put("reference", x_d)
    for key in _ONEDOF_COLUMNS:
        rec.put(key, getattr(tel, key))
    rec.put("tank_paid", paid)
    rec.put("external_force", f_ext)
    rec.next()


def _onedof_summary(cfg: dict, cols, parts, duration: float, wall: float, dt: float) -> dict:
    ledger = cfg["tank_initial_energy"] - cols["tank_paid"]
    return {
        "experiment": "onedof",
        "duration_s": duration,
        "wall_time_s": wall,
        "real_time_factor": duration / wall if wall > 0 else float("inf"),
        "time_step_s": dt,
        "setup": cfg,
        "parts": _part_stats(cols, parts),
        "energy_limit_steps": int(np.sum(cols["energy_limit_active"])),
        "power_limit_steps": int(np.sum(cols["power_limit_active"])),
        "tank_depleted_steps": int(np.sum(cols["tank_depleted"])),
        "tank_balance_error_J": float(np.max(np.abs(cols["tank_energy"] - ledger))),
        "faults": int(np.sum(cols["fault"])),
    }


# ---------------------------------------------------------------------------- output
def write_csv(result: ExperimentResult, path: str) -> None:
    cols = result.columns
    header, blocks = [], []
    for name, arr in cols.items():
        arr2 = arr.reshape(len(arr), -1) if arr.ndim > 1 else arr.reshape(-1, 1)
        if arr.ndim == 1:
            header.append(name)
        else:
            header += [f"{name}_{i}" for i in range(arr2.shape[1])]
        blocks.append(arr2.astype(float))
    table = np.hstack(blocks)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in table:
            w.writerow([f"{v:.9g}" for v in row])


def write_outputs(result: ExperimentResult, out_dir: str) -> list[str]:
    """Writes <name>.csv (‖e_t‖, ‖e_o‖ are its position_error and orientation_error columns) and the PNG
    figures into out_dir; returns the paths. The summaries go to summary.json (see write_summary)."""
    from . import plots

    os.makedirs(out_dir, exist_ok=True)
    paths = []
    csv_path = os.path.join(out_dir, f"{result.name}.csv")
    write_csv(result, csv_path)
    paths.append(csv_path)
    paths += plots.plot(result, out_dir)
    return paths


def write_summary(results: list[ExperimentResult], out_dir: str, files: Optional[list[str]] = None) -> str:
    """Writes summary.json: one entry per experiment run, and under "_files" the names of the set's files."""
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "summary.json")
    content: dict = {r.name: r.summary for r in results}
    if files is not None:
        content["_files"] = [os.path.basename(f) for f in files] + ["summary.json"]
    with open(path, "w") as f:
        json.dump(content, f, indent=2, default=_json_default)
    return path


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    raise TypeError(type(o))
