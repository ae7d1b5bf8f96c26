"""The safety functions beyond energy and power, each in a scripted scene (``seaic run safety``).

One scene per function, on a preset arm with its own drives and limits, in PyBullet or MuJoCo:

- ``joint_limits``: the joint nearest a limit started 0.2 rad outside its margin, the reference pose and the
  posture rest 0.2 rad past its limit, with a joint-range barrier (``ControllerParams.joint_limit_margin``); worst:
  how far any joint went past its URDF limit.
- ``zones``: a table plane 0.25 m below the TCP's start, the reference driven down through it at 0.5 m/s (E_max
  10 J, P_max 100 W, so that the TCP approaches fast: 0.33 m/s on the LWR 4+); worst: how far the TCP went below the
  plane.
- ``tcp_speed``: the reference moving along base y at up to 1 m/s, a 0.25 m/s TCP speed limit (E_max 10 J, P_max
  100 W); worst: the TCP's top speed.
- ``stop_time``, ``stop_distance``: the robot's Fig. 7 reference with the limits off (the paper's fastest part),
  a protective stop (category 2, then 1) at its peak TCP speed; worst: the time and TCP distance to rest (TCP
  speed below 1 mm/s), each checked against the bound the controller reported as the stop began.

Every scene also runs the independent EnergyMonitor (energy, power, the tanks' ledger) and counts faults.
docs/safety.md, "Safety functions", has the guarantees and the measured worst values.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from dataclasses import dataclass
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _core as seaic
from . import robots
from .experiments import reference_for
from .harness import LoopStep, closed_loop
from .sim import Simulation, SimulationConfig

#: The functions a scene measures, with the limit each is held to in the scene and UR e-Series' tolerance for the
#: same function (UR e-Series user manual, "Safety functions" tolerances; ../shared/design/safety-functions.md).
FUNCTIONS: dict[str, dict] = {
    "joint_limits": {"limit": 0.0, "unit": "deg past the URDF limit", "ur_tolerance": 5.0},
    "zones": {"limit": 5.0, "unit": "mm past the plane", "ur_tolerance": 40.0},
    "tcp_speed": {"limit": 0.255, "unit": "m/s (limit 0.25 + 5 mm/s)", "ur_tolerance": 0.30},
    "stop_time": {"limit": 0.050, "unit": "s to rest", "ur_tolerance": 0.050},
    "stop_distance": {"limit": 0.020, "unit": "m to rest", "ur_tolerance": 0.040},
}
#: The stop's limits above are issue 26's targets for the paper's arm (``Robot.paper_arm``: the LWR 4+ with its
#: drives); on any other arm a stop is held to the bounds the controller reported as it began
#: (Telemetry.stop_time_bound, stop_distance_bound).
SPEED_LIMIT = 0.25  # m/s, ISO 10218-1's reduced speed for collaboration
REST_SPEED = 1e-3  # m/s: "at rest"


@dataclass
class SafetyConfig:
    robot: Union[str, robots.Robot] = "lwr4"
    backend: str = "pybullet"
    #: s per scene (the stop scenes run from their stop to 1 s after it)
    duration: float = 6.0


@dataclass
class _Scene:
    name: str
    params: seaic.ControllerParams
    reference: Callable[[float], np.ndarray]
    steps: int
    stop_at: Optional[int] = None  # the step a protective stop starts at
    start: Optional[np.ndarray] = None  # the start configuration (None: the robot's q0)
    category: int = 2
    columns: dict = dataclasses.field(default_factory=dict)
    info: dict = dataclasses.field(default_factory=dict)
    faults: int = 0
    monitor: dict = dataclasses.field(default_factory=dict)


def _robot(robot: Union[str, robots.Robot]) -> robots.Robot:
    if not isinstance(robot, str):
        return robot
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        return robots.get(robot)


def least_joint_margin(params: seaic.ControllerParams) -> float:
    """The narrowest joint-range barrier ``params`` allow (its peak torque 2√2 E_max/margin within every torque
    limit), rad."""
    limits = np.asarray(params.torque_limit) if params.torque_limit is not None else np.array([np.inf])
    return float(2.0 * np.sqrt(2.0) * params.E_max / np.min(limits))


def _loop(robot: robots.Robot, backend: str, scene: _Scene) -> None:
    """The closed loop of one scene: the controller and the monitor on the simulated arm, every step recorded."""
    model = robot.model
    ctrl = seaic.Controller(model, scene.params)
    monitor = seaic.EnergyMonitor(model, seaic.MonitorConfig.from_params(scene.params))
    q0 = np.asarray(robot.q0 if scene.start is None else scene.start, dtype=float)
    lower, upper = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
    keys = ("time", "q_past_limit", "tip_position", "tip_speed", "stop_time_bound", "stop_distance_bound")
    flags = ("joint_limit_active", "zone_active", "speed_limit_active", "stopping")
    cols: dict[str, list] = {k: [] for k in keys + flags + ("barrier_energy", "speed_scale")}
    config: SimulationConfig = robot.simulation_config(backend=backend)
    with Simulation(config) as sim:
        sim.reset(q0)
        ctrl.set_reference(scene.reference(0.0))
        ctrl.reset(q0)
        monitor.reset(q0)

        def before(k: int, t: float) -> None:
            if k == scene.stop_at:
                ctrl.protective_stop(scene.category)

        def record(step: LoopStep) -> None:
            tel, q = ctrl.telemetry, step.q
            scene.faults += int(tel.status.fault)
            cols["time"].append(step.t)
            cols["q_past_limit"].append(float(np.max(np.maximum(q - upper, lower - q))))
            cols["tip_position"].append(np.asarray(tel.tip_pose)[:3, 3].copy())
            for key in ("tip_speed", "stop_time_bound", "stop_distance_bound", "barrier_energy", "speed_scale"):
                cols[key].append(getattr(tel, key))
            for flag in flags:
                cols[flag].append(getattr(tel.status, flag))

        closed_loop(sim, ctrl, scene.steps, scene.params.period, scene.reference, record, monitor, before)
    scene.columns = {k: np.asarray(v) for k, v in cols.items()}
    scene.monitor = monitor.report_dict()


def _joint_scene(robot: robots.Robot, duration: float) -> _Scene:
    p, model = robot.params, robot.model
    q0 = np.asarray(robot.q0, dtype=float)
    lower, upper = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
    room_up, room_down = upper - q0, q0 - lower
    j = int(np.argmin(np.minimum(room_up, room_down)))
    p.joint_limit_margin = max(0.1, 1.25 * least_joint_margin(p))
    # The joint starts 0.2 rad outside its margin; the reference pose and the posture rest are 0.2 rad past its limit.
    up = room_up[j] <= room_down[j]
    start, target = q0.copy(), q0.copy()
    start[j] = upper[j] - p.joint_limit_margin - 0.2 if up else lower[j] + p.joint_limit_margin + 0.2
    target[j] = upper[j] + 0.2 if up else lower[j] - 0.2
    p.q_rest = target
    p.K_q = 20.0 * np.eye(model.dof)  # the posture spring pulls the joint itself past its limit
    H = np.asarray(model.forward_kinematics(target))
    scene = _Scene("joint_limits", p, lambda t: H, int(round(duration / p.period)), start=start)
    scene.info["joint"] = j
    return scene


def _zone_scene(robot: robots.Robot, duration: float) -> tuple[_Scene, float]:
    p, model = robot.params, robot.model
    p.E_max, p.P_max = 10.0, 100.0
    H0 = np.asarray(model.forward_kinematics(robot.q0))
    plane = float(H0[2, 3] - 0.25)
    p.zones = [seaic.Zone.half_space([0.0, 0.0, 1.0], [0.0, 0.0, plane], margin=0.05)]

    def down(t: float) -> np.ndarray:
        H = H0.copy()
        H[2, 3] -= min(0.5 * t, 0.45)  # 0.5 m/s down, to 0.2 m below the plane
        return H

    return _Scene("zones", p, down, int(round(duration / p.period))), plane


def _speed_scene(robot: robots.Robot, duration: float) -> _Scene:
    p, model = robot.params, robot.model
    p.E_max, p.P_max = 10.0, 100.0
    p.tcp_speed_limit = SPEED_LIMIT
    H0 = np.asarray(model.forward_kinematics(robot.q0))

    def fast(t: float) -> np.ndarray:
        H = H0.copy()
        H[1, 3] += 0.3 * np.sin(t / 0.3)  # 0.3 m amplitude, peak 1 m/s
        return H

    return _Scene("tcp_speed", p, fast, int(round(duration / p.period)))


def _stop_scenes(robot: robots.Robot, backend: str, duration: float) -> list[_Scene]:
    """The Fig. 7 reference with the limits off: a dry run finds the step of peak TCP speed, then a stop of each
    category starts there."""
    p = robot.params
    p.energy_limit = p.power_limit = False
    reference = reference_for(robot, robot.model)
    dry = _Scene("dry", p, reference, int(round(duration / p.period)))
    _loop(robot, backend, dry)
    speed = dry.columns["tip_speed"]
    peak = int(np.argmax(speed[1:])) + 1
    scenes = []
    for category in (2, 1):
        s = _Scene(f"stop_category_{category}", p, reference, peak + 1000, stop_at=peak, category=category)
        _loop(robot, backend, s)
        s.info["peak_speed"] = float(speed[peak])
        scenes.append(s)
    return scenes


def _stop_result(s: _Scene) -> dict:
    c, k0 = s.columns, s.stop_at
    assert k0 is not None
    speed = c["tip_speed"][k0:]
    at_rest = np.flatnonzero(speed < REST_SPEED)
    k_rest = int(at_rest[0]) if at_rest.size else None
    x = c["tip_position"]
    dist = float(np.max(np.linalg.norm(x[k0:] - x[k0], axis=1))) if k_rest is None else 0.0
    if k_rest is not None:
        dist = float(np.max(np.linalg.norm(x[k0 : k0 + k_rest + 1] - x[k0], axis=1)))
    return {
        "category": s.category,
        "speed_at_stop_m_per_s": float(c["tip_speed"][k0]),
        "time_to_rest_s": None if k_rest is None else k_rest * s.params.period,
        "distance_to_rest_m": dist,
        # the bounds the step before the stop reported (what a stop started then would need at most)
        "time_bound_s": float(c["stop_time_bound"][k0 - 1]),
        "distance_bound_m": float(c["stop_distance_bound"][k0 - 1]),
        "stopping_steps": int(np.sum(c["stopping"])),
        "faults": s.faults,
        "monitor_violations": _violations(s.monitor),
    }


def _violations(report: dict) -> int:
    return int(sum(v.get("count", 0) for v in report.values() if isinstance(v, dict)))


def run_safety(config: Optional[SafetyConfig] = None) -> dict:
    """Every scene of the module docstring; returns ``{"robot", "backend", "scenes", "safety_functions"}``."""
    cfg = config or SafetyConfig()
    name = cfg.robot if isinstance(cfg.robot, str) else cfg.robot.name

    def fresh() -> robots.Robot:
        return _robot(cfg.robot)

    joint = _joint_scene(fresh(), cfg.duration)
    _loop(fresh(), cfg.backend, joint)
    zone, plane = _zone_scene(fresh(), cfg.duration)
    _loop(fresh(), cfg.backend, zone)
    speed = _speed_scene(fresh(), cfg.duration)
    _loop(fresh(), cfg.backend, speed)
    stops = _stop_scenes(fresh(), cfg.backend, cfg.duration)
    stop = [_stop_result(s) for s in stops]
    scenes = _scenes(joint, zone, plane, speed, stop)
    functions = _functions(fresh().paper_arm, scenes, stop)
    return {
        "robot": name,
        "backend": cfg.backend,
        "scenes": scenes,
        "safety_functions": functions,
        "_runs": {"joint": joint, "zone": zone, "speed": speed, "stops": stops},
    }


def _scenes(joint: _Scene, zone: _Scene, plane: float, speed: _Scene, stop: list[dict]) -> dict[str, Any]:
    """What each scene measured: the worst excursion past each limit, how often each function acted, the faults and
    the monitor's violations."""
    below = plane - zone.columns["tip_position"][:, 2]
    z_speed = -np.diff(zone.columns["tip_position"][:, 2]) / zone.params.period
    entered = np.flatnonzero(below > -zone.params.zones[0].margin)
    scenes: dict[str, Any] = {
        "joint_limits": {
            "joint": joint.info["joint"],
            "margin_rad": joint.params.joint_limit_margin,
            "worst_past_limit_deg": float(np.degrees(np.max(joint.columns["q_past_limit"]))),
            "barrier_steps": int(np.sum(joint.columns["joint_limit_active"])),
        },
        "zones": {
            "plane_z_m": plane,
            "margin_m": zone.params.zones[0].margin,
            "approach_speed_m_per_s": float(z_speed[max(0, entered[0] - 1)]) if entered.size else None,
            "worst_below_plane_mm": float(1000.0 * np.max(below)),
            "barrier_steps": int(np.sum(zone.columns["zone_active"])),
        },
        "tcp_speed": {
            "limit_m_per_s": SPEED_LIMIT,
            "worst_m_per_s": float(np.max(speed.columns["tip_speed"][1:])),
            "limited_steps": int(np.sum(speed.columns["speed_limit_active"])),
        },
        "stop": stop,
    }
    for key, s in (("joint_limits", joint), ("zones", zone), ("tcp_speed", speed)):
        scenes[key]["faults"] = s.faults
        scenes[key]["monitor_violations"] = _violations(s.monitor)
    return scenes


