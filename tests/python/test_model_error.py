"""Model error (issue 25) on a simulator nobody here wrote (MuJoCo, the drives as exact joint armature): each preset
on plants whose drives carry 0, 0.1, 0.5, 1 and 2 times the model's inertia; the stop on a lighter plant; the
robots' own torque limits; payload mismatch and identification."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import seaic
from seaic import payload, robots
from seaic.sim import Simulation

RATIOS = (0.0, 0.1, 0.5, 1.0, 2.0)


def _robot(name):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        return robots.get(name)


def _run(name, ratio, certainty=None, duration=4.0, latch_at=None, tolerance=None):
    """The preset's controller (limits on, its torque limits) tracking a 0.1 m sine from q0 on MuJoCo with the
    plant's drives at ``ratio`` × the model's; ``latch_at`` s: a NaN reference from then on (a latched fault)."""
    r = _robot(name)
    p = r.params
    if certainty is not None:
        p.armature_certainty = certainty
    if tolerance is not None:
        p.inertia_mismatch_tolerance = tolerance
    config = r.simulation_config(backend="mujoco")
    config.drive_inertia = {k: ratio * a for k, a in zip(r.model.joint_names, r.armature)}
    out = {"T": [], "fault": None, "fault_k": None, "fallback_k": None, "tau_over": 0.0, "tau_share": 0.0}
    limits = np.asarray(p.torque_limit)
    H0 = np.asarray(r.model.forward_kinematics(r.q0))
    with Simulation(config) as sim:
        c = seaic.Controller(r.model, p)
        sim.reset(r.q0)
        c.reset(r.q0)
        for k in range(int(round(duration / 1e-3))):
            H = H0.copy()
            H[1, 3] += 0.1 * np.sin(2 * np.pi * k * 1e-3 / 4.0)
            if latch_at is not None and k * 1e-3 >= latch_at:
                H[0, 3] = np.nan
            c.set_reference(H)
            q, qd = sim.joint_state()
            tau = np.array(c.step(q, qd))
            t = c.telemetry
            out["T"].append(0.5 * qd @ sim.mass_matrix(q) @ qd)
            out["tau_over"] = max(out["tau_over"], float(np.max(np.abs(tau) - limits)))
            out["tau_share"] = max(out["tau_share"], float(np.max(np.abs(tau) / limits)))
            if t.status.fault and out["fault"] is None:
                out["fault"], out["fault_k"] = t.status.fault_code, k
            if t.status.inertia_fallback and out["fallback_k"] is None:
                out["fallback_k"] = k
            sim.step(tau)
    out["T"] = np.asarray(out["T"])
    out["E_max"] = p.E_max
    return out


def _after_fault_ok(run) -> tuple[bool, str]:
    """Either no fault, or after the first: the plant's energy never 0.05 J above its value at the fault and below
    1e-3 J within 2 s."""
    if run["fault"] is None:
        return True, "no fault"
    T, k = run["T"], run["fault_k"]
    rise = float(np.max(T[k:]) - T[k])
    later = float(T[min(k + 2000, len(T) - 1)])
    return rise <= 0.05 and later < 1e-3 and k + 2000 < len(T), f"rise {rise:.3g} J, 2 s later {later:.3g} J"


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "panda"])
def test_each_preset_keeps_its_promises_with_its_drives_at_0_to_2_times_the_model(name, quote):
    energies, shares, bare = [], [], None
    for ratio in RATIOS:
        declared = _run(name, ratio, certainty=min(ratio, 1.0))  # the certainty at the plant's ratio
        assert declared["fault"] is None, (ratio, declared["fault"])
        assert declared["fallback_k"] is None, ratio
        assert declared["T"].max() <= 1.02 * declared["E_max"], (ratio, declared["T"].max())
        assert declared["tau_over"] <= 1e-9, (ratio, declared["tau_over"])
        default = _run(name, ratio)  # the preset's own certainty
        ok, why = _after_fault_ok(default)
        assert ok, (ratio, why)
        assert default["tau_over"] <= 1e-9, (ratio, default["tau_over"])
        energies.append(declared["T"].max())
        shares.append(max(declared["tau_share"], default["tau_share"]))
        bare = default if ratio == 0.0 else bare
    low, high = f"{min(energies):.2g}", f"{max(energies):.2g}"
    quote(f"model_error.{name}.energy", low if low == high else f"{low}-{high}")
    quote(f"model_error.{name}.command", f"{100 * max(shares):.0f} %")
    if name != "panda":  # the Panda's model has no drives: nothing for a lighter plant to miss
        assert bare is not None and bare["fallback_k"] is not None and bare["fault"] is None
        quote(f"model_error.{name}.fallback_step", str(bare["fallback_k"]))
        quote(f"model_error.{name}.fallback_energy", f"{bare['T'].max():.2g} J")


def test_the_issue_case_iiwa_without_drives_no_longer_pumps():
    """iiwa 14 on the bare links with the model's certainty: the damping bound on the model let b Δt / M ≈ 36
    through and the stop kept pumping (83 MJ). Now the first periods flag the lighter plant and the links take
    over: no fault, the plant's energy stays below E_max. Without the fallback (a tolerance nobody reaches) the
    tanks are overdrawn, and the stop, bounded on the links, takes the energy out."""
    caught = _run("iiwa14", 0.0, certainty=1.0)
    assert caught["fallback_k"] is not None and caught["fallback_k"] <= 10
    assert caught["fault"] is None
    assert caught["T"].max() <= 1.02 * caught["E_max"]
    blind = _run("iiwa14", 0.0, certainty=1.0, tolerance=1e300)
    assert blind["fault"] == seaic.Fault.energy_overdraft
    ok, why = _after_fault_ok(blind)
    assert ok, why


@pytest.mark.parametrize("name", ["lwr4", "iiwa14"])
def test_the_stop_takes_the_energy_out_of_a_plant_lighter_than_its_model(name):
    """A latched fault (a NaN reference at 1 s) on plants whose drives carry less than the model says, with the
    default certainty: the stop's damping, bounded on the links, never pumps."""
    for ratio in (0.0, 0.1, 0.5):
        run = _run(name, ratio, latch_at=1.0, tolerance=1e300)  # no fallback before: the stop alone
        assert run["fault"] is not None
        ok, why = _after_fault_ok(run)
        assert ok, (ratio, why)


