"""What the arm experiments share: the paper's constants and reference, the run configuration, the arm's setup,
the closed loop (controller, independent monitor, simulator, recorder), the summary and the verdict."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Optional, Union

import numpy as np

import seaic

from .. import _core, invariants, robots
from ..harness import ExperimentResult, LoopStep, Recorder, Scene, closed_loop, part_stats, progress_bar
from ..robots import LWR4_DRIVE_INERTIA
from ..sim import Simulation, SimulationConfig, check_plant_value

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
    """H_v^0(t) of eq. (30), 4×4 (seaic/model/lwr4.hpp's, the one definition)."""
    return np.asarray(_core.lwr4_paper_reference(t))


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


def run_config(config: Optional[RunConfig], fields: dict) -> RunConfig:
    """A copy of ``config`` (None: the defaults) with ``fields`` set. @throws TypeError naming an unknown field."""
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


def experiment_params(robot: robots.Robot) -> seaic.ControllerParams:
    """The gains an experiment runs ``robot`` with, a fresh copy: on the paper's arm (``Robot.paper_arm``) the
    paper's own (``lwr4_paper_setup``), on any other arm its preset's."""
    return lwr4_paper_setup()[1] if robot.paper_arm else robot.params


@dataclass
class _Setup:
    """One experiment's arm: the controller's model and gains, the simulated drives, the start, the reference."""

    robot: robots.Robot
    model: seaic.RobotModel
    params: seaic.ControllerParams
    drives: list[float]
    reference: Callable[[float], np.ndarray]


def _setup(cfg: RunConfig) -> _Setup:
    check_plant_value("drive_inertia_scale", cfg.drive_inertia_scale)
    check_plant_value("joint_friction", cfg.joint_friction)
    robot = robots.get(cfg.robot) if isinstance(cfg.robot, str) else cfg.robot
    if robot.paper_arm:  # the paper's arm, as in the paper
        model, params, drives = lwr4_paper_setup(cfg.drive_inertia_scale)
    else:
        drives = [cfg.drive_inertia_scale * float(v) for v in robot.armature]
        model, params = robot.model.with_armature(drives), robot.params
    params = cfg.params.copy() if cfg.params is not None else params
    for name in ("tank_policy", "tank_budget", "tank_refill_power", "task_energy_window"):
        if getattr(cfg, name) is not None:
            setattr(params, name, getattr(cfg, name))
    params.validate(model.dof)
    return _Setup(robot, model, params, drives, reference_for(robot, model))


def reference_for(robot: robots.Robot, model: seaic.RobotModel) -> Callable[[float], np.ndarray]:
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


def run_arm(
    name: str, cfg: RunConfig, schedule: Callable[[float], dict], parts, force_window, hand_factory=None
) -> ExperimentResult:
    """The arm's closed loop for ``cfg.duration``: each period ``schedule(t)`` (a dict: part, energy_limit,
    power_limit, optional tip_force and hand) sets the limits and forces, the controller steps on the simulated
    arm's measured state, the independent monitor checks what was sent, the recorder keeps every
    ``cfg.record_every``-th step. ``parts`` label the result's time spans; ``hand_factory(reference)`` makes the
    simulated hand. @throws ValueError naming a bad plant value or record_every."""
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
    sim = _simulation(setup, cfg, dt)
    hand = hand_factory(setup.reference) if hand_factory is not None else None
    rec = Recorder((steps + every - 1) // every)
    try:
        sim.reset(q0)
        ctrl.set_reference(setup.reference(0.0))
        ctrl.reset(q0)
        monitor.reset(q0)
        phase: dict = {}

        def before(k: int, t: float) -> None:  # the plant's own energy, then the schedule's limits and forces
            if cfg.record_plant_energy:
                q, qd = sim.joint_state()
                rec.put("plant_kinetic_energy", 0.5 * qd @ sim.mass_matrix(q) @ qd)
            phase.clear()
            phase.update(schedule(t))
            ctrl.set_energy_limit(phase["energy_limit"])
            ctrl.set_power_limit(phase["power_limit"])
            monitor.arm(phase["energy_limit"], phase["power_limit"])
            sim.set_tip_force(phase.get("tip_force", np.zeros(3)))
            sim.attach_hand(hand if phase.get("hand", False) else None)

        def record(step: LoopStep) -> None:  # every ``every``-th period
            if step.k % every == 0:
                _record_arm(rec, step, phase, ctrl.telemetry_dict(), ctrl, monitor, sim)

        with progress_bar(name, steps, cfg.progress) as bar:
            wall = closed_loop(
                sim, ctrl, steps, dt, setup.reference, record, monitor, before, cfg.torque_filter, progress=bar
            )
    finally:
        sim.close()
    scene = Scene(setup.model, setup.robot.urdf_path, setup.reference, setup.params.E_max, setup.params.P_max)
    if hand is not None:
        grasp = hand.grasp
        scene.hand = lambda t: grasp(t) if schedule(t).get("hand", False) else None
    result = ExperimentResult(name, rec.columns(), parts, force_window, scene=scene)
    result.summary = _arm_summary(name, cfg, setup, result, monitor, wall, dt)
    return result


def _simulation(setup: _Setup, cfg: RunConfig, dt: float):
    """The simulated arm of ``setup``: its URDF with the drives, the params' payload, the run's friction and backend."""
    return Simulation(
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


def _record_arm(rec: Recorder, step: LoopStep, phase: dict, tel: dict, ctrl, monitor, sim) -> None:
    t, q, qd, tau, H_ref = step.t, step.q, step.qd, step.tau, step.reference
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
    rec.put("monitor_violation", not step.clean)
    rec.put("external_force", step.external_force)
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
        "parts": part_stats(cols, result.parts),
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
    Σ H = Σ H(0) − Σ τ_o·Δq − discarded + refilled (spent from the budget): ``seaic.invariants.tank_ledger_error``
    at every recorded step."""
    H0 = float(np.sum(np.broadcast_to(np.asarray(params.tank_initial_energy, float), cols["q"].shape[1:])))
    policy, capped = params.tank_policy, params.tank_max_energy is not None
    refilled = cols["tank_refilled"]
    discarded = cols["tank_discarded"].sum(axis=1)
    return max(
        invariants.tank_ledger_error(
            policy,
            capped,
            cols["tank_energy"][k],
            cols["monitor_tank_ledger"][k],
            refilled[k],
            float(cols["total_tank_energy"][k]),
            H0,
            float(cols["monitor_delivered_energy"][k]),
            float(discarded[k]),
        )
        for k in range(len(cols["time"]))
    )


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
        if not s.get("tank_balance_error_J", 0.0) <= invariants.TOLERANCE:
            lines.append(f"{r.name}: tank balance error {s['tank_balance_error_J']:.3g} J > 1e-9 J")
        if s.get("tank_deficit_J", 0.0) > 0.0:
            lines.append(f"{r.name}: tank deficit {s['tank_deficit_J']:.3g} J")
        if s.get("faults", 0):
            lines.append(f"{r.name}: {s['faults']} faulted steps")
    return lines
