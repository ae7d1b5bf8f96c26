"""Safety evidence at scale (seaic.campaign): the C++ episode runner against the MuJoCo harness on the same
episode, its bookkeeping, campaigns on a real Dask LocalCluster and on a scheduler started here, resuming, and
a planted violation that must be found with its replay command and a non-zero exit code."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import seaic
from seaic import campaign

pytest.importorskip("distributed")

CLI = [sys.executable, "-m", "seaic", "campaign"]


def test_draw_spec_is_seeded_plain_data_and_replays_exactly():
    a, b = campaign.draw_spec(3, seed=5, duration=2.0), campaign.draw_spec(3, seed=5, duration=2.0)
    assert a == b and a != campaign.draw_spec(4, seed=5, duration=2.0)
    assert json.loads(json.dumps(a)) == a  # plain data: a JSON round trip changes nothing
    r1, r2 = campaign.run_episode(a), campaign.run_episode(json.loads(json.dumps(a)))
    assert r1 == r2
    with pytest.raises(seaic.InvalidParameter, match="not a field"):
        seaic._core.run_episode(seaic.lwr4(), seaic.ControllerParams.paper(7), {"q00": [0.0] * 7})
    with pytest.raises(ValueError, match="robot"):
        campaign.draw_spec(0, robot="ur5")


def test_the_result_row_comes_from_the_runners_field_list():
    """The runner's dict, the list it publishes (for_each_result_field) and episodes.csv's columns agree: a row has
    every column, the C++ fields in the C++ order, the plant's columns after the position errors."""
    fields = seaic._core.episode_result_fields()
    raw = seaic._core.run_episode(seaic.lwr4(), seaic.ControllerParams.paper(7), {"q0": list(seaic.robots.ELBOW_LOW)})
    assert list(raw) == fields and len(fields) == 32
    assert [c for c in campaign.COLUMNS if c not in campaign.PLANT_COLUMNS][1:] == fields
    cols = list(campaign.COLUMNS)
    assert cols.index("max_position_error_m") + 1 == cols.index(campaign.PLANT_COLUMNS[0])
    row = campaign.run_episode(campaign.draw_spec(1, seed=2, duration=0.5))
    assert set(campaign.COLUMNS) - {"episode"} <= set(row)


def test_the_spec_keys_come_from_the_runners_field_list():
    """Every field the C++ spec has (for_each_spec_field) reaches the runner from a spec dict, the plant's friction
    too (a hand-edited spec's "viscous" is not dropped); a key it lacks, or a count that is not whole, is refused
    by name."""
    fields = seaic._core.episode_spec_fields()
    assert len(fields) == len(set(fields)) == 26 and {"viscous", "gravity", "plant_payload"} <= set(fields)
    model, params = seaic.lwr4(), seaic.ControllerParams.paper(7)
    base = {"q0": list(seaic.robots.ELBOW_LOW), "duration": 1.0, "sway_amplitude": [0.0, 0.1, 0.0], "sway_period": 1.0}
    free = seaic._core.run_episode(model, params, base)
    damped = seaic._core.run_episode(model, params, {**base, "viscous": [5.0]})
    # the plant's friction takes energy from the motion (0.127 J against 0.169 J when this was written)
    assert damped["max_kinetic_energy_J"] < 0.9 * free["max_kinetic_energy_J"]
    spec = campaign.draw_spec(2, seed=3, duration=1.0)
    again = campaign.run_episode({**spec, "viscous": [5.0] * 7})
    assert again != campaign.run_episode(spec)
    for bad, match in (({"q0": base["q0"], "substeps": 2.5}, "substeps"), ({"q0": base["q0"], "noise": 1.0}, "noise")):
        with pytest.raises(seaic.InvalidParameter, match=match):
            seaic._core.run_episode(model, params, bad)