def test_presets_apply_the_makers_limits_and_declare_a_certainty():
    for name in robots.names():
        r = _robot(name)
        p = r.params
        assert np.array_equal(np.asarray(p.torque_limit), np.asarray(r.torque_limits)), name
        assert 0.0 <= p.armature_certainty <= 1.0
    assert _robot("panda").params.torque_rate_limit == 1000.0  # Franka's tau_dot_max
    assert _robot("lwr4").params.armature_certainty == robots.LWR4_ARMATURE_CERTAINTY
    assert _robot("iiwa14").params.armature_certainty == robots.IIWA14_ARMATURE_CERTAINTY


# ---------------------------------------------------------------------------- payload
def _hold_with_payload(told: float, carried: float, seconds: float = 2.0):
    """iiwa 14 holding q0 on MuJoCo; the controller is told ``told`` kg, the plant carries ``carried`` kg."""
    r = _robot("iiwa14")
    p = r.params
    com = np.array([0.0, 0.0, 0.05])
    p.payload = seaic.Payload(mass=told, com=com)
    p.contact = seaic.ContactParams(observer_gain=50.0, payload_threshold=5.0)
    config = r.simulation_config(backend="mujoco", payload=seaic.Payload(mass=carried, com=com) if carried else None)
    first, error = None, None
    with Simulation(config) as sim:
        c = seaic.Controller(r.model, p)
        c.set_reference(np.asarray(r.model.forward_kinematics(r.q0)))
        sim.reset(r.q0)
        c.reset(r.q0)
        for k in range(int(seconds / 1e-3)):
            q, qd = sim.joint_state()
            tau = np.array(c.step(q, qd))
            t = c.telemetry
            if t.status.payload_mismatch and first is None:
                first = k * 1e-3
            error = t.payload_error_N
            sim.step(tau)
    return first, error