def _functions(paper_arm: bool, scenes: dict[str, Any], stop: list[dict]) -> dict[str, dict]:
    """Each safety function's limit, its worst measured value and the episodes that measured it. On a robot other
    than the paper's (``paper_arm`` False) the stop's limits are the bounds the stop reported."""
    times = [r["time_to_rest_s"] if r["time_to_rest_s"] is not None else np.inf for r in stop]
    worst = {
        "joint_limits": max(0.0, scenes["joint_limits"]["worst_past_limit_deg"]),
        "zones": max(0.0, scenes["zones"]["worst_below_plane_mm"]),
        "tcp_speed": scenes["tcp_speed"]["worst_m_per_s"],
        "stop_time": float(max(times)),
        "stop_distance": float(max(r["distance_to_rest_m"] for r in stop)),
    }
    functions: dict[str, dict] = {
        k: {"limit": FUNCTIONS[k]["limit"], "worst": worst[k], "unit": FUNCTIONS[k]["unit"], "episodes": 1}
        for k in FUNCTIONS
    }
    if not paper_arm:
        functions["stop_time"]["limit"] = min(r["time_bound_s"] for r in stop)
        functions["stop_distance"]["limit"] = min(r["distance_bound_m"] for r in stop)
        functions["stop_time"]["unit"] += " (limit: the bound reported)"
        functions["stop_distance"]["unit"] += " (limit: the bound reported)"
    functions["stop_time"]["episodes"] = functions["stop_distance"]["episodes"] = len(stop)
    return functions