def test_random_episodes_keep_every_invariant_and_the_books_exact():
    specs = [campaign.draw_spec(i, seed=1, duration=3.0) for i in range(12)]
    rows = [campaign.run_episode(s) for s in specs]
    for r, s in zip(rows, specs):
        assert not r["violated"], r
        # a deficit only where the draw emptied the tanks on purpose, and within the slack it gave them
        assert r["balance_error_J"] <= 1e-9 and r["deficit_J"] <= s["params"].get("overdraft_tolerance", 0.0)
        assert r["energy_over"] <= 1e-9 and r["power_over"] <= 1e-9
    assert sum(r["contact_steps"] for r in rows) > 0  # the draws exercise contact awareness


def _without_model_error(spec: dict) -> dict:
    """The episode as randomization 2 drew it: the plant is the model (randomization 3's model error taken out)."""
    spec["plant"] = {"armature_ratio": None, "link_mass_scale": None, "payload": None}
    spec["params"].pop("armature_certainty", None)
    spec["params"].pop("payload", None)
    return spec


def _randomization_3(episode: int, **draw) -> dict:
    """The episode as randomization 2 drew it (the spec these regression episodes were found with): without
    randomization 3's model error, randomization 4's safety functions and randomization 5's stop."""
    original, stop = campaign._draw_safety_functions, campaign._draw_stop
    campaign._draw_safety_functions = campaign._draw_stop = lambda *args: None
    try:
        return _without_model_error(campaign.draw_spec(episode, **draw))
    finally:
        campaign._draw_safety_functions, campaign._draw_stop = original, stop


@pytest.mark.parametrize("episode", [5247, 9562])
def test_the_noise_margin_fixes_what_the_ten_thousand_episode_campaign_found(episode):
    # Campaign seed 1 (docs/safety.md, "What 10⁴ episodes found"): ~0.7-0.9 mrad of position noise emptied the
    # tanks, the noise-free guard let a torque through that the noise then billed beyond the tank, and the
    # controller stopped in energy_overdraft with the monitor counting tank violations. The drawn spec carries
    # the guard's margin (position_noise = 5 σ); without it the episode breaks the invariant again.
    spec = _randomization_3(episode, seed=1, duration=10.0)
    assert spec["params"]["position_noise"] == 5.0 * spec["noise_q"] > 3e-3
    fixed = campaign.run_episode(spec)
    assert not fixed["violated"] and fixed["faults"] == 0 and fixed["monitor_violations"] == 0, fixed
    assert fixed["deficit_J"] <= 1e-9 and fixed["balance_error_J"] <= 1e-9
    for bad in (float("nan"), -1e-3, 2.0):
        with pytest.raises(seaic.InvalidParameter, match="position_noise"):
            params = seaic.ControllerParams.paper(7)
            params.position_noise = bad
            params.validate(7)
    spec["params"]["position_noise"] = 0.0
    bare = campaign.run_episode(spec)
    assert bare["violated"] and bare["faults"] > 0 and bare["monitor_violations"] > 0, bare


SWAY_DURATION = 8.0  # s, the paper's reference: a 0.3 m, 4 s sway along base y


def _sway_on_runner_and_harness(model, params, cfg):
    """The sway episode on the C++ runner (the model's dynamics, 4 semi-implicit Euler substeps per period) and
    in the harness `cfg` at 1 ms: (runner result, per-step tracking errors, lowest tank, kinetic energy)."""
    from seaic import robots
    from seaic.sim import Simulation

    q0 = robots.get("lwr4").q0
    runner = seaic._core.run_episode(
        model, params, {"q0": q0, "duration": SWAY_DURATION, "substeps": 4, "sway_amplitude": [0, 0.3, 0]}
    )
    ctrl = seaic.Controller(model, params)
    H0 = model.forward_kinematics(q0)
    errors, tanks, kinetic = [], [], []
    with Simulation(cfg) as sim:
        sim.reset(q0)
        ctrl.set_reference(H0)
        ctrl.reset(q0)
        for k in range(int(SWAY_DURATION / 1e-3)):
            H = H0.copy()
            H[1, 3] += 0.3 * np.sin(2 * np.pi * k * 1e-3 / 4.0)
            ctrl.set_reference(H)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            t = ctrl.telemetry
            errors.append(t.position_error)
            tanks.append(np.min(t.tank_energy))
            kinetic.append(t.kinetic_energy)
            sim.step(tau)
    assert not runner["violated"] and runner["balance_error_J"] <= 1e-9
    return runner, np.array(errors), np.array(tanks), np.array(kinetic)


