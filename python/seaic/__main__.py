"""Command line of seaic.

seaic run collision [--robot lwr4|iiwa14|panda] [--body-region REGION|all] [--out DIR] [--duration S]
seaic run contact [--robot R] [--sim pybullet|mujoco] [--out DIR]
seaic run autonomy [--duration S] [--joint-friction F] [--robot R] [--sim pybullet|mujoco] [--out DIR]
seaic run comanipulation|tanks|onedof|all [--out DIR] [--duration S] [--gui] [--drive-inertia-scale X]
                                          [--joint-friction F] [--tank-policy per_joint|shared|budgeted]
                                          [--tank-budget J] [--tank-refill-power W]
                                          [--robot lwr4|iiwa14|panda | --urdf PATH --base LINK --tip LINK [--q0 Q]]
seaic campaign --episodes N [--seed S] [--robot R] [--duration S] [--workers W | --scheduler ADDR] [--out DIR]
               [--force-new]
seaic campaign --replay ID (--out DIR | [--seed S] [--robot R] [--duration S]) [--json]
seaic demo
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
import warnings
from typing import NoReturn

import numpy as np


def _demo() -> int:
    import seaic

    model = seaic.lwr4()
    q = seaic.robots.ELBOW_LOW  # the well-conditioned elbow-low posture
    np.set_printoptions(precision=4, suppress=True, linewidth=120)
    print(f"{model!r}: joints {', '.join(model.joint_names)}")
    print("q (deg):", np.rad2deg(q))
    print("tip pose H_t^0:\n", model.forward_kinematics(q))
    print("mass matrix M(q) (kg m^2):\n", model.mass_matrix(q))
    print("gravity torques G(q) (N m):", model.gravity_torques(q))
    return 0


#: Recorded columns per control step, bytes (about 180 float64 values for a 7-joint arm, with margin).
BYTES_PER_STEP = 2048


class _Parser(argparse.ArgumentParser):
    """argparse, answering a bad argument in one line (and exit code 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _finite(name: str, lo: float, hi: float = float("inf"), lo_open: bool = False):
    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not np.isfinite(x):
            raise argparse.ArgumentTypeError(f"{text}: must be finite")
        if x < lo or (lo_open and x == lo) or x > hi:
            bound = f"> {lo:g}" if lo_open else f">= {lo:g}"
            raise argparse.ArgumentTypeError(
                f"{text}: must be {bound}" + (f" and <= {hi:g}" if hi < float("inf") else "")
            )
        return x

    return parse


def _plant(name: str):
    """An option of the simulated arm: finite and inside its physical range (``seaic.sim.PLANT_RANGES``)."""
    from .sim import PLANT_RANGES

    lo, hi, unit = PLANT_RANGES[name]
    finite = _finite("--" + name.replace("_", "-"), lo)

    def parse(text: str) -> float:
        x = finite(text)
        if x > hi:
            where = f"[{lo:g}, {hi:g}]" + (f" {unit}" if unit else "")
            raise argparse.ArgumentTypeError(f"{text}: outside the physical range {where} (seaic.sim.PLANT_RANGES)")
        return x

    return parse


def _fail(message: str, command: str = "run") -> NoReturn:
    """One line on stderr, exit code 2: what a bad argument gets (``command``: the subcommand it names)."""
    print(f"seaic {command}: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _check_duration(duration: float, period: float = 1e-3) -> None:
    if duration < period:
        _fail(f"--duration {duration:g}: must be at least one control period ({period:g} s)")
    try:
        available = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError):
        available = 8 << 30
    need = duration / period * BYTES_PER_STEP
    if need > 0.5 * available:
        fit = 0.5 * available / BYTES_PER_STEP * period
        _fail(
            f"--duration {duration:g}: would record about {need / 2**30:.3g} GiB of "
            f"time series; at most {fit:.3g} s fit in half of the free memory here"
        )


def _check_out(out: str) -> None:
    if not out:
        _fail("--out: empty path")
    if os.path.exists(out) and not os.path.isdir(out):
        _fail(f"--out {out}: exists and is not a directory")
    try:
        os.makedirs(out, exist_ok=True)
        probe = os.path.join(out, f".seaic-probe-{os.getpid()}")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError as e:
        _fail(f"--out {out}: cannot write there ({e.strerror})")


def _outputs(out: str):
    """The output set for --out (exit 2 if the folder cannot be one, or another run is writing it)."""
    from .outputs import OutputInUse, OutputSet

    _check_out(out)
    try:
        return OutputSet(out)
    except OutputInUse as e:
        _fail(f"--out {e}")


def _add_to_summary(path: str, extra: dict) -> None:
    """Adds ``extra``'s entries to the summary.json at ``path``."""
    from .harness import json_default

    with open(path) as f:
        content = json.load(f)
    content.update(extra)
    with open(path, "w") as f:
        json.dump(content, f, indent=2, default=json_default)


def report(problems: list[str], ok: str) -> int:
    """Prints the first broken guarantee (exit 1) or ``ok`` (exit 0)."""
    if problems:
        more = f" (and {len(problems) - 1} more, see summary.json)" if len(problems) > 1 else ""
        print("\nVIOLATION: " + problems[0] + more)
        return 1
    print("\n" + ok)
    return 0


#: ``seaic run`` options by their Python names (the experiments' ``options``) and the arguments that give them.
_OPTION_FLAGS = {
    "duration": "--duration",
    "backend": "--sim",
    "robot": "--robot",
    "urdf": "--urdf",
    "gui": "--gui",
    "drive_inertia_scale": "--drive-inertia-scale",
    "joint_friction": "--joint-friction",
    "tank_policy": "--tank-policy",
    "tank_budget": "--tank-budget",
    "tank_refill_power": "--tank-refill-power",
    "body_region": "--body-region",
}


def _given(args) -> dict:
    """The ``seaic run`` options given on the command line, by their Python names (the arm as a Robot)."""
    given = {}
    for name in _OPTION_FLAGS:
        if name in ("robot", "urdf"):
            continue
        value = getattr(args, "sim" if name == "backend" else name)
        if value is not None and value is not False:
            given[name] = value
    return given


def _run(args) -> int:
    """seaic run NAME: the experiment's protocol (seaic.experiments.registry) from configuration to verdict."""
    from .experiments import registry, write_summary

    experiment = registry.get(args.experiment)
    options = _given(args)
    refused = [_OPTION_FLAGS[k] for k in options if k not in experiment.options]
    if args.urdf is not None and "urdf" not in experiment.options:
        refused.append("--urdf (it runs on a preset: --robot)")
    if (args.robot is not None or args.base is not None) and "robot" not in experiment.options:
        refused.append("--robot")
    if refused:
        _fail(f"{args.experiment} does not take {', '.join(refused)}")
    if "robot" in experiment.options:
        options["robot"] = _robot(args)
    duration = options.get("duration", experiment.default_duration)
    if duration is not None:
        _check_duration(duration)
    if "tank_policy" in experiment.options:
        _check_tank_args(args, options["robot"].params.P_max)
    try:
        config = experiment.configure(**options)
    except ValueError as e:
        _fail(str(e))
    outputs = _outputs(args.out)
    t0 = time.perf_counter()
    with outputs:
        out = experiment.run(config)
        staged = experiment.files(out, outputs.staging)
        summary = write_summary(experiment.results(out), outputs.staging, files=staged)
        extra = experiment.summary(out, config)
        if extra:
            _add_to_summary(summary, extra)
        written = outputs.commit([os.path.basename(p) for p in staged] + ["summary.json"])
    run_time = time.perf_counter() - t0
    print(experiment.table(out))
    print(f"\nwrote {len(written)} files to {args.out} in {run_time:.1f} s:")
    for p in written:
        print("  " + p)
    if args.rerun is not None or args.rerun_spawn:
        _record_rerun((experiment.viewed or experiment.results)(out), args, run_time)
    return report(experiment.verdict(out), experiment.ok(out))


def _record_rerun(results, args, run_time: float) -> None:
    """seaic run --rerun FILE.rrd / --rerun-spawn: the arm results recorded after the run, the cost said."""
    from .viewer import rerun_log

    t0 = time.perf_counter()
    count = rerun_log.record(results, args.rerun, spawn=args.rerun_spawn)
    cost = time.perf_counter() - t0
    where = args.rerun if args.rerun is not None else "the viewer"
    share = 100 * cost / max(run_time, 1e-9)
    print(f"rerun: {count} arm run(s) to {where} in {cost:.1f} s ({share:.0f} % of the run's {run_time:.1f} s)")
    if count == 0:
        print("rerun: this experiment has no arm run to record (only arm experiments are drawn)", file=sys.stderr)


def _check_tank_args(args, P_max: float) -> None:
    budget_args = args.tank_budget is not None or args.tank_refill_power is not None
    if args.tank_policy == "budgeted" and (args.tank_budget is None or args.tank_refill_power is None):
        _fail("--tank-policy budgeted needs --tank-budget J and --tank-refill-power W")
    if budget_args and args.tank_policy != "budgeted":
        _fail("--tank-budget and --tank-refill-power go with --tank-policy budgeted")
    if args.tank_refill_power is not None and args.tank_refill_power > P_max:
        _fail(f"--tank-refill-power {args.tank_refill_power:g}: must be <= the robot's P_max ({P_max:g} W)")


def _robot(args):
    """The arm the experiments run on: a preset, or a URDF given on the command line (exit 2 if it is bad)."""
    import seaic
    from seaic import robots

    if args.urdf is None:
        if args.base is not None or args.tip is not None or args.q0 is not None:
            _fail("--base, --tip and --q0 go with --urdf")
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")  # the preset's docs say what
            return robots.get(args.robot or "lwr4")
    if args.robot is not None:
        _fail("--robot and --urdf: give one of them")
    if args.base is None or args.tip is None:
        _fail("--urdf needs --base LINK and --tip LINK")
    q0 = None
    if args.q0 is not None:
        try:
            q0 = np.array([float(v) for v in args.q0.replace(",", " ").split()])
        except ValueError:
            _fail(f"--q0 {args.q0!r}: not a list of numbers (rad, comma or space separated)")
        if not np.all(np.isfinite(q0)):
            _fail(f"--q0 {args.q0!r}: must be finite")
    with warnings.catch_warnings(record=True) as caught:  # shown as one line each, and only if it loads
        warnings.simplefilter("always")
        try:
            robot = robots.from_urdf(args.urdf, args.base, args.tip, q0=q0)
        except (seaic.Error, ValueError) as e:
            _fail(f"--urdf {args.urdf}: " + " ".join(str(e).split()))
    for w in caught:
        print(f"seaic run: note: {w.message}", file=sys.stderr)
    return robot


def _campaign(args) -> int:
    """seaic campaign: randomized episodes in C++ on Dask (seaic.campaign); --replay one of them."""
    try:
        from . import campaign
    except ImportError as e:  # pragma: no cover - the dependency is declared
        _fail(f"needs {e.name}", "campaign")
    if args.replay is not None:
        return _campaign_replay(campaign, args)
    if args.rerun is not None:
        _fail("--rerun goes with --replay ID", "campaign")
    if args.episodes is None:
        _fail("--episodes N (or --replay ID)", "campaign")
    if args.json:
        _fail("--json goes with --replay", "campaign")
    if args.scheduler is None and (args.tls_ca_file or args.tls_cert or args.tls_key):
        _fail("--tls-ca-file, --tls-cert and --tls-key go with --scheduler tls://HOST:PORT", "campaign")
    if args.scheduler is not None and args.workers is not None:
        _fail("--workers goes with the LocalCluster (no --scheduler): the scheduler's workers run it", "campaign")
    out = args.out if args.out is not None else DEFAULT_CAMPAIGN_OUT
    config = campaign.CampaignConfig(
        episodes=args.episodes,
        seed=args.seed if args.seed is not None else 0,
        robot=args.robot or "lwr4",
        duration=args.duration if args.duration is not None else 10.0,
        workers=args.workers if args.workers is not None else 2,
        scheduler=args.scheduler,
        tls_ca_file=args.tls_ca_file,
        tls_cert=args.tls_cert,
        tls_key=args.tls_key,
        batch=args.batch,
        faulty=tuple(args.inject_fault),
    )
    try:
        campaign._validate(config)
        if not args.force_new:
            campaign.check_spec(config, out)
    except ValueError as e:
        _fail(_option_message(str(e)), "campaign")
    from tqdm import tqdm

    with tqdm(total=args.episodes, unit="episode", disable=not sys.stderr.isatty(), file=sys.stderr) as bar:

        def progress(done: int, total: int) -> None:
            bar.n = done
            bar.refresh()

        try:
            summary = campaign.run_campaign(config, out, progress, force_new=args.force_new)
        except KeyboardInterrupt:
            done = len(campaign.done_ids(os.path.join(out, "episodes.csv")))
            print(
                f"seaic campaign: interrupted; {os.path.join(out, 'episodes.csv')} keeps the {done} episodes "
                "finished (summary.json describes them); the same command resumes",
                file=sys.stderr,
            )
            return 130
    print(campaign.report(summary))
    print(f"\nwrote {os.path.join(out, 'episodes.csv')} and summary.json")
    return 1 if summary["violations"] else 0


DEFAULT_CAMPAIGN_OUT = "seaic-campaign"


def _option_message(text: str) -> str:
    """A library error ("seed: must be ...") as the command line says it ("--seed ...")."""
    field, sep, rest = text.partition(": ")
    option = {"faulty": "--inject-fault"}.get(field, "--" + field)
    known = ("episodes", "seed", "robot", "duration", "workers", "batch", "faulty", "scheduler")
    return f"{option}: {rest}" if sep and field in known else text


def _campaign_replay(campaign, args) -> int:
    """--replay ID: the episode of --out's campaign (its stored spec), or of the options given."""
    given = {"seed": args.seed, "robot": args.robot, "duration": args.duration}
    if args.out is not None:
        try:
            spec = campaign.stored_spec(args.out)
            if spec is None:
                _fail(f"--out {args.out}: holds no campaign to replay from", "campaign")
            config = campaign.config_from(spec, episodes=max(args.replay + 1, 1))
        except ValueError as e:
            _fail(f"--out {args.out}: {e}", "campaign")
        for key, value in given.items():
            if value is not None and value != getattr(config, key):
                _fail(
                    f"--{key} {value}: --out {args.out} holds a campaign with --{key} {getattr(config, key)}",
                    "campaign",
                )
        if args.inject_fault:
            _fail("--inject-fault: with --out the campaign's own injected faults are replayed", "campaign")
    else:
        config = campaign.CampaignConfig(
            episodes=args.replay + 1,
            seed=args.seed if args.seed is not None else 0,
            robot=args.robot or "lwr4",
            duration=args.duration if args.duration is not None else 10.0,
            faulty=tuple(i for i in args.inject_fault if i == args.replay),
        )
        if any(i != args.replay for i in args.inject_fault):
            _fail("--inject-fault: with --replay ID only ID itself can carry the fault", "campaign")
    try:
        campaign._validate(config)
    except ValueError as e:
        _fail(_option_message(str(e)), "campaign")
    spec = campaign.draw_spec(args.replay, config.seed, config.robot, config.duration)
    if args.replay in config.faulty:
        spec["fault_power"] = 3.0 * spec["params"]["P_max"]
    if args.rerun is not None:
        from .viewer import rerun_log

        row, result = campaign.replay_trace(spec)
        rerun_log.record([result], args.rerun)
        print(f"seaic campaign: episode {args.replay} recorded to {args.rerun}", file=sys.stderr)
    else:
        row = campaign.run_episode(spec)
    print(json.dumps({"spec": spec, "result": row}, indent=1) if args.json else json.dumps(row, indent=1))
    return 1 if row["violated"] else 0


def _count(name: str, lo: int):
    def parse(text: str) -> int:
        try:
            x = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if x < lo:
            raise argparse.ArgumentTypeError(f"{text}: must be >= {lo}")
        return x

    return parse


def _campaign_parser(sub) -> None:
    c = sub.add_parser("campaign", help="randomized closed-loop episodes in C++ on Dask (safety evidence at scale)")
    c.add_argument("--episodes", type=_count("--episodes", 1), default=None, help="how many episodes (ids 0..N-1)")
    c.add_argument("--seed", type=_count("--seed", 0), default=None, help="the campaign's seed (default 0)")
    from . import robots

    c.add_argument("--robot", choices=robots.names(), default=None, help="a preset (default lwr4)")
    c.add_argument(
        "--duration", type=_finite("--duration", 0.0, lo_open=True), default=None, help="s per episode (default 10)"
    )
    c.add_argument(
        "--workers", type=_count("--workers", 1), default=None, help="LocalCluster worker processes (default 2)"
    )
    c.add_argument("--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:PORT or tls://HOST:PORT")
    c.add_argument("--tls-ca-file", default=None, help="TLS: the CA certificate (with --scheduler tls://...)")
    c.add_argument("--tls-cert", default=None, help="TLS: this client's certificate")
    c.add_argument("--tls-key", default=None, help="TLS: this client's private key")
    c.add_argument("--batch", type=_count("--batch", 0), default=0, help="episodes per Dask task (default: automatic)")
    c.add_argument(
        "--out",
        default=None,
        help=f"output directory (default: {DEFAULT_CAMPAIGN_OUT}); holds one campaign spec, resumes it",
    )
    c.add_argument(
        "--force-new", action="store_true", help="start the campaign in --out over, discarding the episodes there"
    )
    c.add_argument(
        "--replay",
        type=_count("--replay", 0),
        default=None,
        help="run episode ID alone, here, and print its result (with --out: of the campaign stored there)",
    )
    c.add_argument("--json", action="store_true", help="with --replay: print the spec too")
    c.add_argument("--rerun", metavar="FILE.rrd", default=None, help="with --replay: record the episode for Rerun")
    c.add_argument(
        "--inject-fault",
        type=_count("--inject-fault", 0),
        action="append",
        default=[],
        help="test the tooling: episode ID's drive adds 3 P_max of power along the motion (repeatable)",
    )


def _identify_payload_parser(sub) -> None:
    from . import robots

    c = sub.add_parser(
        "identify-payload",
        help="estimate a payload's mass and centre of mass from rest poses, on the simulator (seaic.payload)",
    )
    c.add_argument("--robot", choices=robots.names(), default="iiwa14", help="a preset (default iiwa14)")
    c.add_argument(
        "--mass", type=_finite("--mass", 0.0, lo_open=True), default=1.5, help="the mounted payload, kg (default 1.5)"
    )
    c.add_argument(
        "--com",
        default="0.01,-0.02,0.05",
        help="its centre of mass in the tip frame, m, comma separated (default 0.01,-0.02,0.05)",
    )
    c.add_argument("--sim", choices=("mujoco", "pybullet"), default="mujoco", help="the simulator (default mujoco)")
    c.add_argument("--poses", type=_count("--poses", 2), default=6, help="rest poses (default 6)")
    c.add_argument("--json", action="store_true", help="print the result as JSON")


def _fri_parsers(sub) -> None:
    e = sub.add_parser(
        "fri-emulator",
        help="play a KUKA KRC 2 with FRI 1.0 on a simulated LWR 4+ for a remote such as seaic-fri-host",
    )
    e.add_argument("--port", type=_count("--port", 0), default=0, help="this KRC's UDP port (default: any free one)")
    e.add_argument("--to", required=True, help="the remote, HOST:PORT (e.g. 127.0.0.1:49938)")
    e.add_argument("--sim", choices=("mujoco", "pybullet"), default="mujoco", help="the simulator (default mujoco)")
    e.add_argument("--duration", type=_finite("--duration", 0.0, lo_open=True), default=10.0, help="s (default 10)")
    e.add_argument("--loss", type=_finite("--loss", 0.0), default=0.0, help="share of measurements lost, [0, 1)")
    e.add_argument("--delay", type=_finite("--delay", 0.0), default=0.0, help="ms, the length of a delay spike")
    e.add_argument(
        "--delay-share", type=_finite("--delay-share", 0.0), default=0.01, help="share of measurements delayed"
    )
    e.add_argument("--lockstep", action="store_true", help="wait for each answer instead of keeping 1 kHz")
    e.add_argument("--seed", type=_count("--seed", 0), default=0, help="the loss and delay draws' seed")
    f = sub.add_parser("franka", help="seaic on a Franka Panda through pylibfranka (or on its simulated stand-in)")
    where = f.add_mutually_exclusive_group(required=True)
    where.add_argument("--ip", help="the robot's (control unit's) address")
    where.add_argument(
        "--stand-in", choices=("mujoco", "pybullet"), help="a simulated Panda with pylibfranka's interface"
    )
    f.add_argument("--duration", type=_finite("--duration", 0.0, lo_open=True), default=10.0, help="s (default 10)")
    f.add_argument(
        "--e-max", type=_finite("--e-max", 0.0, lo_open=True), default=None, help="J (default: the preset's)"
    )
    f.add_argument(
        "--p-max", type=_finite("--p-max", 0.0, lo_open=True), default=None, help="W (default: the preset's)"
    )
    f.add_argument(
        "--reference",
        choices=("hold", "task"),
        default="hold",
        help="hold the first pose (default) or the task: 0.3 sin(2 pi t / 4) m along base y from it",
    )
    f.add_argument("--ignore-realtime", action="store_true", help="libfranka's RealtimeConfig.kIgnore")
    f.add_argument("--json", action="store_true", help="print the report as JSON")
    h = sub.add_parser("fri-host", help="run seaic-fri-host (the C++ host shipped with this package); see --help")
    h.add_argument("host_args", nargs=argparse.REMAINDER, help="seaic-fri-host's own arguments")


def _viewer_parsers(sub) -> None:
    v = sub.add_parser("view", help="open a run in the Rerun viewer (an .rrd, or a seaic run output folder)")
    v.add_argument("target", metavar="RUN_DIR|FILE.rrd")
    v.add_argument("--screenshot", metavar="FILE.png", default=None, help="save a screenshot and quit")
    m = sub.add_parser("export-mcap", help="a seaic run output folder's telemetry as MCAP (Foxglove, PlotJuggler)")
    m.add_argument("run_dir", metavar="RUN_DIR")
    m.add_argument("--mcap", metavar="FILE.mcap", default=None, help="the output (default RUN_DIR/telemetry.mcap)")


def _view(args) -> int:
    from .viewer import rerun_log

    try:
        path = rerun_log.recording_in(args.target)
    except ValueError as e:
        _fail(str(e), "view")
    command = rerun_log.viewer_command(path, args.screenshot)
    print("seaic view: " + " ".join(command), flush=True)
    return subprocess.call(command)


def _export_mcap(args) -> int:
    from .viewer import mcap_export

    try:
        path, counts = mcap_export.export(args.run_dir, args.mcap)
    except ValueError as e:
        _fail(str(e), "export-mcap")
    print(f"seaic export-mcap: wrote {path}: {len(counts)} channels")
    for topic, n in counts.items():
        print(f"  {topic}: {n} messages")
    return 0


def _fri_emulator(args) -> int:
    from .hardware import fri_emulator

    host, _, port = args.to.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        _fail(f"--to {args.to}: expected HOST:PORT")
    cfg = fri_emulator.EmulatorConfig(
        to=(host, int(port)),
        port=args.port,
        sim=args.sim,
        duration=args.duration,
        loss=args.loss,
        delay=args.delay / 1000.0,
        delay_share=args.delay_share if args.delay > 0 else 0.0,
        lockstep=args.lockstep,
        seed=args.seed,
    )
    try:
        cfg.validate()
    except ValueError as e:
        _fail(str(e))
    r = fri_emulator.run_emulator(cfg, on_ready=lambda p: print(f"fri-emulator: KRC on UDP port {p}", flush=True))
    print(
        f"fri-emulator: {r.periods} periods, {r.sent} sent, {r.dropped} lost, {r.delayed} delayed, {r.answered} "
        f"answered, {r.late} late, {r.foreign} foreign, {r.refused} refused; {r.command_periods} in command mode; "
        f"{r.overruns} schedule overruns of its own"
        + (", ended: the remote stopped answering" if r.ended_by_silence else "")
    )
    return 0


def _franka(args) -> int:
    from ._core import InvalidParameter
    from .hardware import franka

    try:
        model, _, controller, monitor = franka.panda_setup(args.e_max, args.p_max)
    except InvalidParameter as e:
        _fail(str(e), "franka")
    if args.stand_in:
        from .hardware import franka_standin

        robot = franka_standin.Robot(backend=args.stand_in)
    else:
        try:
            robot = franka.connect(args.ip, args.ignore_realtime)
        except ImportError:
            _fail("pylibfranka is not installed: pip install pylibfranka", "franka")
    reference = None
    if args.reference == "task":
        from .experiments.common import reference_for
        from .robots import get

        reference = reference_for(get("panda"), model)
    report = franka.run_franka(
        robot, model, controller, monitor, franka.FrankaConfig(duration=args.duration), reference
    )
    if args.json:
        print(json.dumps({k: v for k, v in dataclasses.asdict(report).items() if k != "log"}, indent=1))
    else:
        print(franka.describe(report))
    return 0 if report.ok else 1


def _fri_host(host_args: list[str]) -> int:
    from .hardware.host import fri_host_executable

    exe = fri_host_executable()
    if not os.path.exists(exe):
        _fail(f"{exe} is missing: this installation was built without the host")
    return subprocess.call([exe, *host_args])


def _identify_payload(args) -> int:
    from . import payload as payload_id
    from ._core import Payload

    try:
        com = np.array([float(v) for v in args.com.split(",")])
    except ValueError:
        _fail(f"--com: {args.com!r} is not three numbers separated by commas", "identify-payload")
    if com.size != 3 or not np.all(np.isfinite(com)):
        _fail(f"--com: expected three finite numbers (x,y,z in m), got {args.com!r}", "identify-payload")
    mounted = Payload(mass=args.mass, com=com)
    estimate, samples = payload_id.identify_on_simulator(args.robot, mounted, backend=args.sim, poses=args.poses)
    result = {
        "robot": args.robot,
        "sim": args.sim,
        "poses": estimate.poses,
        "mounted": {"mass_kg": args.mass, "com_m": com.tolist()},
        "estimate": {"mass_kg": estimate.mass, "com_m": np.asarray(estimate.com).tolist()},
        "mass_error_percent": 100.0 * (estimate.mass - args.mass) / args.mass,
        "com_error_m": float(np.linalg.norm(np.asarray(estimate.com) - com)),
        "residual_Nm": estimate.residual,
        "condition": estimate.condition,
    }
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        c = np.asarray(estimate.com)
        print(
            f"{args.robot} on {args.sim}, {estimate.poses} rest poses: mass {estimate.mass:.4f} kg "
            f"({result['mass_error_percent']:+.2f} %), CoM [{c[0]:.4f}, {c[1]:.4f}, {c[2]:.4f}] m in the tip frame "
            f"(error {1000 * result['com_error_m']:.2f} mm); fit residual {estimate.residual:.2e} N m, "
            f"condition {estimate.condition:.3g}"
        )
    return 0


def parser() -> argparse.ArgumentParser:
    """The command line's parser (every subcommand and option; ``main`` runs what it parses). A bad argument exits 2
    with one line naming it."""
    # Longer than 60 lines: the command line declared in one place, subcommand by subcommand, as argparse reads it.
    parser = _Parser(prog="seaic", description="Safety- and Energy-Aware Impedance Controller")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sub.add_parser("demo", help="load the LWR 4+ and print its pose, mass matrix and gravity torques")
    _campaign_parser(sub)
    _identify_payload_parser(sub)
    _fri_parsers(sub)
    _viewer_parsers(sub)
    from .experiments import registry

    run = sub.add_parser(
        "run",
        help="run an experiment in simulation and write its CSVs, figures and summary.json",
        epilog="experiments: "
        + "; ".join(f"{n}: {registry.get(n).help}" for n in registry.names())
        + ". An option an experiment does not take is refused.",
    )
    run.add_argument("experiment", choices=registry.names())
    run.add_argument("--out", default="seaic-results", help="output directory (default: %(default)s)")
    run.add_argument(
        "--duration",
        type=_finite("--duration", 0.0, lo_open=True),
        default=None,
        help="simulated seconds per experiment (default: 60 comanipulation, 30 tanks, 20 onedof)",
    )
    run.add_argument("--gui", action="store_true", help="show the PyBullet GUI (needs a display)")
    run.add_argument(
        "--rerun",
        metavar="FILE.rrd",
        default=None,
        help="record the arm's runs for Rerun (after the run, not in the step)",
    )
    run.add_argument("--rerun-spawn", action="store_true", help="open the Rerun viewer on the recording")
    run.add_argument(
        "--sim",
        choices=("pybullet", "mujoco"),
        default=None,
        help="the simulator (default pybullet; mujoco simulates the drives' inertia exactly, as joint armature)",
    )
    run.add_argument(
        "--drive-inertia-scale",
        type=_plant("drive_inertia_scale"),
        default=None,
        help="scale of the drives' rotor inertia, in the simulated arm and the model (default 1: "
        "identified values; 0: the bare links)",
    )
    run.add_argument(
        "--joint-friction",
        type=_plant("joint_friction"),
        default=None,
        help="Coulomb friction in every simulated joint, N m (default 0, as PyBullet's defaults are zeroed; "
        "autonomy: 1)",
    )
    tank = run.add_argument_group("the tanks (comanipulation and tanks)")
    tank.add_argument(
        "--tank-policy",
        choices=("per_joint", "shared", "budgeted"),
        default=None,
        help="per_joint (the paper, default), shared (one reservoir) or budgeted (topped up from --tank-budget)",
    )
    tank.add_argument(
        "--tank-budget", type=_finite("--tank-budget", 0.0), default=None, help="J, with --tank-policy budgeted"
    )
    tank.add_argument(
        "--tank-refill-power",
        type=_finite("--tank-refill-power", 0.0, lo_open=True),
        default=None,
        help="W (<= P_max), with --tank-policy budgeted",
    )
    arm = run.add_argument_group("the arm (comanipulation and tanks; onedof is a mass on a line)")
    from . import robots

    arm.add_argument("--robot", choices=robots.names(), default=None, help="a preset (default lwr4)")
    run.add_argument(
        "--body-region",
        default=None,
        help="collision: the ISO/TS 15066 body region of the phantom, or all (default)",
    )
    arm.add_argument("--urdf", default=None, help="any URDF instead of a preset (with --base and --tip)")
    arm.add_argument("--base", default=None, help="the chain's base link in --urdf")
    arm.add_argument("--tip", default=None, help="the chain's tip link in --urdf (the spring acts at its origin)")
    arm.add_argument(
        "--q0",
        default=None,
        help="start configuration for --urdf, rad, comma separated (default: joints at 0 clamped into limits)",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["fri-host"] and argv[1:2] not in (["-h"], ["--help"]):
        return _fri_host(argv[1:])  # the host's own options, untouched by argparse
    args = parser().parse_args(argv)
    if args.command == "demo":
        return _demo()
    if args.command == "campaign":
        return _campaign(args)
    if args.command == "identify-payload":
        return _identify_payload(args)
    if args.command == "fri-emulator":
        return _fri_emulator(args)
    if args.command == "fri-host":
        return _fri_host(args.host_args)
    if args.command == "franka":
        return _franka(args)
    if args.command == "view":
        return _view(args)
    if args.command == "export-mcap":
        return _export_mcap(args)
    from .outputs import InterruptedAfterCommit

    try:
        return _run(args)
    except InterruptedAfterCommit:
        print(
            f"seaic run: interrupted as the new set was written; {args.out} holds the new, complete set",
            file=sys.stderr,
        )
        return 130
    except KeyboardInterrupt:
        print("seaic run: interrupted; the output folder keeps its previous set", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