def test_a_payload_told_but_not_carried_or_carried_but_not_told_is_reported_within_a_second_at_rest():
    weight = 2.0 * 9.81
    first, error = _hold_with_payload(told=2.0, carried=0.0)
    assert first is not None and first <= 1.0, first
    assert error == pytest.approx(-weight, rel=0.05)  # lighter than declared
    first, error = _hold_with_payload(told=0.0, carried=2.0)
    assert first is not None and first <= 1.0, first
    assert error == pytest.approx(weight, rel=0.05)  # heavier than declared
    first, error = _hold_with_payload(told=2.0, carried=2.0)
    assert first is None
    assert abs(error) < 0.05 * weight


def test_the_payload_check_is_refused_without_the_observer():
    p = _robot("iiwa14").params
    with pytest.raises(seaic.InvalidParameter, match="observer_gain"):
        p.contact = seaic.ContactParams(payload_threshold=5.0)
        p.validate(7)


def test_the_regressor_is_the_payloads_gravity_torque():
    """Y(q) θ equals the gravity torque the controller computes with the payload declared, less the model's."""
    r = _robot("iiwa14")
    load = seaic.Payload(mass=1.5, com=np.array([0.02, -0.01, 0.07]))
    p = r.params
    p.payload = load
    c = seaic.Controller(r.model, p)
    rng = np.random.default_rng(3)
    lo, hi = np.asarray(r.model.lower_limits), np.asarray(r.model.upper_limits)
    for _ in range(5):
        q = rng.uniform(lo, hi)
        c.set_reference(np.asarray(r.model.forward_kinematics(q)))
        c.reset(q)
        c.step(q, np.zeros(7))
        with_payload = np.asarray(c.telemetry.gravity_torque)
        theta = np.r_[load.mass, load.mass * np.asarray(load.com)]
        predicted = np.asarray(r.model.gravity_torques(q)) + payload.regressor(r.model, q) @ theta
        assert np.max(np.abs(predicted - with_payload)) < 1e-9


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "panda"])
def test_identify_recovers_a_payload_on_the_simulator(name, quote):
    load = seaic.Payload(mass=1.5, com=np.array([0.01, -0.02, 0.05]))
    est, samples = payload.identify_on_simulator(name, load)
    assert est.mass == pytest.approx(1.5, rel=0.05)
    assert np.linalg.norm(np.asarray(est.com) - np.asarray(load.com)) < 0.01
    declared = est.payload()
    assert declared.mass == pytest.approx(est.mass)
    assert len(samples) == est.poses == 6
    mass_error = abs(est.mass - 1.5) / 1.5
    com_error = np.linalg.norm(np.asarray(est.com) - np.asarray(load.com))
    quote(f"model_error.{name}.identified", f"{100 * mass_error:.1g} %, {1e3 * com_error:.1g} mm")


def test_identify_names_what_is_wrong():
    r = _robot("iiwa14")
    q = np.asarray(r.q0)
    tau = np.asarray(r.model.gravity_torques(q))
    with pytest.raises(ValueError, match="at least 2"):
        payload.identify(r.model, [(q, tau)])
    with pytest.raises(ValueError, match="centre of mass"):
        payload.identify(r.model, [(q, tau), (q, tau), (q, tau)])  # one orientation: c along g is free
    with pytest.raises(ValueError, match=r"samples\[1\]"):
        payload.identify(r.model, [(q, tau), (q[:6], tau)])
    with pytest.raises(ValueError, match="finite"):
        payload.identify(r.model, [(q, tau), (q, tau * np.nan)])
    negative = payload.PayloadEstimate(-0.5, np.zeros(3), 0.0, 1.0, 2)
    with pytest.raises(ValueError, match="negative"):
        negative.payload()


def test_the_cli_identifies_a_payload_and_refuses_a_bad_com():
    run = subprocess.run(
        [sys.executable, "-m", "seaic", "identify-payload", "--robot", "panda", "--mass", "1.2", "--json"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    result = json.loads(run.stdout)
    assert abs(result["mass_error_percent"]) < 5 and result["com_error_m"] < 0.01, result
    bad = subprocess.run(
        [sys.executable, "-m", "seaic", "identify-payload", "--com", "1,2"], capture_output=True, text=True, timeout=60
    )
    assert bad.returncode == 2 and "--com" in bad.stderr