def test_runner_agrees_with_the_mujoco_harness_on_the_same_episode(quote):
    """The sway with the limits on, 8 s, on the LWR 4+ with its drives: the runner's plant against MuJoCo's
    (armature exact, 1 ms steps). Both integrators are first order: the tracking error and the tanks agree to
    2 % (measured: docs/safety.md)."""
    from seaic import robots
    from seaic.experiments import lwr4_paper_setup
    from seaic.sim import SimulationConfig

    r = robots.get("lwr4")
    model, params, drives = lwr4_paper_setup()
    params.kinetic_energy_includes_armature = True
    cfg = SimulationConfig.for_model(model, r.urdf_path, drive_inertia=drives, tip_link=r.tip_link, backend="mujoco")
    runner, errors, tanks, _ = _sway_on_runner_and_harness(model, params, cfg)
    print(
        f"\nrunner vs MuJoCo: mean |e_t| {runner['mean_position_error_m']:.5f} / {errors.mean():.5f} m, "
        f"max {runner['max_position_error_m']:.5f} / {errors.max():.5f} m, lowest tank {runner['lowest_tank_J']:.4f} / "
        f"{tanks.min():.4f} J"
    )
    assert runner["mean_position_error_m"] == pytest.approx(errors.mean(), rel=0.02)
    assert runner["max_position_error_m"] == pytest.approx(errors.max(), rel=0.02)
    assert runner["lowest_tank_J"] == pytest.approx(tanks.min(), rel=0.02)
    agreement = max(
        abs(runner["mean_position_error_m"] / errors.mean() - 1),
        abs(runner["max_position_error_m"] / errors.max() - 1),
        abs(runner["lowest_tank_J"] / tanks.min() - 1),
    )
    quote("runner.mujoco.agreement", f"{agreement:.0e}")
    quote("runner.mujoco.mean", f"{runner['mean_position_error_m']:.5f} / {errors.mean():.5f} m")


def test_runner_agrees_with_the_pybullet_harness_on_the_same_episode(quote):
    """The same sway on the bare links (PyBullet has no armature, and rotor inertia added to its links is not
    the model's armature exactly): the runner's plant against PyBullet's (1 ms steps, no joint or link damping).
    The tracking error, the kinetic energy and the tanks agree to 0.5 % (measured: docs/safety.md)."""
    from seaic import robots
    from seaic.sim import SimulationConfig

    r = robots.get("lwr4")
    model = seaic.lwr4()
    cfg = SimulationConfig.for_model(model, r.urdf_path, tip_link=r.tip_link, backend="pybullet")
    runner, errors, tanks, kinetic = _sway_on_runner_and_harness(model, seaic.ControllerParams.paper(7), cfg)
    print(
        f"\nrunner vs PyBullet: mean |e_t| {runner['mean_position_error_m']:.5f} / {errors.mean():.5f} m, "
        f"max {runner['max_position_error_m']:.5f} / {errors.max():.5f} m, lowest tank {runner['lowest_tank_J']:.4f} / "
        f"{tanks.min():.4f} J, max T {runner['max_kinetic_energy_J']:.5f} / {kinetic.max():.5f} J"
    )
    assert runner["mean_position_error_m"] == pytest.approx(errors.mean(), rel=5e-3)
    assert runner["max_position_error_m"] == pytest.approx(errors.max(), rel=5e-3)
    assert runner["max_kinetic_energy_J"] == pytest.approx(kinetic.max(), rel=5e-3)
    assert runner["lowest_tank_J"] == pytest.approx(tanks.min(), rel=5e-3)
    agreement = max(
        abs(runner["mean_position_error_m"] / errors.mean() - 1),
        abs(runner["max_position_error_m"] / errors.max() - 1),
        abs(runner["max_kinetic_energy_J"] / kinetic.max() - 1),
        abs(runner["lowest_tank_J"] / tanks.min() - 1),
    )
    quote("runner.pybullet.agreement", f"{agreement:.0e}")
    quote("runner.pybullet.mean", f"{runner['mean_position_error_m']:.5f} / {errors.mean():.5f} m")
    quote("runner.pybullet.energy", f"{runner['max_kinetic_energy_J']:.5f} / {kinetic.max():.5f} J")


