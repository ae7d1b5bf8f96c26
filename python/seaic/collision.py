"""A collision bench after ISO/TS 15066: what force a collision with each body region actually produces.

The phantom, like ISO's pressure/force measuring devices: a plate of the body region's effective mass m_H on a
prismatic joint, held by a spring of the region's constant k (damping ratio ``PHANTOM_DAMPING_RATIO``) against a
rigid support: a constrained collision, the worst case (the body cannot recoil). Gravity along the joint is
compensated, so the spring measures the contact alone. It stands ``gap`` ahead of the tool's frontmost point
along ``direction`` (base y, the paper's direction of motion); a sphere of ``collider_radius`` at the TCP adds
contact geometry to arms whose URDF has none; the pressure is the force over a stated ``contact_area_cm2``.

The robot (a preset; the plant carries its drives' inertia) runs its gains with the reference moving along the
approach direction at ``approach_speed`` (0.5 m/s) to the plate's face, then slowly
(``push_speed``) on to ``push_through`` behind it, and then holds: the tool hits the plate (transient) and is
then pinned against it while the reference sinks in (quasi-static, clamping; with the energy limit on the
clamping force peaks at √(2 k_max E_max) at some depth, which the slow sweep passes through). Cases:

- ``limits_off``: the same gains, limits off (a plain impedance controller);
- ``limits_link_only``: E_max, P_max from ``iso15066.limits_for(region)``; the controller's kinetic energy is the
  links' only (the paper's model: ``kinetic_energy_includes_armature = False``);
- ``limits_with_armature``: the same limits, the drives' inertia in the controller's kinetic energy.

Measured: the peak spring force (the body region's deformation force) in the transient (the first
``TRANSIENT_WINDOW`` s of contact), the quasi-static (clamping) force (the largest after it), the energy
transferred to the phantom in the transient (the plate's ½ k x² + ½ m ẋ² plus what its damper took), the peak
pressure over the stated area, and the arm's true kinetic energy (PyBullet's M) when it touched. Each is
compared with the region's permissible transient and quasi-static force. A simulated phantom, not a certified
measurement (docs/safety.md).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

import seaic

from . import iso15066, robots
from .experiments import experiment_params
from .harness import ExperimentResult, LoopStep, Recorder, Scene, closed_loop
from .sim import Phantom, Simulation

CASES = ("limits_off", "limits_link_only", "limits_with_armature")
PHANTOM_DAMPING_RATIO = 0.1  #: of the plate on its spring: c = 2 ζ sqrt(k m_H)
TRANSIENT_WINDOW = 0.5  #: s after first contact over which the transferred energy is taken


@dataclass
class CollisionConfig:
    """The bench's setup (SI units)."""

    robot: Union[str, robots.Robot] = "lwr4"
    duration: float = 6.0  #: s per run
    approach_speed: float = 0.5  #: m/s of the reference until it reaches the plate's face
    push_speed: float = 0.05  #: m/s of the reference behind the face (slow: the clamping is quasi-static)
    gap: float = 0.1  #: m between the tool's front and the plate at the start
    push_through: float = 0.2  #: m: how far behind the plate's face the reference ends
    #: the approach direction, base frame (unit): default base y, the paper's direction of motion (30)
    direction: tuple[float, float, float] = (0.0, 1.0, 0.0)
    collider_radius: float = 0.01  #: m
    contact_area_cm2: float = 2.0  #: stated contact area for the pressure (and the limits' p · A)
    safety_factor: float = 0.5  #: of iso15066.limits_for
    backend: str = "pybullet"  #: the simulator (seaic.sim): "pybullet" or "mujoco" (exact drive armature)
    plate_half_size: float = 0.08  #: m, the plate's half width
    plate_thickness: float = 0.01  #: m


def _robot(cfg: CollisionConfig) -> robots.Robot:
    return robots.get(cfg.robot) if isinstance(cfg.robot, str) else cfg.robot


