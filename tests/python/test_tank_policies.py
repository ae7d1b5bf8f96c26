"""Tank policies (per_joint, shared, budgeted), the task's energy rate and the budget, against closed forms and
on the paper's task with joint friction in PyBullet (seaic.autonomy)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import seaic
from seaic import autonomy, tanks
from seaic.experiments import REFERENCE_PERIOD, RunConfig, run_tanks


def _controller(policy, **fields):
    model = seaic.lwr4()
    p = seaic.ControllerParams.paper(7)
    p.tank_policy = policy
    for k, v in fields.items():
        setattr(p, k, v)
    c = seaic.Controller(model, p)
    q = np.asarray(seaic.robots.ELBOW_LOW)
    c.set_reference(model.forward_kinematics(q))
    c.reset(q)
    return c, q


def test_budget_for_and_refill_power_are_the_stated_closed_forms():
    assert tanks.budget_for(600.0, 0.2, 0.25) == pytest.approx(150.0, rel=1e-15)
    assert tanks.budget_for(10.0, 0.0) == 0.0
    assert tanks.refill_power_for(0.2, 2.0) == pytest.approx(0.4)
    assert tanks.refill_power_for(1.5, 2.0) == 2.0  # never above P_max
    assert tanks.refill_power_for(0.0, 2.0) == pytest.approx(0.02)  # a budget that can be drawn
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="rate"):
            tanks.budget_for(10.0, bad)
    with pytest.raises(ValueError, match="duration"):
        tanks.budget_for(0.0, 1.0)
    with pytest.raises(TypeError, match="duration"):
        tanks.budget_for("10", 1.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="above P_max"):
        tanks.refill_power_for(3.0, 2.0)
    p = tanks.budgeted(seaic.ControllerParams.paper(7), duration=600.0, rate=0.2)
    assert p.tank_policy == seaic.TankPolicy.budgeted and p.tank_budget == pytest.approx(150.0)
    p.validate(7)


def test_policy_parameters_are_checked_by_name():
    p = seaic.ControllerParams.paper(7)
    p.tank_policy = "shared"  # a name is accepted
    assert p.tank_policy == seaic.TankPolicy.shared
    with pytest.raises(seaic.InvalidParameter, match="unknown policy 'pooled'"):
        p.tank_policy = "pooled"
    with pytest.raises(TypeError, match="tank_policy"):
        p.tank_policy = 2
    p.tank_policy = seaic.TankPolicy.budgeted
    with pytest.raises(seaic.InvalidParameter) as e:
        p.validate(7)
    assert e.value.parameter == "tank_refill_power"
    p.tank_refill_power = 2.5
    with pytest.raises(seaic.InvalidParameter, match="P_max"):
        p.validate(7)
    p.tank_refill_power = 1.0
    p.tank_budget = -1.0
    with pytest.raises(seaic.InvalidParameter) as e:
        p.validate(7)
    assert e.value.parameter == "tank_budget"
    config = seaic.MonitorConfig.from_params(p.copy())
    assert config.tank_policy == seaic.TankPolicy.budgeted


def _drive(c, q, qd, steps):
    """Moves the measured joints at qd whatever the torque (a plant that ignores it): the tanks pay τ·Δq."""
    for _ in range(steps):
        c.step(q, qd)
        q = q + 1e-3 * qd
    return q


def test_shared_reservoir_pays_one_joint_beyond_its_own_tank():
    """A joint whose own tank would run dry draws on the others' energy: the reservoir's balance is exact and
    nothing is stranded."""
    per_joint, q = _controller(seaic.TankPolicy.per_joint, tank_initial_energy=1.0, tank_epsilon=0.1)
    shared, _ = _controller(seaic.TankPolicy.shared, tank_initial_energy=1.0, tank_epsilon=0.1)
    H = per_joint.reference.copy()
    H[1, 3] += 0.3  # a spring that pulls the tip along y
    for c in (per_joint, shared):
        c.set_reference(H)
        c.set_energy_limit(False)
    t0 = shared.telemetry_dict()
    assert t0["total_tank_energy"] == pytest.approx(7.0)
    qd = np.zeros(7)
    qd[0] = 0.05  # joint 1 moves slowly with its torque: its tank pays (P_c = P_max)
    sign = np.sign(per_joint.step(q, np.zeros(7))[0] - per_joint.telemetry_dict()["gravity_torque"][0])
    qd[0] *= sign
    _drive(per_joint, q, qd, 3000)
    _drive(shared, q, qd, 3000)
    tp, ts = per_joint.telemetry_dict(), shared.telemetry_dict()
    assert tp["tank_depleted"][0]  # joint 1's own tank ran down to eps
    used = 7.0 - ts["total_tank_energy"]
    assert used > 1.0  # the reservoir gave joint 1 more than its own 1 J
    assert not np.any(ts["tank_depleted"])
    assert np.allclose(ts["tank_energy"], ts["total_tank_energy"])  # every entry shows the reservoir
    assert abs(used - ts["delivered_energy"]) < 1e-12  # the reservoir paid exactly what was delivered


def test_budgeted_refill_is_bounded_and_the_balance_exact():
    c, q = _controller(
        seaic.TankPolicy.budgeted, tank_initial_energy=1.0, tank_epsilon=0.1, tank_budget=0.5, tank_refill_power=0.1
    )
    H = c.reference.copy()
    H[1, 3] += 0.3
    c.set_reference(H)
    c.set_energy_limit(False)
    qd = np.zeros(7)
    qd[0] = 0.05 * np.sign(c.step(q, np.zeros(7))[0] - c.telemetry_dict()["gravity_torque"][0])
    powers, remaining = [], []
    for _ in range(8000):
        c.step(q, qd)
        q = q + 1e-3 * qd
        t = c.telemetry_dict()
        powers.append(t["refill_power"])
        remaining.append(t["budget_remaining"])
    assert max(powers) <= 0.1 * (1 + 1e-12) and max(powers) > 0.0
    assert remaining[-1] == 0.0 and c.budget_spent == pytest.approx(0.5, abs=1e-12)  # all of it, no more
    assert np.all(np.diff(remaining) <= 0.0)
    t = c.telemetry_dict()
    # Σ H = Σ H(0) − delivered − discarded + spent (no upper bound: nothing discarded), to rounding.
    balance = 7.0 - t["delivered_energy"] + c.budget_spent - t["total_tank_energy"]
    assert abs(balance) < 1e-12
    assert np.allclose(c.tank_refilled.sum(), c.budget_spent, atol=1e-15)
    # A larger budget published later applies at once: tank_budget less what was spent.
    p = c.params.copy()
    p.tank_budget = 2.0
    c.set_params(p)
    c.step(q, qd)
    assert c.telemetry_dict()["budget_remaining"] == pytest.approx(1.5 - c.telemetry_dict()["refill_power"] * 1e-3)


def test_task_energy_rate_matches_the_delivered_power_of_a_steady_draw():
    """A steady motion against a constant spring torque: the rate is the power delivered (per joint, the
    positive parts), averaged over the window."""
    c, q = _controller(seaic.TankPolicy.per_joint, task_energy_window=1.0, tank_initial_energy=50.0)
    H = c.reference.copy()
    H[1, 3] += 0.3
    c.set_reference(H)
    c.set_energy_limit(False)
    c.set_power_limit(False)
    qd = np.zeros(7)
    qd[0] = 1e-3  # slow: the torque stays constant
    delivered = []
    for _ in range(1500):
        c.step(q, qd)
        q = q + 1e-3 * qd
        delivered.append(c.telemetry_dict()["delivered_power"])
    rate = c.telemetry_dict()["task_energy_rate"]
    expected = max(0.0, float(np.mean(delivered[-1000:])))
    assert rate == pytest.approx(expected, rel=0.03, abs=1e-9)


@pytest.fixture(scope="module")
def autonomy_run():
    """The comparison, shortened: 130 s per policy with 1 N m of friction (the per_joint tanks of the paper's
    task decouple near 114 s; the full 600 s run is `seaic run autonomy`)."""
    return autonomy.run_autonomy(duration=130.0, calibration=20.0, record_every=5)


def test_autonomy_per_joint_decouples_shared_later_budgeted_never(autonomy_run):
    a = {name: r.summary["autonomy"] for name, r in autonomy_run["policies"].items()}
    print("\n" + autonomy.table(autonomy_run))
    assert a["per_joint"]["first_decoupling_s"] is not None and a["per_joint"]["first_decoupling_s"] < 130.0
    assert a["shared"]["first_decoupling_s"] is None  # 84 J in one reservoir: later than 130 s
    assert a["budgeted"]["first_decoupling_s"] is None
    assert 0.0 < a["budgeted"]["budget_spent_J"] <= a["budgeted"]["budget_J"]
    for name, s in a.items():
        assert s["tank_balance_error_J"] <= 1e-9, name
        assert s["monitor_violations"] == 0, name
    assert autonomy.verdict(autonomy_run) == []
    # The budgeted run delivered no more than the initial energy, the budget spent and what was returned.
    b = autonomy_run["policies"]["budgeted"].columns
    lhs = b["delivered_energy"][-1]
    rhs = a["budgeted"]["initial_tank_energy_J"] + b["budget_spent"][-1] - b["total_tank_energy"][-1]
    assert abs(lhs - rhs) <= 1e-9


def test_tanks_experiment_takes_the_policy_and_the_rate_tracks_friction():
    """`run_tanks` under each policy with friction: the task's rate is positive and grows with the friction."""
    rates = {}
    for friction in (0.5, 1.5):
        cfg = RunConfig(duration=15.0, joint_friction=friction, task_energy_window=2 * REFERENCE_PERIOD)
        r = run_tanks(cfg, force_start=15.0)
        rates[friction] = r.summary["tanks"]["task_energy_rate_final_W"]
        assert r.summary["tank_balance_error_J"] <= 1e-9
    assert 0.0 < rates[0.5] < rates[1.5]


def test_cli_tanks_policy_arguments_are_checked(tmp_path):
    cli = [sys.executable, "-m", "seaic", "run", "tanks", "--duration", "1", "--out", str(tmp_path / "o")]
    bad = [
        (["--tank-policy", "budgeted"], "needs --tank-budget"),
        (["--tank-budget", "5"], "go with --tank-policy budgeted"),
        (["--tank-policy", "budgeted", "--tank-budget", "5", "--tank-refill-power", "3"], "P_max"),
        (["--tank-policy", "pooled"], "invalid choice"),
    ]
    for extra, message in bad:
        r = subprocess.run(cli + extra, capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and message in r.stderr, (extra, r.stderr)
    r = subprocess.run(
        cli + ["--tank-policy", "budgeted", "--tank-budget", "5", "--tank-refill-power", "0.5"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