def verdict(out: dict) -> list[str]:
    """One line per broken promise (empty: every function within its limit, every stop within its bounds, no fault
    and no monitor violation in any scene)."""
    lines = []
    for name, f in out["safety_functions"].items():
        if not f["worst"] <= f["limit"]:
            lines.append(f"{name}: worst {f['worst']:.4g} {f['unit']} beyond the limit {f['limit']:.4g}")
    for r in out["scenes"]["stop"]:
        if r["time_to_rest_s"] is None or r["time_to_rest_s"] > r["time_bound_s"]:
            lines.append(
                f"stop (category {r['category']}): {r['time_to_rest_s']} s to rest, bound {r['time_bound_s']:.4g} s"
            )
        if r["distance_to_rest_m"] > r["distance_bound_m"]:
            lines.append(
                f"stop (category {r['category']}): {r['distance_to_rest_m']:.4g} m to rest, "
                f"bound {r['distance_bound_m']:.4g} m"
            )
    scenes = out["scenes"]
    for key in ("joint_limits", "zones", "tcp_speed"):
        if scenes[key]["faults"] or scenes[key]["monitor_violations"]:
            lines.append(
                f"{key}: {scenes[key]['faults']} faults, {scenes[key]['monitor_violations']} monitor violations"
            )
    for r in scenes["stop"]:
        if r["faults"] or r["monitor_violations"]:
            lines.append(f"stop (category {r['category']}): {r['faults']} faults, {r['monitor_violations']} violations")
    return lines


