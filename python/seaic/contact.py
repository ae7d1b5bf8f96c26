"""Contact awareness in closed loop: detection and reaction at a collision, and a force task (``seaic run contact``).

(a) **Collision.** The robot (a preset; the LWR 4+ with the paper's gains and limits) moves its reference along
base y at ``approach_speed`` into the collision bench's phantom (``seaic.collision``: a plate of the body
region's effective mass on its spring, ``region``), then on at ``push_speed`` to ``push_through`` behind the
plate's face. The controller estimates the external wrench with its momentum observer
(``ContactParams.observer_gain``) and detects the contact on the estimated TCP force (``force_threshold``); one
run per reaction (``none``, ``lower_limits``, ``retract``, ``stop``). Measured: the detection delay (detection
time less the time the plate first moved, 1 µm) and the peak spring force (the body region's force).

(b) **Force task.** The reference is held at the plate's face and the controller pushes with a wrench
feedforward of ``push_force`` N along the approach direction (``ControllerParams.wrench_feedforward``, in tip
coordinates), the translational stiffness along it lowered to ``push_stiffness`` (a force task is soft along
its force: otherwise the spring's K_t times the contact's few millimetres of offset adds to W_ff): the steady
contact force (the plate's spring, averaged over the last second) against the
commanded one. At rest nothing moves, so the friction-free physics predicts that the tanks stop draining: the
steady drain rate is reported, and over the whole push the tanks paid what the arm and the plate took.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Optional, Union

import numpy as np

import seaic

from . import iso15066, robots
from .collision import PHANTOM_DAMPING_RATIO
from .experiments import experiment_params
from .harness import ExperimentResult, LoopStep, Recorder, Scene, closed_loop
from .sim import Phantom, Simulation

REACTIONS = ("none", "lower_limits", "retract", "stop")


@dataclass
class ContactConfig:
    """The contact experiments' setup (SI units)."""

    robot: Union[str, robots.Robot] = "lwr4"
    backend: str = "pybullet"
    region: str = "chest"  #: the phantom's ISO/TS 15066 body region (its mass and stiffness)
    duration: float = 4.0  #: s per collision run
    approach_speed: float = 0.3  #: m/s of the reference to the plate's face
    push_speed: float = 0.05  #: m/s behind it
    push_through: float = 0.1  #: m behind the face, then held
    gap: float = 0.05  #: m between the tool and the plate at the start
    collider_radius: float = 0.01  #: m, a sphere at the TCP
    #: detection and reaction (``seaic.ContactParams``; each run sets the reaction, and lower_limits' limits are at
    #: most the arm's): the observer at 100 1/s (time constant 10 ms), a contact from 15 N on the estimated TCP
    #: force, the rest ContactParams' own defaults
    contact: seaic.ContactParams = field(
        default_factory=lambda: seaic.ContactParams(observer_gain=100.0, force_threshold=15.0)
    )
    push_force: float = 10.0  #: N, the force task's W_ff
    push_duration: float = 5.0  #: s
    #: N/m, the force task's translational stiffness along the push (soft: the force is W_ff's, not the spring's)
    push_stiffness: float = 50.0


def _robot(cfg: ContactConfig) -> robots.Robot:
    return robots.get(cfg.robot) if isinstance(cfg.robot, str) else cfg.robot


def _params(robot: robots.Robot, cfg: ContactConfig, reaction: str) -> seaic.ControllerParams:
    params = experiment_params(robot)
    contact = cfg.contact.copy()
    contact.reaction = seaic.ContactReaction.__members__[reaction]
    contact.contact_E_max = min(contact.contact_E_max, params.E_max)
    contact.contact_P_max = min(contact.contact_P_max, params.P_max)
    params.contact = contact
    return params


def _scene(robot: robots.Robot, cfg: ContactConfig, dt: float):
    """The simulation config, the start pose, the approach direction, and the phantom in front of the tool."""
    region = iso15066.region(cfg.region)
    sim_config = robot.simulation_config(collider_radius=cfg.collider_radius, time_step=dt, backend=cfg.backend)
    H0 = robot.model.forward_kinematics(robot.q0)
    d = np.array([0.0, 1.0, 0.0])
    with Simulation(sim_config) as probe:
        probe.reset(robot.q0)
        reach = probe.distance_to_robot(H0[:3, 3], d)
    k = region.k * 1e3
    phantom = Phantom(
        face_center=H0[:3, 3] + d * (reach + cfg.gap),
        direction=tuple(float(v) for v in d),
        stiffness=k,
        mass=region.m_H,
        damping=2.0 * PHANTOM_DAMPING_RATIO * np.sqrt(k * region.m_H),
    )
    return sim_config, H0, d, reach, phantom


