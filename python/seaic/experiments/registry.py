"""Every experiment ``seaic run NAME`` runs, as one small protocol (``Experiment``), and the registry the command line
builds its choices from.

An experiment is configured from keyword options (``configure(**options)``: only the options it lists in
``options``; the command line refuses any other by name), run (``run(config) -> out``), written (``files(out,
folder)``: its CSVs and figures; ``results(out)``: the runs summary.json keeps by name; ``summary(out, config)``:
further entries of summary.json), shown (``table(out)``) and judged (``verdict(out)``: one line per broken promise,
empty when none broke; ``ok(out)``: the line printed then). The options are the command line's, by their Python
names: ``duration`` (s), ``backend`` ("pybullet" or "mujoco"), ``robot`` (a ``seaic.robots.Robot``), ``gui``,
``drive_inertia_scale``, ``joint_friction`` (N m), ``tank_policy``, ``tank_budget`` (J), ``tank_refill_power`` (W),
``body_region``; an option not given is not passed.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Optional

from ..harness import ExperimentResult
from .comanipulation import run_comanipulation
from .common import RunConfig, verdict
from .crosscheck import crosscheck_table, run_crosscheck
from .files import write_outputs
from .onedof import run_onedof
from .report import paper_table
from .tanks import run_tanks

#: The paper's experiments and their default durations, s.
PAPER = {"comanipulation": 60.0, "tanks": 30.0, "onedof": 20.0}
#: The options of the paper's arm experiments (onedof is a mass on a line: duration only).
ARM_OPTIONS = frozenset(
    {
        "duration",
        "backend",
        "robot",
        "urdf",
        "gui",
        "drive_inertia_scale",
        "joint_friction",
        "tank_policy",
        "tank_budget",
        "tank_refill_power",
    }
)


def _none(out: Any, folder: str) -> list[str]:
    return []


def _no_results(out: Any) -> list[ExperimentResult]:
    return []


def _no_summary(out: Any, config: Any) -> dict:
    return {}


@dataclass(frozen=True)
class Experiment:
    """One ``seaic run NAME`` (see the module's docstring for the protocol)."""

    name: str
    help: str
    #: the options ``configure`` takes ("urdf": the robot may be any URDF, not only a preset)
    options: frozenset[str]
    configure: Callable[..., Any]
    run: Callable[[Any], Any]
    table: Callable[[Any], str]
    verdict: Callable[[Any], list[str]]
    ok: Callable[[Any], str]
    files: Callable[[Any, str], list[str]] = field(default=_none)
    results: Callable[[Any], list[ExperimentResult]] = field(default=_no_results)
    summary: Callable[[Any, Any], dict] = field(default=_no_summary)
    #: the runs a viewer draws (seaic run --rerun), where they are not ``results`` (those go to summary.json);
    #: None: ``results``
    viewed: Optional[Callable[[Any], list[ExperimentResult]]] = None
    #: s, the longest run's when ``duration`` is not given, checked against the memory its time series take; None:
    #: only a given duration is checked (the experiment records less than every step, or little)
    default_duration: Optional[float] = None


def _progress(label: str) -> None:
    print(f"  {label}", file=sys.stderr)


# ------------------------------------------------------------------------------------ the paper's experiments
def _paper(names: tuple[str, ...]):
    """configure(**options) for the paper's experiments ``names``: one (name, config) per run."""

    def configure(
        duration=None,
        robot=None,
        backend="pybullet",
        gui=False,
        drive_inertia_scale=1.0,
        joint_friction=None,
        tank_policy=None,
        tank_budget=None,
        tank_refill_power=None,
    ):
        runs: list[tuple[str, Any]] = []
        for name in names:
            d = duration if duration is not None else PAPER[name]
            if name == "onedof":  # a mass on a line: the arm's options are not its
                runs.append((name, d))
                continue
            cfg = RunConfig(
                backend=backend,
                duration=d,
                gui=gui,
                drive_inertia_scale=drive_inertia_scale,
                joint_friction=joint_friction or 0.0,
                progress=True,
                tank_policy=tank_policy,
                tank_budget=tank_budget,
                tank_refill_power=tank_refill_power,
            )
            if robot is not None:
                cfg.robot = robot
            runs.append((name, cfg))
        return runs

    return configure


def _run_paper(runs) -> list[ExperimentResult]:
    out = []
    for name, cfg in runs:
        if name == "onedof":
            out.append(run_onedof(cfg, progress=True))
        else:
            out.append(run_comanipulation(cfg) if name == "comanipulation" else run_tanks(cfg))
    return out


def _written(results: list[ExperimentResult], folder: str) -> list[str]:
    return [path for r in results for path in write_outputs(r, folder)]


def _monitor_ok(results: list[ExperimentResult]) -> str:
    steps = sum(r.summary["monitor"]["steps"] for r in results if "monitor" in r.summary)
    return (
        f"monitor: no violation in {steps} monitored steps (energy, power, tank ledger); tank balance <= 1e-9 J, "
        "no deficit, no fault"
    )


def _paper_experiment(name: str, names: tuple[str, ...], help: str) -> Experiment:
    return Experiment(
        name=name,
        help=help,
        options=frozenset({"duration"}) if names == ("onedof",) else ARM_OPTIONS,
        configure=_paper(names),
        run=_run_paper,
        files=_written,
        results=lambda out: out,
        table=paper_table,
        verdict=verdict,
        ok=_monitor_ok,
        default_duration=max(PAPER[n] for n in names),
    )


# ------------------------------------------------------------------------------------ the experiments beyond
def _crosscheck() -> Experiment:
    def configure(duration=None):
        return 1.0 if duration is None else duration / 60.0

    def run(scale: float) -> dict:
        results = run_crosscheck(scale, progress=True)
        flat = [r for by_backend in results.values() for r in by_backend.values()]
        for r in flat:
            r.name = f"{r.name}_{r.summary['simulator']}"
        return {"results": flat, "table": crosscheck_table(results)}

    return Experiment(
        name="crosscheck",
        help="Fig. 7 and Fig. 8 on PyBullet and MuJoCo, side by side",
        options=frozenset({"duration"}),
        configure=configure,
        run=run,
        results=lambda out: out["results"],
        summary=lambda out, config: {"crosscheck": out["table"][1]},
        table=lambda out: out["table"][0],
        verdict=lambda out: verdict(out["results"]),
        ok=lambda out: _monitor_ok(out["results"]),
    )


def _collision() -> Experiment:
    from .. import collision, iso15066

    def configure(robot=None, backend="pybullet", duration=None, body_region="all"):
        if body_region != "all" and body_region not in iso15066.body_regions():
            raise ValueError(f"--body-region {body_region}: not one of all, {', '.join(iso15066.body_regions())}")
        config = collision.CollisionConfig(backend=backend)
        if robot is not None:
            config.robot = robot
        if duration is not None:
            config.duration = duration
        return config, None if body_region == "all" else [body_region]

    def run(configured):
        config, regions = configured
        return collision.run_collisions(regions, config, progress=_progress)

    return Experiment(
        name="collision",
        help="the ISO/TS 15066 bench: the arm against a measuring plate per body region, limits off and on",
        options=frozenset({"robot", "backend", "duration", "body_region"}),
        configure=configure,
        run=run,
        files=collision.write_outputs,
        viewed=lambda out: [r for cases in out.values() for r in cases.values()],
        summary=lambda out, configured: collision.summary(out, configured[0]),
        table=collision.table,
        verdict=collision.verdict,
        ok=lambda out: "collision: with the limits from the region, every contact stayed within the permissible forces",
    )


def _autonomy() -> Experiment:
    from .. import autonomy
    from ..harness import write_csv

    def configure(robot=None, backend="pybullet", duration=None, joint_friction=None):
        config = autonomy.AutonomyConfig(backend=backend, progress=True)
        if robot is not None:
            config.robot = robot
        if duration is not None:
            config.duration = duration
            config.calibration = min(config.calibration, max(duration, 20.0))
        if joint_friction is not None:
            config.joint_friction = joint_friction
        return config

    def files(out, folder: str) -> list[str]:
        results = list(out["policies"].values())
        paths = [os.path.join(folder, f"{r.name}.csv") for r in results]
        for r, path in zip(results, paths):
            write_csv(r, path)
        return paths + [autonomy.figure(out, os.path.join(folder, "autonomy.png"))]

    return Experiment(
        name="autonomy",
        help="the three tank policies on the paper's task with joint friction, the budget sized for it",
        options=frozenset({"robot", "backend", "duration", "joint_friction"}),
        configure=configure,
        run=autonomy.run_autonomy,
        files=files,
        results=lambda out: list(out["policies"].values()),
        summary=lambda out, config: {"autonomy": autonomy.summary(out)},
        table=autonomy.table,
        verdict=autonomy.verdict,
        ok=lambda out: (
            "autonomy: E_tot <= E_max, P_c <= P_max, tank balance <= 1e-9 J and no monitor violation, every policy"
        ),
    )


def _scenes(name: str, module, make_config, run, summary, help: str, ok: str, viewed=None) -> Experiment:
    """A scripted-scene experiment on a preset (contact, safety): one figure, summary.json, the table, the verdict."""

    def configure(robot=None, backend="pybullet", duration=None):
        config = make_config(backend=backend)
        if robot is not None:
            config.robot = robot
        if duration is not None:
            config.duration = duration
        return config

    return Experiment(
        name=name,
        help=help,
        options=frozenset({"robot", "backend", "duration"}),
        configure=configure,
        run=run,
        files=lambda out, folder: [module.figure(out, os.path.join(folder, f"{name}.png"))],
        summary=lambda out, config: summary(out),
        table=module.table,
        verdict=module.verdict,
        ok=lambda out: ok,
        viewed=viewed,
    )


def _contact() -> Experiment:
    from .. import contact

    return _scenes(
        "contact",
        contact,
        contact.ContactConfig,
        lambda config: contact.run_contact(config, progress=_progress),
        lambda out: {"contact": contact.summary(out)},
        "detection and each reaction at a collision, and a push with a wrench feedforward",
        "contact: detected within 20 ms by every reaction, no false detection, no fault, E_tot <= E_max, P_c <= P_max",
        viewed=lambda out: [*out["reactions"].values(), out["feedforward"]],
    )


def _safety() -> Experiment:
    from .. import safety

    return _scenes(
        "safety",
        safety,
        safety.SafetyConfig,
        safety.run_safety,
        safety.summary,
        "a scripted scene per safety function: joint ranges, a zone, the TCP speed limit, the protective stop",
        "safety: every function within its limit, every stop within its reported bounds, no fault, no monitor "
        "violation",
    )


#: Every experiment by name, in the order the command line lists them; each made on first use (get()).
_MAKERS: dict[str, Callable[[], Experiment]] = {
    "comanipulation": lambda: _paper_experiment(
        "comanipulation", ("comanipulation",), "Fig. 7: limits off, on, on with a simulated hand pushing"
    ),
    "tanks": lambda: _paper_experiment("tanks", ("tanks",), "Fig. 8: the tanks through a 1 s force pulse"),
    "onedof": lambda: _paper_experiment("onedof", ("onedof",), "the 1-DOF controller on a mass with friction"),
    "all": lambda: _paper_experiment("all", tuple(PAPER), "comanipulation, tanks and onedof in one set of outputs"),
    "collision": _collision,
    "crosscheck": _crosscheck,
    "autonomy": _autonomy,
    "contact": _contact,
    "safety": _safety,
}


def names() -> tuple[str, ...]:
    """The experiments' names, in the command line's order."""
    return tuple(_MAKERS)


def get(name: str) -> Experiment:
    """The experiment called ``name``. @throws ValueError naming the known ones."""
    if name not in _MAKERS:
        raise ValueError(f"experiment: '{name}' is not one of {', '.join(_MAKERS)}")
    return _MAKERS[name]()