def summary(out: dict) -> dict:
    """What summary.json keeps: everything but the recorded runs."""
    return {k: v for k, v in out.items() if not k.startswith("_")}


def table(out: dict) -> str:
    rows = [f"safety functions on {out['robot']} ({out['backend']})", ""]
    rows.append(f"{'function':<15}{'worst':>12}{'limit':>10}  unit (UR e-Series tolerance)")
    for name, f in out["safety_functions"].items():
        rows.append(
            f"{name:<15}{f['worst']:>12.4g}{f['limit']:>10.4g}  {f['unit']} (UR: {FUNCTIONS[name]['ur_tolerance']:g})"
        )
    for r in out["scenes"]["stop"]:
        rows.append(
            f"stop category {r['category']}: from {r['speed_at_stop_m_per_s']:.3f} m/s, at rest after "
            f"{r['time_to_rest_s']} s and {1000 * r['distance_to_rest_m']:.2f} mm (bounds {r['time_bound_s']:.4f} s, "
            f"{1000 * r['distance_bound_m']:.2f} mm)"
        )
    return "\n".join(rows)


def figure(out: dict, path: str) -> str:
    """Four panels, one per scene; written to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = out["_runs"]
    fig, ax = plt.subplots(2, 2, figsize=(11, 7))
    j = runs["joint"].columns
    ax[0, 0].plot(j["time"], np.degrees(j["q_past_limit"]))
    ax[0, 0].axhline(0.0, color="k", lw=0.8)
    ax[0, 0].axhline(-np.degrees(runs["joint"].params.joint_limit_margin), color="k", ls=":", lw=0.8)
    ax[0, 0].set(title="joint ranges: reference 0.2 rad past a limit", xlabel="s", ylabel="deg past the nearest limit")
    z = runs["zone"].columns
    plane = out["scenes"]["zones"]["plane_z_m"]
    ax[0, 1].plot(z["time"], 1000 * (z["tip_position"][:, 2] - plane))
    ax[0, 1].axhline(0.0, color="k", lw=0.8)
    ax[0, 1].set(title="zones: reference through a plane at 0.5 m/s", xlabel="s", ylabel="TCP above the plane, mm")
    v = runs["speed"].columns
    ax[1, 0].plot(v["time"], v["tip_speed"])
    ax[1, 0].axhline(SPEED_LIMIT, color="k", lw=0.8)
    ax[1, 0].set(title="TCP speed limit 0.25 m/s, reference at 1 m/s", xlabel="s", ylabel="TCP speed, m/s")
    for s, r in zip(runs["stops"], out["scenes"]["stop"]):
        c, k0 = s.columns, s.stop_at
        t = c["time"][k0:] - c["time"][k0]
        ax[1, 1].semilogy(1000 * t, np.maximum(c["tip_speed"][k0:], 1e-7), label=f"category {r['category']}")
    ax[1, 1].axhline(REST_SPEED, color="k", lw=0.8)
    ax[1, 1].axvline(1000 * out["scenes"]["stop"][0]["time_bound_s"], color="r", ls=":", label="time bound")
    ax[1, 1].set(title="protective stop at the Fig. 7 peak speed", xlabel="ms after the stop", ylabel="TCP speed, m/s")
    ax[1, 1].set_xlim(0, 100)
    ax[1, 1].legend()
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