def _loop(robot, params, cfg, duration, reference, name) -> ExperimentResult:
    """Runs the controller against the phantom; ``reference(t, H0, d, approach)`` gives H_v^0."""
    dt = params.period
    sim_config, H0, d, reach, phantom = _scene(robot, cfg, dt)
    approach = cfg.gap  # the tool's front is `gap` from the face: this much reference travel touches it
    ctrl = seaic.Controller(robot.model, params)
    steps = int(round(duration / dt))
    rec = Recorder(steps)
    with Simulation(sim_config, phantom=phantom) as sim:
        sim.reset(robot.q0)
        ctrl.set_reference(reference(0.0, H0, d, approach))
        ctrl.reset(robot.q0)

        def record(step: LoopStep) -> None:
            tel = ctrl.telemetry
            x, v = sim.phantom_state()
            R = tel.tip_pose[:3, :3]
            rec.put("time", step.t)
            rec.put("spring_force", phantom.stiffness * max(x, 0.0))
            rec.put("plate_position", x)
            rec.put("estimated_force", R @ np.asarray(tel.external_wrench)[3:])  # base frame
            rec.put("contact", tel.status.contact)
            rec.put("reaction_active", tel.status.contact_reaction_active)
            rec.put("contact_time", tel.contact_time)
            rec.put("tip_position", tel.tip_pose[:3, 3])
            for key in ("kinetic_energy", "total_energy", "controller_power", "total_tank_energy", "energy_scale"):
                rec.put(key, getattr(tel, key))
            rec.put("fault", tel.status.fault)
            rec.put("q", step.q)
            rec.next()

        wall = closed_loop(sim, ctrl, steps, dt, lambda t: reference(t, H0, d, approach), record)
    scene = Scene(
        robot.model, robot.urdf_path, lambda t: reference(t, H0, d, approach), params.E_max, params.P_max, phantom
    )
    result = ExperimentResult(name, rec.columns(), [(name, 0.0, duration)], None, scene=scene)
    result.summary = {"wall_time_s": wall, "phantom_stiffness_N_per_m": phantom.stiffness}
    return result


def _approach(cfg: ContactConfig):
    def reference(t, H0, d, approach):
        t_face = approach / cfg.approach_speed
        travel = (
            cfg.approach_speed * t if t < t_face else approach + min(cfg.push_speed * (t - t_face), cfg.push_through)
        )
        H = H0.copy()
        H[:3, 3] += d * travel
        return H

    return reference


def run_collision(reaction: str, config: Optional[ContactConfig] = None) -> ExperimentResult:
    """(a) One collision run with ``reaction``: detection delay and peak force."""
    if reaction not in REACTIONS:
        raise ValueError(f"reaction: '{reaction}' is not one of {', '.join(REACTIONS)}")
    cfg = dataclasses.replace(config) if config is not None else ContactConfig()
    robot = _robot(cfg)
    params = _params(robot, cfg, reaction)
    r = _loop(robot, params, cfg, cfg.duration, _approach(cfg), f"contact_{reaction}")
    c = r.columns
    t = c["time"]
    touching = np.nonzero(c["plate_position"] > 1e-6)[0]  # the plate has moved: the tool touched it
    onset = float(t[touching[0]]) if touching.size else None
    detected = np.nonzero(c["contact"])[0]
    first = float(t[detected[0]]) if detected.size else None
    false_alarm = first is not None and onset is not None and first < onset - 1e-9
    r.summary.update(
        {
            "reaction": reaction,
            "contact_onset_s": onset,
            "detected_s": first,
            "detection_delay_s": (first - onset) if first is not None and onset is not None else None,
            "false_detection_before_contact": bool(false_alarm),
            "peak_force_N": float(np.max(c["spring_force"])),
            "final_force_N": float(c["spring_force"][-1]),
            "max_total_energy_J": float(np.max(c["total_energy"])),
            "max_controller_power_W": float(np.max(c["controller_power"])),
            "faults": int(np.sum(c["fault"])),
            "E_max_J": params.E_max,
            "P_max_W": params.P_max,
        }
    )
    return r


def run_push(config: Optional[ContactConfig] = None) -> ExperimentResult:
    """(b) The force task: the reference at the plate's face, W_ff = push_force along the approach direction."""
    cfg = dataclasses.replace(config) if config is not None else ContactConfig()
    robot = _robot(cfg)
    params = _params(robot, cfg, "none")
    params.contact = seaic.ContactParams(observer_gain=cfg.contact.observer_gain)  # estimate, no reaction
    R0 = robot.model.forward_kinematics(robot.q0)[:3, :3]
    d = np.array([0.0, 1.0, 0.0])
    params.wrench_feedforward = np.concatenate([np.zeros(3), R0.T @ (cfg.push_force * d)])  # [m; f], tip frame
    K_t = np.asarray(params.K_t, dtype=float)  # soft along the push, as a force task is: the force is W_ff's
    params.K_t = K_t - (K_t[1, 1] - cfg.push_stiffness) * np.outer(d, d)

    def at_face(t, H0, d, approach):
        H = H0.copy()
        H[:3, 3] += d * min(cfg.approach_speed * t, approach)
        return H

    r = _loop(robot, params, cfg, cfg.push_duration, at_face, "contact_push")
    c = r.columns
    t = c["time"]
    last = t >= t[-1] - 1.0
    steady = float(np.mean(c["spring_force"][last]))
    estimated = -float(np.mean(c["estimated_force"][last] @ d))  # the push: minus the force on the robot
    drain = -float(np.polyfit(t[last], c["total_tank_energy"][last], 1)[0])
    r.summary.update(
        {
            "commanded_N": cfg.push_force,
            "steady_force_N": steady,
            "steady_error_relative": (steady - cfg.push_force) / cfg.push_force,
            "estimated_force_N": estimated,
            "steady_tank_drain_W": drain,
            "tank_energy_used_J": float(c["total_tank_energy"][0] - c["total_tank_energy"][-1]),
            "faults": int(np.sum(c["fault"])),
        }
    )
    return r