def _case_params(robot: robots.Robot, case: str, limits: Optional[iso15066.Limits], region) -> seaic.ControllerParams:
    params = experiment_params(robot)
    params.body_region = region
    if case == "limits_off":
        params.energy_limit = params.power_limit = False
        return params
    assert limits is not None
    params.energy_limit = params.power_limit = True
    params.E_max, params.P_max = limits.E_max, limits.P_max
    params.kinetic_energy_includes_armature = case == "limits_with_armature"
    return params


def _reference_travel(t: float, approach: float, cfg: CollisionConfig) -> float:
    """How far along the tool axis the reference is at t, m: at approach_speed to the plate's face, then at
    push_speed to push_through behind it, then held."""
    t_face = approach / cfg.approach_speed
    if t < t_face:
        return cfg.approach_speed * t
    return approach + min(cfg.push_speed * (t - t_face), cfg.push_through)


def run_collision(region_name: str, case: str, config: Optional[CollisionConfig] = None) -> ExperimentResult:
    """One bench run: the robot against the phantom of ``region_name`` in ``case`` (see ``CASES``)."""
    if case not in CASES:
        raise ValueError(f"case: '{case}' is not one of {', '.join(CASES)}")
    cfg = dataclasses.replace(config) if config is not None else CollisionConfig()
    robot = _robot(cfg)
    region = iso15066.region(region_name)
    limits = iso15066.limits_for(
        region, robot, K_t=robot.params.K_t, safety_factor=cfg.safety_factor, contact_area_cm2=cfg.contact_area_cm2
    )
    params = _case_params(robot, case, limits, region)
    ctrl = seaic.Controller(robot.model, params)
    dt = params.period
    steps = int(round(cfg.duration / dt))
    H0 = robot.model.forward_kinematics(robot.q0)
    d = np.asarray(cfg.direction, dtype=float) / np.linalg.norm(cfg.direction)
    rec = Recorder(steps)
    sim_config = robot.simulation_config(collider_radius=cfg.collider_radius, time_step=dt, backend=cfg.backend)
    phantom = _phantom(robot, region, cfg, sim_config, H0[:3, 3], d)
    approach = cfg.gap  # the tool's front is `gap` from the face: the reference travel that touches it
    dissipated = [0.0]  # J, what the plate's damper took so far

    def reference(t: float) -> np.ndarray:
        H = H0.copy()
        H[:3, 3] += d * _reference_travel(t, approach, cfg)
        return H

    with Simulation(sim_config, phantom=phantom) as sim:
        sim.reset(robot.q0)
        ctrl.set_reference(H0)
        ctrl.reset(robot.q0)

        def record(step: LoopStep) -> None:
            x, v = sim.phantom_state()
            _record(rec, step, phantom, x, v, dissipated[0], sim.mass_matrix(step.q), ctrl.telemetry)
            dissipated[0] += phantom.damping * v * v * dt

        wall = closed_loop(sim, ctrl, steps, dt, reference, record)
    cols = rec.columns()
    scene = Scene(robot.model, robot.urdf_path, reference, params.E_max, params.P_max, phantom)
    result = ExperimentResult(f"collision_{region_name}_{case}", cols, [(case, 0.0, cfg.duration)], None, scene=scene)
    result.summary = _summary(region, case, cfg, params, limits, cols, wall)
    return result


def _phantom(robot, region, cfg: CollisionConfig, sim_config, tip, d) -> Phantom:
    """The measuring plate of ``region`` along ``d``, its face ``cfg.gap`` in front of the tool's frontmost point
    (found in a scene without the plate: the tool's collision shapes, from ``tip`` along ``d``)."""
    with Simulation(sim_config) as probe:
        probe.reset(robot.q0)
        reach = probe.distance_to_robot(tip, d)
    return Phantom(
        face_center=tip + d * (reach + cfg.gap),
        direction=d,
        stiffness=region.k * 1e3,
        mass=region.m_H,
        damping=2.0 * PHANTOM_DAMPING_RATIO * np.sqrt(region.k * 1e3 * region.m_H),
        half_size=cfg.plate_half_size,
        thickness=cfg.plate_thickness,
    )