def test_campaign_on_a_local_cluster_resumes_and_finds_a_planted_violation(tmp_path):
    out = tmp_path / "c"
    base = CLI + ["--duration", "2", "--workers", "2", "--out", str(out), "--inject-fault", "10"]
    r = subprocess.run(base + ["--episodes", "8"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["episodes"] == 8 and s["violations"] == 0 and s["max_balance_error_J"]["value"] <= 1e-9
    assert "seaic campaign --replay" in s["max_energy_over"]["replay"]
    # Resume: the 8 done are skipped; 4 more run, one of them (10) with a broken drive.
    r = subprocess.run(base + ["--episodes", "12"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "VIOLATIONS: 1 episodes" in r.stdout and "--replay 10" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["episodes"] == 12 and s["ran_now"] == 4 and s["violated_episodes"][0]["episode"] == 10
    replay = s["violated_episodes"][0]["replay"].split()[2:]  # seaic campaign ... → the arguments
    r = subprocess.run(CLI + replay, capture_output=True, text=True, timeout=120)
    assert r.returncode == 1 and '"violated": true' in r.stdout


def test_campaign_against_a_scheduler_started_here(tmp_path):
    """`dask scheduler` and `dask worker` on 127.0.0.1, the campaign as their client."""
    env = dict(os.environ)
    sched_file = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
         "--no-dashboard", "--scheduler-file", str(sched_file)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
    )  # fmt: skip
    worker = None
    try:
        # Waits for the event (the scheduler file written), polling; 10 min only as a last resort.
        deadline = time.monotonic() + 600
        while not (sched_file.exists() and sched_file.stat().st_size > 0):
            assert scheduler.poll() is None and time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-dashboard"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
        )  # fmt: skip
        out = tmp_path / "c"
        r = subprocess.run(
            CLI + ["--episodes", "4", "--duration", "1", "--scheduler", address, "--out", str(out)],
            capture_output=True, text=True, timeout=600,
        )  # fmt: skip
        assert r.returncode == 0, r.stdout + r.stderr
        assert json.loads((out / "summary.json").read_text())["episodes"] == 4
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.terminate()
                p.wait(timeout=30)


def test_cli_refuses_bad_arguments(tmp_path):
    for extra, message in (
        ([], "--episodes N"),
        (["--episodes", "0"], "must be >= 1"),
        (["--episodes", "2", "--tls-cert", "x.pem"], "go with --scheduler"),
    ):
        r = subprocess.run(CLI + extra + ["--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and message in r.stderr, (extra, r.stderr)


@pytest.mark.parametrize("robot", ["lwr4", "iiwa14", "panda"])
def test_random_episodes_exercise_every_limit_and_keep_the_stricter_invariants(robot):
    """Randomization 2 turns on the torque and rate limits and empties tanks on purpose; run_episode then checks,
    beyond E_max and P_max: |tau| <= torque_limit, |delta tau_o| <= rate * period, every tank >= 0, the telemetry's
    deficit and the monitor's delivered-energy ledger equal to the tanks' own (dropped cycles included), and lambda
    at its closed form (E_tot = E_max whenever the energy limit alone scales the spring). A mutation of the step
    that breaks one of these (the rate limit over 1 s, lambda from q'Mq', the deficit left out of the telemetry, the
    monitor not billing a held command, no clamp at an empty tank) fails here."""
    specs = [campaign.draw_spec(i, seed=2, robot=robot, duration=2.0) for i in range(120)]
    drawn = {
        "torque_limit": sum("torque_limit" in s["params"] for s in specs),
        "torque_rate_limit": sum("torque_rate_limit" in s["params"] for s in specs),
        "emptied tank": sum(s["params"]["tank_initial_energy"] < s["params"]["tank_epsilon"] + 0.051 for s in specs),
        "dropped cycles": sum(s["drop_probability"] > 0 for s in specs),
    }
    assert all(v >= 10 for v in drawn.values()), drawn  # every limit is drawn often enough to be checked
    rows = [campaign.run_episode(s) for s in specs]
    broken = [(r["episode"], r["what"], r["first_violation_s"]) for r in rows if r["violated"]]
    assert not broken, broken
    # Tanks are emptied to epsilon (and the guard and the decoupling then act) in some of them, and in some a tank
    # reaches zero with a deficit within the drawn slack (booked, reported and balanced).
    assert sum(r["lowest_tank_J"] <= s["params"]["tank_epsilon"] + 1e-3 for r, s in zip(rows, specs)) >= 2


def test_tanks_reach_zero_with_a_booked_deficit_in_the_draws():
    """The stricter invariants above see deficits (so that a step that did not clamp a tank at zero, or did not
    report the deficit, fails there): some of those 360 episodes leave one."""
    deficits = 0
    for robot in ("lwr4", "iiwa14", "panda"):
        specs = [campaign.draw_spec(i, seed=2, robot=robot, duration=2.0) for i in range(120)]
        deficits += sum(campaign.run_episode(s)["deficit_J"] > 0 for s in specs)
    assert deficits >= 1


@pytest.mark.parametrize("episode", [4935, 6152])
def test_an_overdraft_beyond_the_slack_ends_in_the_stop(episode):
    """Episodes of the 10⁴ campaign (seed 1) whose emptied tanks, under a rate limit, are overdrawn beyond the slack
    the draw gave them: the controller latches energy_overdraft (its safe stop) at once, after a dropped or rate-held
    period, which the runner accepts; a controller that let the deficit grow without the stop fails here."""
    spec = _randomization_3(episode, seed=1, duration=10.0)
    assert spec["params"]["tank_epsilon"] < 1e-3 and "torque_rate_limit" in spec["params"]
    r = campaign.run_episode(spec)
    assert r["faults"] > 0 and not r["violated"], r
    assert 0 < r["deficit_J"] <= 0.01 + spec["params"]["overdraft_tolerance"], r


def test_the_draw_has_model_error_in_half_the_episodes_and_the_row_records_it():
    """Randomization 3: the plant's drives U(0, 2) × the model's per joint, link masses ±10 %, a payload error, the
    controller's certainty; the plant model built from them differs from the controller's as drawn."""
    specs = [campaign.draw_spec(i, seed=5, robot="iiwa14", duration=1.0) for i in range(200)]
    drawn = [s for s in specs if s["plant"]["armature_ratio"] != [1.0] * 7]
    assert 70 <= len(drawn) <= 130
    assert all(0.0 <= a <= 2.0 for s in drawn for a in s["plant"]["armature_ratio"])
    scaled = [s for s in drawn if s["plant"]["link_mass_scale"]]
    assert 15 <= len(scaled) and all(0.9 <= m <= 1.1 for s in scaled for m in s["plant"]["link_mass_scale"])
    assert sum(1 for s in drawn if s["plant"]["payload"]) >= 10
    assert sum(1 for s in drawn if "armature_certainty" in s["params"]) >= 20
    r = campaign._robot("iiwa14")
    s = next(s for s in drawn if not s["plant"]["link_mass_scale"] and not s["plant"]["payload"])
    plant, fields = campaign.plant_of(s)
    q = np.asarray(s["q0"])
    expected = np.asarray(r.model.mass_matrix(q)) + np.diag((np.asarray(s["plant"]["armature_ratio"]) - 1) * r.armature)
    assert np.allclose(plant.mass_matrix(q), expected, atol=1e-12)
    s = next(s for s in drawn if s["plant"]["link_mass_scale"])
    plant, fields = campaign.plant_of(s)
    assert not fields["plant_gravity_exact"]
    assert not np.allclose(plant.gravity_torques(q), r.model.gravity_torques(q), rtol=1e-3)
    row = campaign.run_episode(s)
    for column in ("armature_ratio_min", "link_mass_error", "payload_error_kg", "stop_work_J", "inertia_fallback_s"):
        assert column in row and column in campaign.COLUMNS
    assert row["link_mass_error"] == pytest.approx(max(abs(m - 1) for m in s["plant"]["link_mass_scale"]))


def test_episodes_with_model_error_keep_the_invariants_and_the_stop_never_pumps():
    """Model-error episodes only, on the three presets: no violation (the runner's plant-side checks included: the
    stop's work on the plant, its energy after a fault, 1.02 E_max on a plant no heavier than the model); lighter
    plants than declared are caught by the inertia fallback in some (in most the drawn error makes no mode pump, and a
    slow pump, b Δt / m ≤ 3, is left to the tanks' guard and the overdraft stop)."""
    rows, fallbacks = [], 0
    for robot in ("lwr4", "iiwa14", "panda"):
        specs = [campaign.draw_spec(i, seed=6, robot=robot, duration=2.0) for i in range(80)]
        specs = [s for s in specs if s["plant"]["armature_ratio"] != [1.0] * 7][:30]
        for s in specs:
            r = campaign.run_episode(s)
            rows.append(r)
            fallbacks += r["inertia_fallback_s"] >= 0
    broken = [(r["episode"], r["what"]) for r in rows if r["violated"]]
    assert not broken, broken
    assert max(r["stop_work_J"] for r in rows) <= 0.05
    assert fallbacks >= 1


def test_the_draw_turns_on_each_safety_function_and_a_reference_that_tries_to_break_it():
    """Randomization 4: a joint-range barrier, a zone and a TCP speed limit in about 30 % of the episodes each, with a
    posture rest and reference past a joint limit, a reference step through the zone's plane and a sway faster than
    the speed limit; every drawn spec is valid for its robot."""
    for robot in ("lwr4", "panda"):
        specs = [campaign.draw_spec(i, seed=7, robot=robot, duration=2.0) for i in range(200)]
        joint = [s for s in specs if "joint_limit_margin" in s["params"]]
        zone = [s for s in specs if "zones" in s["params"]]
        speed = [s for s in specs if "tcp_speed_limit" in s["params"]]
        assert all(35 <= len(x) <= 90 for x in (joint, zone, speed)), (len(joint), len(zone), len(speed))
        model = campaign._robot(robot).model
        lo, hi = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
        for s in joint:
            rest = np.asarray(s["params"]["q_rest"])
            assert np.any(rest > hi + 0.19) or np.any(rest < lo - 0.19)
        for s in zone:
            z = s["params"]["zones"][0]
            n, point = np.asarray(z["normal"]), np.asarray(z["point"])
            beyond = [-(np.asarray(H)[:3, 3] - point) @ n for H in s["reference_poses"]]
            assert max(beyond) >= 0.1 - 1e-9  # a reference pose 0.1-0.3 m past the plane
        for s in speed:
            asked = 2 * np.pi * np.linalg.norm(s["sway_amplitude"]) / s["sway_period"]
            assert asked > s["params"]["tcp_speed_limit"] or np.linalg.norm(s["sway_amplitude"]) >= 0.3 - 1e-9
        for s in specs[:40]:
            campaign.params_from(s).validate(model)
            assert s["reference_times"] == sorted(s["reference_times"])


def test_the_runner_checks_each_safety_function_on_the_plant():
    """An episode with a joint barrier keeps every joint in its range and reports how close it came; the same
    episode started 0.02 rad past a limit is a violation at once (the check can fail); with the functions off the
    row records nothing for them."""
    spec = next(
        s
        for s in (campaign.draw_spec(i, seed=3, duration=4.0) for i in range(100))
        if "joint_limit_margin" in s["params"] and s["plant"]["armature_ratio"] == [1.0] * 7 and not s["pushes"]
    )
    clean = campaign.run_episode(spec)
    assert not clean["violated"], clean
    assert clean["joint_limit_excess_rad"] is not None and clean["joint_limit_excess_rad"] < 0.0
    assert clean["zone_excess_m"] is None or clean["zone_excess_m"] <= 5e-3
    hi = np.asarray(campaign._robot("lwr4").model.upper_limits)
    outside = json.loads(json.dumps(spec))
    outside["q0"][0] = float(hi[0] + 0.02)  # within what joint 0 may give: the torque limit does not excuse it
    started = campaign.run_episode(outside)
    assert started["violated"] and started["what"] == "a joint past its URDF limit", started
    assert started["first_violation_s"] == 0.0 and started["joint_limit_excess_rad"] >= 0.02 - 1e-12
    plain = json.loads(json.dumps(spec))
    for key in ("joint_limit_margin", "zones", "tcp_speed_limit"):
        plain["params"].pop(key, None)
    off = campaign.run_episode(plain)
    assert (
        off["joint_limit_excess_rad"] is None and off["zone_excess_m"] is None and off["speed_excess_m_per_s"] is None
    )


def test_the_runner_holds_a_zones_link_frames_to_it_on_the_plant():
    """A zone listing the LWR's elbow (lwr_4_link): the runner judges the elbow's frame on the plant's own q like
    the TCP. A plane with the elbow 2 cm on its far side (the TCP well inside) is a violation at once, which the TCP
    alone would not be; the plane moved 10 cm the other way keeps the episode clean."""
    spec = next(
        s
        for s in (campaign.draw_spec(i, seed=3, duration=2.0) for i in range(100))
        if not s["pushes"]
        and "zones" not in s["params"]
        and "torque_limit" not in s["params"]
        and all(campaign.plant_of(s)[1][k] for k in ("plant_gravity_exact", "plant_within_declared"))
    )
    m = campaign._robot("lwr4").model
    q0 = np.asarray(spec["q0"])
    elbow, tcp = np.asarray(m.link_pose(q0, "lwr_4_link"))[:3, 3], np.asarray(m.forward_kinematics(q0))[:3, 3]
    n = (tcp - elbow) / np.linalg.norm(tcp - elbow)
    assert np.linalg.norm(tcp - elbow) > 0.2

    def with_zone(offset: float, frames: list[str]) -> dict:
        out = json.loads(json.dumps(spec))
        zone = {"normal": n.tolist(), "point": (elbow + offset * n).tolist(), "margin": 0.05, "frames": frames}
        out["params"]["zones"] = [zone]
        return out

    through = campaign.run_episode(with_zone(0.02, ["lwr_4_link"]))
    assert through["violated"] and through["what"] == "a point more than 5 mm beyond a zone", through
    assert through["first_violation_s"] == 0.0 and through["zone_excess_m"] >= 0.02 - 1e-9
    tcp_only = campaign.run_episode(with_zone(0.02, []))
    assert not tcp_only["violated"] and tcp_only["zone_excess_m"] < -0.1, tcp_only
    clean = campaign.run_episode(with_zone(-0.1, ["lwr_4_link"]))
    assert not clean["violated"], clean
    assert clean["zone_excess_m"] < 0.0


@pytest.mark.parametrize("episode", [8244, 6637, 5888, 1709])
def test_the_pandas_falling_arm_is_not_power_the_controller_delivers(episode):
    """The Panda's 10⁴-episode campaign (seed 1, 2026-12-18) drew torque limits below what holds its shoulder: the
    arm fell, the uncompensated gravity was billed to the tanks as if the controller had delivered it (an overdraft
    after a nominal period, episode 5888), and the stop, pinned at lim − Ĝ, delivered power into the fall (8244,
    6637) or did work on the plant (1709). With the gravity sent within the limits the episode keeps every invariant;
    the limits still cut gravity (the arm is left to it, status.gravity_limited)."""
    spec = campaign.draw_spec(episode, seed=1, robot="panda", duration=10.0)
    row = campaign.run_episode(spec)
    assert not row["violated"], row
    assert row["monitor_violations"] == 0 and row["stop_work_J"] <= 0.05, row
    limits = np.asarray(spec["params"]["torque_limit"])
    assert limits[1] < 60.0  # drawn below the shoulder's 87 N m: in these episodes gravity needs more at times


def test_a_joint_pushed_past_its_limit_where_the_torque_limit_had_priority_is_not_judged_on_its_way_back():
    """Panda episode 7540 (seed 1): a 36 N push through joint 2's barrier whose torque room (the limit less gravity)
    it exceeds: the torque limit has priority while it crosses; the joint then comes back under the rate limit. The
    crossing is excused; the way back is not a second one. Started past the limit it is judged at once."""
    spec = campaign.draw_spec(7540, seed=1, robot="panda", duration=10.0)
    row = campaign.run_episode(spec)
    assert not row["violated"], row
    assert row["joint_limit_excess_rad"] > 0.5  # the push did drive it through
    outside = json.loads(json.dumps(spec))
    outside["q0"][1] = float(np.asarray(campaign._robot("panda").model.lower_limits)[1] - 0.02)
    outside["pushes"] = []
    started = campaign.run_episode(outside)
    assert started["violated"] and started["what"] == "a joint past its URDF limit", started


def test_a_drawn_protective_stop_is_held_to_the_bounds_it_reported():
    """Randomization 5 draws a protective stop in a quarter of the episodes. Where the bound's assumptions hold
    (stop_judged: a plant within the declared range with exact gravity, exact measurements, nominal periods, no push,
    barrier, cut gravity or fault while it brakes), the plant's TCP is at rest no later and no farther than the bounds
    reported as it began; a stop resumed before rest, or pushed, is not judged. The same episode told its stop came
    at a time the bound was reported for a slower arm would not be held to a tighter one: the row keeps the bound of
    the step before the stop."""
    specs = [campaign.draw_spec(i, seed=1, duration=4.0) for i in range(400)]
    stopped = [s for s in specs if "stop_time" in s]
    assert 60 < len(stopped) < 140
    assert {s["stop_category"] for s in stopped} == {1, 2} and any("resume_time" in s for s in stopped)
    judged = 0
    for s in stopped[:60]:
        row = campaign.run_episode(s)
        assert not row["violated"], row
        assert row["stop_time_bound_s"] is not None and row["stop_time_bound_s"] > 0.0
        if row["stop_judged"]:
            judged += 1
            assert row["stop_time_to_rest_s"] <= row["stop_time_bound_s"] * (1 + 1e-9)
            assert row["stop_distance_m"] <= row["stop_distance_bound_m"] * (1 + 1e-9)
            assert all(
                not (p[0] <= s["stop_time"] + row["stop_time_to_rest_s"] and p[1] > s["stop_time"]) for p in s["pushes"]
            )
    assert judged >= 3
    with pytest.raises(seaic.InvalidParameter, match="stop_category"):
        seaic._core.run_episode(
            seaic.lwr4(), seaic.ControllerParams.paper(7), {"q0": [0.0] * 7, "stop_time": 1.0, "stop_category": 3}
        )
    with pytest.raises(seaic.InvalidParameter, match="resume_time"):
        seaic._core.run_episode(
            seaic.lwr4(), seaic.ControllerParams.paper(7), {"q0": [0.0] * 7, "stop_time": 1.0, "resume_time": 0.5}
        )