def run_contact(config: Optional[ContactConfig] = None, progress=None) -> dict:
    """(a) for every reaction and (b): ``{"reactions": {name: result}, "feedforward": result}``."""
    out: dict = {"reactions": {}}
    for reaction in REACTIONS:
        if progress is not None:
            progress(f"collision / {reaction}")
        out["reactions"][reaction] = run_collision(reaction, config)
    if progress is not None:
        progress("push with W_ff")
    out["feedforward"] = run_push(config)
    return out


def summary(out: dict) -> dict:
    """summary.json's "contact" entry."""
    keys = ("detection_delay_s", "peak_force_N", "final_force_N", "false_detection_before_contact", "faults")
    fb = out["feedforward"].summary
    return {
        "reactions": {name: {k: r.summary[k] for k in keys} for name, r in out["reactions"].items()},
        "feedforward": {
            k: fb[k]
            for k in (
                "commanded_N",
                "steady_force_N",
                "steady_error_relative",
                "estimated_force_N",
                "steady_tank_drain_W",
            )
        },
    }


def table(out: dict) -> str:
    lines = [f"{'reaction':<13} {'detected after':>14} {'peak force':>10} {'final force':>11} {'max E_tot':>9}"]
    for name, r in out["reactions"].items():
        s = r.summary
        delay = "-" if s["detection_delay_s"] is None else f"{1e3 * s['detection_delay_s']:.0f} ms"
        lines.append(
            f"{name:<13} {delay:>14} {s['peak_force_N']:>8.1f} N {s['final_force_N']:>9.1f} N "
            f"{s['max_total_energy_J']:>7.3f} J"
        )
    fb = out["feedforward"].summary
    lines.append(
        f"push with W_ff = {fb['commanded_N']:.1f} N: steady contact force {fb['steady_force_N']:.2f} N "
        f"({100 * fb['steady_error_relative']:+.1f} %), estimated {fb['estimated_force_N']:.2f} N, "
        f"steady tank drain {fb['steady_tank_drain_W']:.2e} W"
    )
    return "\n".join(lines)


def verdict(out: dict) -> list[str]:
    """What broke: a fault, a false detection, a missed or late (> 20 ms) detection, E_tot/P_c over a limit."""
    problems = []
    for name, r in out["reactions"].items():
        s = r.summary
        if s["faults"]:
            problems.append(f"{name}: {s['faults']} fault steps")
        if s["false_detection_before_contact"]:
            problems.append(f"{name}: a contact detected before the plate was touched")
        if s["detection_delay_s"] is None or s["detection_delay_s"] > 0.02:
            problems.append(f"{name}: detection delay {s['detection_delay_s']} s (> 20 ms or none)")
        if s["max_total_energy_J"] > s["E_max_J"] * (1 + 1e-9) and s["max_total_energy_J"] > 0:
            problems.append(f"{name}: E_tot {s['max_total_energy_J']} J > E_max")
        if s["max_controller_power_W"] > s["P_max_W"] * (1 + 1e-9):
            problems.append(f"{name}: P_c {s['max_controller_power_W']} W > P_max")
    if out["feedforward"].summary["faults"]:
        problems.append("push: fault steps")
    return problems


def figure(out: dict, path: str) -> str:
    """The plate's force per reaction (detection marked), and the push's force against W_ff."""
    from .plots import figure_grid, save_figure

    plt, fig, ax = figure_grid(2)
    for name, r in out["reactions"].items():
        c = r.columns
        (line,) = ax[0].plot(c["time"], c["spring_force"], lw=0.9, label=name)
        if r.summary["detected_s"] is not None:
            ax[0].axvline(r.summary["detected_s"], color=line.get_color(), ls=":", lw=0.8)
    ax[0].set_ylabel("plate force (N)")
    ax[0].set_title("collision with the phantom: force per reaction (dotted: detection)", fontsize=9)
    ax[0].legend(fontsize=7)
    c = out["feedforward"].columns
    ax[1].plot(c["time"], c["spring_force"], lw=0.9, label="plate force")
    ax[1].plot(c["time"], -c["estimated_force"][:, 1], lw=0.8, ls="--", label="estimated (observer)")
    ax[1].axhline(out["feedforward"].summary["commanded_N"], color="k", ls=":", lw=1, label="W_ff")
    ax[1].set_ylabel("force (N)")
    ax[1].set_xlabel("time (s)")
    ax[1].legend(fontsize=7)
    return save_figure(plt, fig, ax, path)