#: The controller's telemetry the bench records at every step.
_TELEMETRY = (
    "kinetic_energy",
    "total_energy",
    "energy_scale",
    "damping_scale",
    "controller_power",
    "tip_speed",
    "reflected_mass",
    "collision_energy",
    "collision_force",
    "position_error",
)


def _record(rec: Recorder, step: LoopStep, phantom: Phantom, x, v, dissipated, M_sim, tel) -> None:
    """One step of the bench: the plate (position, speed, spring force, its energy with what its damper took), the
    arm's kinetic energy from the simulator's mass matrix, the controller's telemetry, the joints (for a viewer)."""
    qd = step.qd
    rec.put("time", step.t)
    rec.put("plate_position", x)
    rec.put("plate_speed", v)
    rec.put("spring_force", phantom.stiffness * x)
    rec.put("plate_energy", 0.5 * phantom.stiffness * x * x + 0.5 * phantom.mass * v * v + dissipated)
    rec.put("arm_kinetic_energy", 0.5 * qd @ M_sim @ qd)
    for key in _TELEMETRY:
        rec.put(key, getattr(tel, key))
    rec.put("fault", tel.status.fault)
    rec.put("q", step.q)
    rec.next()


def _before(column: np.ndarray, i, steps: int = 20) -> Optional[float]:
    return float(np.max(column[max(0, i - steps) : i + 1])) if i is not None else None


def _summary(region, case, cfg, params, limits, cols, wall) -> dict:
    t = cols["time"]
    touching = np.nonzero(cols["spring_force"] > 1.0)[0]
    contact_at = float(t[touching[0]]) if touching.size else None
    start = contact_at if contact_at is not None else t[-1]
    window = (t >= start) & (t < start + TRANSIENT_WINDOW)
    clamped = t >= start + TRANSIENT_WINDOW
    peak = float(np.max(cols["spring_force"][window])) if contact_at is not None else 0.0
    quasi_static = float(np.max(cols["spring_force"][clamped])) if contact_at is not None and np.any(clamped) else 0.0
    F_t = limits.permissible_transient_force
    F_qs = limits.permissible_quasi_static_force
    i = touching[0] if touching.size else None
    return {
        "region": region.name,
        "case": case,
        "contact": contact_at is not None,
        "contact_time_s": contact_at,
        "peak_force_N": peak,
        "quasi_static_force_N": quasi_static,
        "final_force_N": float(cols["spring_force"][-1]),
        "transferred_energy_J": float(np.max(cols["plate_energy"][window])) if contact_at is not None else 0.0,
        "peak_pressure_N_per_cm2": peak / cfg.contact_area_cm2,
        "permissible_transient_N": F_t,
        "permissible_quasi_static_N": F_qs,
        "permissible_transient_pressure_N_per_cm2": region.transient_factor * region.p_qs,
        "permissible_quasi_static_pressure_N_per_cm2": region.p_qs,
        "within_limits": bool(peak <= F_t and quasi_static <= F_qs),
        # The largest over the 20 ms before contact (the rigid contact stops the arm within a step).
        "arm_kinetic_energy_at_contact_J": _before(cols["arm_kinetic_energy"], i),
        "controller_kinetic_energy_at_contact_J": _before(cols["kinetic_energy"], i),
        "predicted_contact_force_at_contact_N": _before(cols["collision_force"], i),
        "max_arm_kinetic_energy_J": float(np.max(cols["arm_kinetic_energy"])),
        "E_max_J": params.E_max if params.energy_limit else None,
        "P_max_W": params.P_max if params.power_limit else None,
        "kinetic_energy_includes_armature": params.kinetic_energy_includes_armature,
        "faults": int(np.sum(cols["fault"])),
        "wall_time_s": wall,
    }


