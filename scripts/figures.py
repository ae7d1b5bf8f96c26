"""The figures README.md and the pages of docs/ quote, each from the run that makes it, so that none can go stale.

A quoted figure is written between markers, ``<!--fig:NAME-->1.8e-15<!--/fig-->``; NAME belongs to a group, and
a group is one run (a test suite, an experiment, a campaign) whose output gives its figures as text. Seeded runs
are deterministic, so a fresh run gives the quoted text to the digit.

    python scripts/figures.py --check            the fast groups: exit 1 listing every figure that differs
    python scripts/figures.py --check --all      every group (the slow ones take minutes: scripts/test.sh --full)
    python scripts/figures.py --write [--all]    rewrite the markers' text from fresh runs
    python scripts/figures.py --list             the groups and their figures

tests/python/test_figures.py runs the fast groups' check (and checks that every marker names a known figure);
``scripts/test.sh --full`` runs the slow ones. The figures the Python suite measures itself (the PyBullet invariant
episodes, fault injection, ...) are checked by the test that measures them, through the ``quote`` fixture of
tests/python/conftest.py; ``--write`` runs those tests to collect them. Wall times and speeds are not quoted
through markers: they are the machine's, measured by the benchmarks (bench/README.md), and differ from run to run.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
from typing import Callable

ROOT = pathlib.Path(__file__).resolve().parent.parent
# Every page that quotes figures: the README and the documentation site's pages (docs/).
DOCS = ("README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")))
MARK = re.compile(r"<!--fig:([a-z0-9_.]+)-->(.*?)<!--/fig-->", re.S)


def _g(x: float, digits: int = 2) -> str:
    """A small relative figure as the docs write it: 2 significant digits, e.g. 1.8e-15."""
    return f"{x:.{digits}g}"


def _spaced(n: int) -> str:
    """A count as the docs write it, thousands apart by a space: 1 200 000."""
    return f"{n:,}".replace(",", " ")


def _seaic(*args: str, cwd: str) -> dict:
    """Runs the seaic command line in ``cwd`` and returns its summary.json."""
    out = os.path.join(cwd, "out")
    cmd = [sys.executable, "-m", "seaic", *args, "--out", out]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} exited {proc.returncode}: {proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    return json.loads(pathlib.Path(out, "summary.json").read_text())


# ------------------------------------------------------------------------------------------------ the groups
def _gtest(test_filter: str) -> str:
    """The C++ test binary's output for ``test_filter`` (it must pass)."""
    binary = ROOT / "build" / "cpp" / "seaic_tests"
    if not binary.exists():
        raise FileNotFoundError(f"{binary}: build the C++ tests first (scripts/test.sh does)")
    proc = subprocess.run([str(binary), f"--gtest_filter={test_filter}"], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{test_filter} failed: {proc.stdout[-3000:]}")
    return proc.stdout


def _grabber(text: str, what: str) -> Callable[[str], str]:
    """grab(pattern): the first group of ``pattern`` in ``text`` (RuntimeError naming ``what`` if it is not there)."""

    def grab(pattern: str) -> str:
        m = re.search(pattern, text)
        if m is None:
            raise RuntimeError(f"no {pattern!r} in {what}")
        return m.group(1)

    return grab


def invariants(tmp: str) -> dict[str, str]:
    """The C++ randomized invariant suite (``Invariants.RandomEpisodesOnTheExactModelPlant``, its default episodes)."""
    out = _gtest("Invariants.RandomEpisodesOnTheExactModelPlant")
    line = next((x for x in out.splitlines() if x.startswith("[invariants/exact-plant]")), None)
    if line is None:
        raise RuntimeError(f"the invariant suite printed no summary: {out[-3000:]}")
    grab = _grabber(line, "the invariant suite's summary")

    steps = int(grab(r"(\d+) steps: max"))

    def share(pattern: str) -> str:
        return f"{100 * int(grab(pattern)) / steps:.2g} %"

    return {
        "invariants.contact_episodes": grab(r"(\d+) with contact detection"),
        "invariants.contact_steps": _spaced(int(grab(r"(\d+) steps in contact"))),
        "invariants.energy_share": share(r"energy limit acting (\d+)"),
        "invariants.power_share": share(r"power limit (\d+)"),
        "invariants.damping_share": share(r"damping bound (\d+)"),
        "invariants.depleted_share": share(r"a tank depleted (\d+)"),
        "invariants.episodes": grab(r"episodes (\d+)"),
        "invariants.light": grab(r"(\d+) on bare links"),
        "invariants.steps": _spaced(steps),
        "invariants.energy_over": _g(float(grab(r"max \(E_tot-E_max\)/E_max = (\S+)"))),
        "invariants.energy_seed": grab(r"max \(E_tot-E_max\)/E_max = \S+ \(seed (\d+)\)"),
        "invariants.power_over": _g(float(grab(r"max \(P-P_max\)/P_max = (\S+)"))),
        "invariants.power_seed": grab(r"max \(P-P_max\)/P_max = \S+ \(seed (\d+)\)"),
        "invariants.lowest_tank": _g(float(grab(r"lowest tank = (\S+) J"))),
        "invariants.balance": _g(float(grab(r"max tank balance error = (\S+) J"))),
    }


def fig7(tmp: str) -> dict[str, str]:
    """Fig. 7 of the paper: ``seaic run comanipulation`` (60 s in PyBullet, three parts of 20 s)."""
    from seaic import experiments

    # The experiment's own summary (what `seaic run comanipulation` writes, without its CSV and figure).
    s = experiments.run_comanipulation().summary["parts"]
    out: dict[str, str] = {}
    for key, part in zip(("off", "on", "hand"), s.values()):
        out[f"fig7.{key}.et"] = f"{part['position_error_mean_m']:.3f} ({part['position_error_sd_m']:.3f})"
        out[f"fig7.{key}.eo"] = f"{part['orientation_error_mean_rad']:.3f} ({part['orientation_error_sd_rad']:.3f})"
        energy, power = part["max_total_energy_J"], part["max_controller_power_W"]
        out[f"fig7.{key}.energy"] = f"{energy:.1f} J" if key == "off" else f"{energy:.3f} J"
        out[f"fig7.{key}.power"] = f"{power:.1f} W" if key == "off" else f"{power:.3f} W"
    return out


def budget(tmp: str) -> dict[str, str]:
    """``seaic.tanks.budget_for`` on the figures docs/experiments.md gives it."""
    import numpy as np

    import seaic
    from seaic import tanks

    # The spring energy of the paper's Fig. 7 tracking errors (2.9 cm; 0.299 rad) at its gains, by the corrected
    # energies (docs: design/equations.md): what λ has to cancel to keep E_max = 1 J.
    spring = seaic.SpatialSpring(K_t=1000 * np.eye(3), K_o=100 * np.eye(3), K_c=np.zeros((3, 3)))
    shifted, turned = np.eye(4), np.eye(4)
    shifted[0, 3] = 0.029
    c, s_ = np.cos(0.299), np.sin(0.299)
    turned[:2, :2] = [[c, -s_], [s_, c]]
    return {
        "budget.example": f"{tanks.budget_for(600, 0.247, 0.25):.2f}",
        "budget.paper_translation": f"{spring.energy(shifted):.2f} J",
        "budget.paper_rotation": f"{spring.energy(turned):.1f} J",
    }


def fig8(tmp: str) -> dict[str, str]:
    """Fig. 8 of the paper: ``seaic run tanks`` (30 s, PyBullet), without and with 1 N·m of joint friction: each tank's
    change across the force pulse (15-16 s), and with friction what the tanks paid by the end."""
    from seaic import experiments

    out: dict[str, str] = {}
    for key, friction in (("frictionless", 0.0), ("friction", 1.0)):
        # What `seaic run tanks [--joint-friction 1.0]` runs and writes, without its CSV and figure.
        r = experiments.run_tanks(joint_friction=friction)
        s, time, tanks = r.summary, list(r.columns["time"]), r.columns["tank_energy"]
        before = next(i for i, t in enumerate(time) if t >= 15.0)
        after = next(i for i, t in enumerate(time) if t >= 16.0)
        gain = [tanks[after][j] - tanks[before][j] for j in range(7)]
        out[f"fig8.{key}.pulse"] = f"+{gain[0]:.2f} J and +{gain[2]:.2f} J"
        initial, final = s["gains"]["tank_initial_energy_J"], s["tanks"]["final_tank_energy_J"]
        if key == "frictionless":
            out["fig8.frictionless.joint2"] = f"{final[1]:.0f} J"
        else:
            out["fig8.friction.paid"] = f"{initial - final[0]:.1f} J and {initial - final[2]:.1f} J"
            out["fig8.friction.joint2"] = f"{initial - final[1]:.1f} J"
    return out


def crosscheck(tmp: str) -> dict[str, str]:
    """``seaic run crosscheck``: Fig. 7 and Fig. 8 on PyBullet and on MuJoCo side by side (about a minute)."""
    c = _seaic("run", "crosscheck", cwd=tmp)["crosscheck"]
    out: dict[str, str] = {}
    for sim, key in (("pybullet", "pb"), ("mujoco", "mj")):
        off, on = c["comanipulation / limits off"][sim], c["comanipulation / limits on"][sim]
        out[f"crosscheck.{key}.power_off"] = f"{off['max_controller_power_W']:.2f} W"
        out[f"crosscheck.{key}.energy_on"] = f"{on['max_plant_kinetic_energy_J']:.3f} J"
    parts = ("limits off", "limits on", "limits on + hand")
    out["crosscheck.mj.tracking"] = " / ".join(
        f"{c[f'comanipulation / {p}']['mujoco']['position_error_mean_m']:.4f}" for p in parts
    )
    return out


def autonomy(tmp: str) -> dict[str, str]:
    """``seaic run autonomy``: the tank policies on the paper's task with friction, 600 s each (about 5 min)."""
    a = _seaic("run", "autonomy", cwd=tmp)["autonomy"]
    out = {
        "autonomy.rate": f"{a['rate_W']:.4f}",
        "autonomy.budget": f"{a['budget_J']:.1f}",
        "autonomy.refill": f"{a['refill_power_W']:.3f}",
    }
    for name, p in a["policies"].items():
        first = p["first_decoupling_s"]
        out[f"autonomy.{name}.first"] = "never in 600 s" if first is None else f"{first:.1f} s"
        out[f"autonomy.{name}.delivered"] = f"{p['delivered_energy_J']:.1f} J"
        out[f"autonomy.{name}.lowest"] = f"{p['min_total_tank_energy_J']:.3g} J"
        before, after = p["position_error_before_m"], p["position_error_after_m"]
        out[f"autonomy.{name}.errors"] = f"{before:.4f} m" if after is None else f"{before:.4f} / {after:.4f} m"
        out[f"autonomy.{name}.initial"] = f"{p['initial_tank_energy_J']:.0f} J"
        out[f"autonomy.{name}.balance"] = f"{p['tank_balance_error_J']:.1e} J"
        out[f"autonomy.{name}.energy"] = f"{p['max_total_energy_J']:.3f} J"
        out[f"autonomy.{name}.power"] = f"{p['max_controller_power_W']:.3f} W"
    out["autonomy.budgeted.spent"] = f"{a['policies']['budgeted']['budget_spent_J']:.1f}"
    return out


def contact(tmp: str) -> dict[str, str]:
    """``seaic run contact`` on PyBullet and on MuJoCo: each reaction at the chest phantom, the push with W_ff."""
    pb = _seaic("run", "contact", cwd=os.path.join(tmp, "pb"))["contact"]
    mj = _seaic("run", "contact", "--sim", "mujoco", cwd=os.path.join(tmp, "mj"))["contact"]
    out: dict[str, str] = {}

    def pair(a: float, b: float, digits: int = 1) -> str:
        return f"{a:.{digits}f} / {b:.{digits}f} N"

    for name in pb["reactions"]:
        a, b = pb["reactions"][name], mj["reactions"][name]
        delays = [x["detection_delay_s"] for x in (a, b)]
        delay = max(float("inf") if d is None else d for d in delays)  # None: not detected
        out[f"contact.{name}.detected"] = "≤ 1 ms" if delay <= 1e-3 + 1e-9 else f"{1e3 * delay:.0f} ms"
        out[f"contact.{name}.peak"] = pair(a["peak_force_N"], b["peak_force_N"])
        fa, fb = a["final_force_N"], b["final_force_N"]
        out[f"contact.{name}.final"] = "0 N" if max(fa, fb) < 0.05 else pair(fa, fb)
    fa, fb = pb["feedforward"], mj["feedforward"]
    out["contact.push.pybullet"] = f"{fa['steady_force_N']:.2f} N ({100 * fa['steady_error_relative']:+.1f} %)"
    out["contact.push.mujoco"] = f"{fb['steady_force_N']:.2f} N ({100 * fb['steady_error_relative']:+.1f} %)"
    out["contact.push.estimated"] = f"{fa['estimated_force_N']:.2f} / {fb['estimated_force_N']:.2f} N"
    out["contact.push.drain"] = f"{fa['steady_tank_drain_W']:.0e} / {fb['steady_tank_drain_W']:.0e} W"
    return out


def collision(tmp: str) -> dict[str, str]:
    """``seaic run collision`` on PyBullet and on MuJoCo: the ISO/TS 15066 bench, every body region in the three
    cases (about two minutes)."""
    c = _seaic("run", "collision", cwd=tmp)["collision"]
    out: dict[str, str] = {}

    def force(x: float, limit: float) -> str:  # bold: beyond the permissible force
        return f"**{x:.0f}**" if x > limit else f"{x:.0f}"

    exceed_clamp, clamps = 0, []
    for region, cases in c.items():
        off = cases["limits_off"]
        cells = [
            f"{force(off['peak_force_N'], off['permissible_transient_N'])} [{off['permissible_transient_N']:.0f}] / "
            f"{force(off['quasi_static_force_N'], off['permissible_quasi_static_N'])} "
            f"[{off['permissible_quasi_static_N']:.0f}]"
        ]
        clamps.append(off["quasi_static_force_N"])
        exceed_clamp += off["quasi_static_force_N"] > off["permissible_quasi_static_N"]
        for case in ("limits_link_only", "limits_with_armature"):
            r = cases[case]
            cells.append(
                f"{r['peak_force_N']:.1f} / {r['quasi_static_force_N']:.1f}" if r["contact"] else "no contact in 6 s"
            )
        cells.append(f"{cases['limits_with_armature']['E_max_J']:.3f}")
        out[f"collision.{region.replace(' ', '_')}"] = " | ".join(cells)
    hand = c["hand"]["limits_with_armature"]
    out["collision.hand_limited"] = (
        f"{hand['peak_force_N']:.1f} N peak, {hand['quasi_static_force_N']:.1f} N clamping against "
        f"{hand['permissible_transient_N']:.0f} / {hand['permissible_quasi_static_N']:.0f} N"
    )
    out["collision.off.clamping"] = f"{min(clamps):.0f}-{max(clamps):.0f} N"
    out["collision.off.exceeding"] = f"{exceed_clamp} of the {len(c)}"
    sk, fa = c["skull"]["limits_off"], c["face"]["limits_off"]
    out["collision.off.impacts"] = (
        f"{sk['peak_force_N']:.0f} / {fa['peak_force_N']:.0f} N against "
        f"{sk['permissible_transient_N']:.0f} / {fa['permissible_transient_N']:.0f} N"
    )
    small = [c[r]["limits_with_armature"]["E_max_J"] for r in ("skull", "face")]
    out["collision.small_emax"] = f"{1e3 * min(small):.0f}-{1e3 * max(small):.0f} mJ"

    def ratios(runs: dict, case: str) -> str:  # the arm's kinetic energy over the controller's, before contact
        r = [
            cases[case]["arm_kinetic_energy_at_contact_J"] / cases[case]["controller_kinetic_energy_at_contact_J"]
            for cases in runs.values()
            if cases[case]["contact"] and cases[case]["controller_kinetic_energy_at_contact_J"] > 0
        ]
        return f"{min(r):.1f}-{max(r):.1f}"

    out["collision.ratio.pybullet_link_only"] = ratios(c, "limits_link_only")
    out["collision.ratio.pybullet_armature"] = ratios(c, "limits_with_armature")
    m = _seaic("run", "collision", "--sim", "mujoco", cwd=os.path.join(tmp, "mujoco"))["collision"]
    out["collision.ratio.mujoco_link_only"] = ratios(m, "limits_link_only")
    out["collision.mujoco.arrival"] = (
        f"{m['chest']['limits_off']['arm_kinetic_energy_at_contact_J']:.2f} J at contact with the limits off against "
        f"PyBullet's {c['chest']['limits_off']['arm_kinetic_energy_at_contact_J']:.2f} J"
    )
    msk, mfa = m["skull"]["limits_off"], m["face"]["limits_off"]
    out["collision.mujoco.impacts"] = f"skull {msk['peak_force_N']:.0f} N, face {mfa['peak_force_N']:.0f} N"
    offs = [cases["limits_off"] for cases in m.values()]
    over = sum(o["quasi_static_force_N"] > o["permissible_quasi_static_N"] for o in offs)
    clamps = [o["quasi_static_force_N"] for o in offs]
    out["collision.mujoco.clamping"] = f"{over} regions ({min(clamps):.0f}-{max(clamps):.0f} N)"
    limited = {r: m[r]["limits_with_armature"] for r in ("hand", "chest")}
    out["collision.mujoco.limited"] = ", ".join(
        f"{r} {x['peak_force_N']:.1f} / {x['quasi_static_force_N']:.1f} N" for r, x in limited.items()
    )
    return out


def campaign(tmp: str) -> dict[str, str]:
    """The 10⁴-episode campaign of docs/safety.md (about 5 min on 2 cores)."""
    s = _seaic("campaign", "--episodes", "10000", "--seed", "1", "--duration", "10", "--workers", "2", cwd=tmp)
    return {
        **_model_error_table(os.path.join(tmp, "out", "episodes.csv")),
        "campaign.violations": str(s["violations"]),
        "campaign.energy_over": _g(s["max_energy_over"]["value"]),
        "campaign.power_over": _g(s["max_power_over"]["value"]),
        "campaign.balance": _g(s["max_balance_error_J"]["value"]),
        "campaign.faults": str(s["faults"]),
        "campaign.rate_held": f"{s['max_rate_held_excess_W']['value']:.2g} W",
    }


def _judged_rows(path: str, robot: str = "lwr4") -> list[dict]:
    """A seed-1, 10 s campaign's episodes.csv, each row with what the runner holds it to (from its redrawn spec):
    ``judged`` (a plant within the declared range with exact gravity), ``pushed``, ``exact_velocity`` (no velocity
    noise, no torque rate limit: what the runner's speed check needs), ``spec`` and the plant's ``fields``."""
    import csv

    from seaic import campaign as seaic_campaign

    with open(path, newline="") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    for r in rows:
        spec = seaic_campaign.draw_spec(int(r["episode"]), seed=1, robot=robot, duration=10.0)
        _, fields = seaic_campaign.plant_of(spec)
        r["spec"], r["fields"] = spec, fields
        r["pushed"] = bool(spec["pushes"])
        r["judged"] = fields["plant_within_declared"] and fields["plant_gravity_exact"]
        # the rate limit the controller has: the spec's or its preset's (the Panda's always has one)
        rate_limited = seaic_campaign.params_from(spec).torque_rate_limit is not None
        r["exact_velocity"] = spec["noise_qd"] == 0.0 and not rate_limited
    return rows


def _model_error_table(path: str) -> dict[str, str]:
    """docs/safety.md's model-error table from a campaign's episodes.csv: episodes by plant class (the model itself,
    within the declared range, lighter than declared on some joint's drives), the inertia fallbacks, the stops, the
    stop's largest work on the plant and the plant's largest kinetic energy in episodes without pushes."""
    rows = _judged_rows(path)
    out: dict[str, str] = {}
    classes: dict[str, list[dict]] = {"exact": [], "declared": [], "lighter": []}
    for r in rows:
        spec = r["spec"]
        exact = spec["plant"]["armature_ratio"] == [1.0] * len(spec["q0"]) and not spec["plant"]["link_mass_scale"]
        exact = exact and not spec["plant"]["payload"]
        classes["exact" if exact else "declared" if r["fields"]["plant_within_declared"] else "lighter"].append(r)
    out.update(_safety_function_table(rows, "campaign"))
    for name, group in classes.items():
        unpushed = [float(r["max_plant_kinetic_energy_J"]) for r in group if not r["pushed"]]
        out[f"campaign.{name}.episodes"] = str(len(group))
        out[f"campaign.{name}.fallbacks"] = str(sum(float(r["inertia_fallback_s"]) >= 0 for r in group))
        out[f"campaign.{name}.stops"] = str(sum(bool(r["first_fault"]) for r in group))
        out[f"campaign.{name}.stop_work"] = _g(max([float(r["stop_work_J"]) for r in group] + [0.0]))
        out[f"campaign.{name}.plant_energy"] = f"{max(unpushed + [0.0]):.2f} J"
    return out


def _safety_function_table(rows: list[dict], prefix: str) -> dict[str, str]:
    """docs/safety.md's campaign figures for the safety functions (randomization 4): the episodes with each one, the
    worst where the runner holds it (a plant within the declared range with exact gravity; zones and speed: no push;
    speed: exact velocities and no rate limit) and the worst anywhere; the zones' episodes that list link frames."""

    def worst(key: str, keep, scale: float, unit: str, digits: int = 1) -> str:
        values = [scale * float(r[key]) for r in rows if r[key] != "" and keep(r)]
        return f"{max(values):.{digits}f} {unit}" if values else "none"

    out: dict[str, str] = {}
    for key, name in (
        ("joint_limit_excess_rad", "joints"),
        ("zone_excess_m", "zones"),
        ("speed_excess_m_per_s", "speed"),
    ):
        out[f"{prefix}.{name}.episodes"] = str(sum(1 for r in rows if r[key] != ""))
    framed = [r for r in rows if any(z.get("frames") for z in r["spec"]["params"].get("zones", []))]
    out[f"{prefix}.zones.framed"] = str(len(framed))
    degrees = 180.0 / 3.141592653589793
    out[f"{prefix}.joints.held"] = worst("joint_limit_excess_rad", lambda r: r["judged"], degrees, "°")
    out[f"{prefix}.joints.any"] = worst("joint_limit_excess_rad", lambda r: True, degrees, "°")
    out[f"{prefix}.zones.held"] = worst("zone_excess_m", lambda r: r["judged"] and not r["pushed"], 1000.0, "mm")
    out[f"{prefix}.zones.any"] = worst("zone_excess_m", lambda r: True, 1000.0, "mm", 0)
    held = lambda r: r["judged"] and not r["pushed"] and r["exact_velocity"]  # noqa: E731
    out[f"{prefix}.speed.held"] = worst("speed_excess_m_per_s", held, 1000.0, "mm/s")
    out[f"{prefix}.speed.any"] = worst("speed_excess_m_per_s", lambda r: True, 1000.0, "mm/s", 0)
    # The protective stops (randomization 5): drawn, held to their bounds, and the largest share of each bound used.
    stops = [r for r in rows if r["stop_time_bound_s"] != ""]
    judged = [r for r in stops if r["stop_judged"] == "True" and r["stop_time_to_rest_s"] != ""]
    out[f"{prefix}.stop.episodes"] = str(len(stops))
    out[f"{prefix}.stop.judged"] = str(len(judged))
    for key, bound, name in (
        ("stop_time_to_rest_s", "stop_time_bound_s", "time"),
        ("stop_distance_m", "stop_distance_bound_m", "distance"),
    ):
        shares = [float(r[key]) / float(r[bound]) for r in judged if float(r[bound]) > 0.0]
        out[f"{prefix}.stop.{name}_share"] = f"{max(shares):.2f}" if shares else "none"
    return out


#: Episodes per preset in the presets group: what CI can afford next to the LWR's 10⁴ (about 2 min each on 2 cores).
PRESET_EPISODES = 3000


def presets(tmp: str) -> dict[str, str]:
    """The iiwa 14's and the Panda's campaigns (``seaic campaign --robot R --episodes 3000 --seed 1``): violations,
    the invariants' worst values, faults and the safety functions' table, per robot."""
    out: dict[str, str] = {"presets.episodes": str(PRESET_EPISODES)}
    for robot in ("iiwa14", "panda"):
        cwd = os.path.join(tmp, robot)
        os.makedirs(cwd)
        args = ("--episodes", str(PRESET_EPISODES), "--seed", "1", "--duration", "10", "--workers", "2")
        s = _seaic("campaign", "--robot", robot, *args, cwd=cwd)
        key = f"presets.{robot}"
        out[f"{key}.violations"] = str(s["violations"])
        out[f"{key}.energy_over"] = _g(s["max_energy_over"]["value"])
        out[f"{key}.power_over"] = _g(s["max_power_over"]["value"])
        out[f"{key}.faults"] = str(s["faults"])
        out.update(_safety_function_table(_judged_rows(os.path.join(cwd, "out", "episodes.csv"), robot), key))
    return out


def mismatch(tmp: str) -> dict[str, str]:
    """The C++ model-error suite (``PlantMismatch.*``: the LWR 4+'s model with its drives on plants without them)."""
    grab = _grabber(_gtest("PlantMismatch.*"), "the PlantMismatch output")
    caught_energy = float(grab(r"max kinetic energy (\S+) J; blind"))
    blind_energy = float(grab(r"with (\S+) J in the arm"))
    stop_later = float(grab(r"certainty 1: .* J after it, (\S+) J 2 s later"))
    missing, missing_error = float(grab(r"none carried: reported after (\S+) s")), float(grab(r"error (\S+) N;"))
    unknown, unknown_error = float(grab(r"carried, not told: (\S+) s")), float(grab(r"not told: \S+ s, (\S+) N"))
    return {
        "mismatch.caught_step": grab(r"\[plant mismatch/fallback\] caught at step (\d+)"),
        "mismatch.caught_energy": f"{caught_energy:.3f} J",
        "mismatch.blind_step": grab(r"blind: energy_overdraft at step (\d+)"),
        "mismatch.blind_energy": f"{blind_energy / 1e3:.0f} kJ",
        "mismatch.stop_later": f"{stop_later:.1e} J",
        "mismatch.payload_missing": f"{missing:.2f} s",
        "mismatch.payload_missing_error": f"{missing_error:.2f} N",
        "mismatch.payload_unknown": f"{unknown:.2f} s",
        "mismatch.payload_unknown_error": f"{unknown_error:+.2f} N",
    }


def units(tmp: str) -> dict[str, str]:
    """C++ unit tests that measure what the docs quote: the observer on the exact plant, the LWR's bare links."""
    observer = _grabber(_gtest("MomentumObserver.FollowsTheFirstOrderLagOnTheExactPlant"), "the observer test's output")
    bare = _gtest("Safety.BareLinksOfTheLwrWithThePapersGainsStayBoundedWithoutDeficit")
    on = _grabber(next(x for x in bare.splitlines() if "limits on:" in x), "the bare links test (limits on)")
    off = _grabber(next(x for x in bare.splitlines() if "limits off:" in x), "the bare links test (limits off)")
    error = max(float(on(r"final error (\S+) m")), float(off(r"final error (\S+) m")))
    energy_on, energy_off = (float(g(r"max kinetic energy (\S+) J")) for g in (on, off))
    return {
        "units.observer_lag": _g(float(observer(r"closed-form lag (\S+) of")), 2),
        "units.bare_links.energy_on": f"{energy_on:.2f} J",
        "units.bare_links.energy_off": f"{energy_off:.2f} J",
        "units.bare_links.error": f"{error:.0e} m",
    }


def safety(tmp: str) -> dict[str, str]:
    """``seaic run safety``: the scripted scene of each safety function on the LWR 4+ (PyBullet, MuJoCo), the iiwa 14
    and the Panda (MuJoCo), about 40 s."""
    out: dict[str, str] = {}
    for robot, sim in (("lwr4", "pybullet"), ("lwr4", "mujoco"), ("iiwa14", "mujoco"), ("panda", "mujoco")):
        args = ["run", "safety", "--robot", robot, "--sim", sim]
        cwd = os.path.join(tmp, f"{robot}-{sim}")
        os.makedirs(cwd, exist_ok=True)
        out_dir = os.path.join(cwd, "out")
        proc = subprocess.run([sys.executable, "-m", "seaic", *args, "--out", out_dir], capture_output=True, text=True)
        if proc.returncode not in (0, 1):  # 1: a function beyond its limit, which the docs say (the Panda's speed)
            raise RuntimeError(f"{' '.join(args)} exited {proc.returncode}: {proc.stderr[-2000:]}")
        s = json.loads(pathlib.Path(out_dir, "summary.json").read_text())
        f, scenes, key = s["safety_functions"], s["scenes"], f"safety.{robot}_{sim}"
        past = scenes["joint_limits"]["worst_past_limit_deg"]
        out[f"{key}.joint"] = f"{max(0.0, past):.0f}° ({-past:.1f}° inside)" if past < 0 else f"{past:.2f}° past"
        below = scenes["zones"]["worst_below_plane_mm"]
        out[f"{key}.zone"] = f"0 mm ({-below:.0f} mm above)" if below < 0 else f"{below:.1f} mm past"
        out[f"{key}.approach"] = f"{scenes['zones']['approach_speed_m_per_s']:.2f} m/s"
        out[f"{key}.speed"] = f"{1000 * (f['tcp_speed']['worst'] - 0.25):+.1f} mm/s"
        stop = scenes["stop"][0]
        out[f"{key}.stop_from"] = f"{stop['speed_at_stop_m_per_s']:.2f} m/s"
        out[f"{key}.stop_time"] = f"{1000 * f['stop_time']['worst']:.0f} ms (bound {1000 * stop['time_bound_s']:.0f})"
        out[f"{key}.stop_distance"] = (
            f"{1000 * f['stop_distance']['worst']:.1f} mm (bound {1000 * stop['distance_bound_m']:.1f})"
        )
    return out


def _suite(test_file: str, select: str | None = None) -> Callable[[str], dict[str, str]]:
    """A group the Python suite measures: its tests hand each figure to the ``quote`` fixture
    (tests/python/conftest.py), which checks the docs' quote wherever the suite runs; this runs ``test_file``
    (the tests ``select`` picks, a pytest ``-k`` expression) to collect the figures for ``--write``."""

    def run(tmp: str) -> dict[str, str]:
        out = os.path.join(tmp, "figures.json")
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", test_file]
        if select:
            cmd += ["-k", select]
        env = dict(os.environ, SEAIC_FIGURES_OUT=out)
        proc = subprocess.run(cmd, cwd=ROOT / "tests" / "python", env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"pytest {test_file} exited {proc.returncode}: {proc.stdout[-3000:]}")
        return json.loads(pathlib.Path(out).read_text())

    run.__doc__ = f"measured by tests/python/{test_file}" + (f" (-k {select!r})" if select else "")
    return run


# A group's kind: "fast" (scripts/test.sh: figures.py --check), "slow" (scripts/test.sh --full: figures.py --slow),
# "suite" (the Python suite's own tests check it as they run, through the quote fixture; never run twice).
GROUPS: dict[str, tuple[str, Callable[[str], dict[str, str]]]] = {
    "budget": ("fast", budget),
    "invariants": ("fast", invariants),
    "fig7": ("fast", fig7),
    "mismatch": ("fast", mismatch),
    "fig8": ("fast", fig8),
    "units": ("fast", units),
    "crosscheck": ("slow", crosscheck),
    "autonomy": ("slow", autonomy),
    "contact": ("slow", contact),
    "collision": ("slow", collision),
    "campaign": ("slow", campaign),
    "presets": ("slow", presets),
    "safety": ("slow", safety),
}
# The groups the Python suite measures: group -> (its test file in tests/python, the -k expression of the tests).
SUITES: dict[str, tuple[str, str | None]] = {
    "pybullet_invariants": ("test_invariants.py", "random_episodes"),
    "faults": ("test_faults.py", None),
    "any_arm": ("test_safety_any_arm.py", None),
    "model_error": ("test_model_error.py", "each_preset or identify_recovers"),
    "observer": ("test_contact.py", "applied_pulse or model_error_reads"),
    "runner": ("test_campaign.py", "agrees_with"),
}
GROUPS.update({g: ("suite", _suite(test_file, select)) for g, (test_file, select) in SUITES.items()})


# ------------------------------------------------------------------------------------------------ the docs
def quoted() -> dict[str, list[tuple[str, str]]]:
    """Every marker in the docs: figure name -> [(file, text)]."""
    found: dict[str, list[tuple[str, str]]] = {}
    for doc in DOCS:
        for m in MARK.finditer((ROOT / doc).read_text()):
            found.setdefault(m.group(1), []).append((doc, m.group(2)))
    return found


def malformed() -> list[str]:
    """Every ``<!--fig:`` in the docs that does not open a well-formed marker (a name of lower-case letters, digits,
    ``_`` and ``.``, then its text and ``<!--/fig-->``): such a marker is invisible to the check, its text unchecked."""
    problems = []
    for doc in DOCS:
        text = (ROOT / doc).read_text()
        good = {m.start() for m in MARK.finditer(text)}
        for m in re.finditer(re.escape("<!--fig:"), text):
            if m.start() not in good:
                line = text.count("\n", 0, m.start()) + 1
                problems.append(f"{doc}:{line}: a malformed marker {text[m.start() : m.start() + 40]!r}")
    return problems


def group_of(name: str) -> str:
    return name.split(".", 1)[0]


def fresh(groups: list[str]) -> dict[str, str]:
    values: dict[str, str] = {}
    for g in groups:
        with tempfile.TemporaryDirectory(prefix=f"seaic-figures-{g}-") as tmp:
            values.update(GROUPS[g][1](tmp))
    return values


def check(groups: list[str]) -> list[str]:
    """What differs between the docs and fresh runs of ``groups`` (empty: every figure is current), and every
    marker that names no known figure."""
    problems = malformed()
    docs = quoted()
    for name in docs:
        if group_of(name) not in GROUPS:
            problems.append(f"{name}: a marker of no known group ({', '.join(GROUPS)})")
    values = fresh(groups)
    for name, places in docs.items():
        if group_of(name) not in groups:
            continue
        if name not in values:
            problems.append(f"{name}: the {group_of(name)} run gives no such figure")
            continue
        for doc, text in places:
            if text != values[name]:
                problems.append(f"{doc}: {name} is quoted as {text!r}, a fresh run gives {values[name]!r}")
    return problems


def write(groups: list[str]) -> int:
    values = fresh(groups)
    changed = 0
    for doc in DOCS:
        path = ROOT / doc
        text = path.read_text()

        def put(m: re.Match) -> str:
            name = m.group(1)
            return f"<!--fig:{name}-->{values[name]}<!--/fig-->" if name in values else m.group(0)

        new = MARK.sub(put, text)
        if new != text:
            path.write_text(new)
            changed += 1
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    action = parser.add_mutually_exclusive_group(required=True)
    action.add_argument("--check", action="store_true", help="exit 1 if a quoted figure differs from a fresh run")
    action.add_argument("--write", action="store_true", help="rewrite the quoted figures from fresh runs")
    action.add_argument("--list", action="store_true", help="the groups and the figures the docs quote")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--all", action="store_true", help="every group, the slow ones too")
    which.add_argument("--slow", action="store_true", help="the slow groups only")
    which.add_argument("--groups", default=None, help="comma-separated group names")
    args = parser.parse_args(argv)
    if args.groups:
        groups = args.groups.split(",")
        unknown = [g for g in groups if g not in GROUPS]
        if unknown:
            parser.error(f"--groups: {', '.join(unknown)} not of {', '.join(GROUPS)}")
    else:
        wanted = {"slow"} if args.slow else {"fast"}
        groups = [g for g, (kind, _) in GROUPS.items() if args.all or kind in wanted]
    if args.list:
        docs = quoted()
        for g, (kind, run) in GROUPS.items():
            names = sorted(n for n in docs if group_of(n) == g)
            print(f"{g} ({kind}): {run.__doc__}\n  " + ", ".join(names))
        return 0
    if args.write:
        print(f"rewrote figures in {write(groups)} files")
        return 0
    problems = check(groups)
    for p in problems:
        print(p)
    print(f"figures of {', '.join(groups)}: " + (f"{len(problems)} differ" if problems else "all current"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