def run_collisions(regions: Optional[list[str]] = None, config: Optional[CollisionConfig] = None, progress=None):
    """Every case for each region (default: the whole table): ``{region: {case: ExperimentResult}}``.
    ``progress(label)`` is called before each run."""
    names = regions if regions is not None else iso15066.body_regions()
    out: dict[str, dict[str, ExperimentResult]] = {}
    for name in names:
        iso15066.region(name)  # an unknown name fails before any run
    for name in names:
        out[name] = {}
        for case in CASES:
            if progress is not None:
                progress(f"{name} / {case}")
            out[name][case] = run_collision(name, case, config)
    return out


def table(results: dict[str, dict[str, ExperimentResult]]) -> str:
    """One row per region and case: forces against the permissible ones, the energies, the verdict."""
    head = (
        f"{'region':<10} {'case':<21} {'peak N':>8} {'F_t N':>6} {'clamp N':>8} {'F_qs N':>6} "
        f"{'E tr J':>7} {'T arm J':>8} {'T ctrl J':>9} {'E_max J':>8} {'within':>7}"
    )
    lines = [head, "-" * len(head)]
    for region, cases in results.items():
        for case, r in cases.items():
            s = r.summary
            verdict = ("yes" if s["within_limits"] else "NO") if s["contact"] else "no contact"
            lines.append(
                f"{region:<10} {case:<21} {s['peak_force_N']:>8.1f} {s['permissible_transient_N']:>6.0f} "
                f"{s['quasi_static_force_N']:>8.1f} {s['permissible_quasi_static_N']:>6.0f} "
                f"{s['transferred_energy_J']:>7.3f} {_fmt(s['arm_kinetic_energy_at_contact_J']):>8} "
                f"{_fmt(s['controller_kinetic_energy_at_contact_J']):>9} {_fmt(s['E_max_J']):>8} {verdict:>7}"
            )
    return "\n".join(lines)


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.3f}"


def verdict(results: dict[str, dict[str, ExperimentResult]]) -> list[str]:
    """One line per limited run that exceeded a permissible force (empty: none did)."""
    lines = []
    for region, cases in results.items():
        for case in ("limits_link_only", "limits_with_armature"):
            s = cases[case].summary
            if not s["within_limits"]:
                lines.append(
                    f"collision {region} / {case}: peak {s['peak_force_N']:.1f} N (permissible "
                    f"{s['permissible_transient_N']:.0f}), clamping {s['quasi_static_force_N']:.1f} N (permissible "
                    f"{s['permissible_quasi_static_N']:.0f})"
                )
    return lines


def write_outputs(results: dict[str, dict[str, ExperimentResult]], out_dir: str) -> list[str]:
    """A CSV per run, a figure per region (force and energy against time, the three cases); returns the paths.
    The summaries go to summary.json under "collision" (``summary``)."""
    import os

    from . import plots
    from .harness import write_csv

    paths = []
    for region, cases in results.items():
        for r in cases.values():
            path = os.path.join(out_dir, f"{r.name}.csv")
            write_csv(r, path)
            paths.append(path)
        paths.append(plots.collision_figure(region, cases, os.path.join(out_dir, f"collision_{region}.png")))
    return paths


def summary(results: dict[str, dict[str, ExperimentResult]], config: Optional[CollisionConfig] = None) -> dict:
    """``{"collision": {region: {case: {...}}}, "collision_setup": {...}}`` for summary.json."""
    cfg = config or CollisionConfig()
    setup = {k: v for k, v in dataclasses.asdict(cfg).items() if k != "robot"}
    setup["robot"] = cfg.robot if isinstance(cfg.robot, str) else cfg.robot.name
    setup["phantom_damping_ratio"] = PHANTOM_DAMPING_RATIO
    setup["transient_window_s"] = TRANSIENT_WINDOW
    return {
        "collision": {region: {case: r.summary for case, r in cases.items()} for region, cases in results.items()},
        "collision_setup": setup,
    }
