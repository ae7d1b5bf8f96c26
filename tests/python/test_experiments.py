"""The PyBullet harness and short versions of the paper's experiments (a few simulated seconds each)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pybullet")

import seaic  # noqa: E402
from seaic import experiments as ex  # noqa: E402
from seaic.robots import LWR4_DRIVE_INERTIA  # noqa: E402
from seaic.sim import Simulation, urdf_with_drive_inertia  # noqa: E402

E_MAX, P_MAX = 1.0, 2.0
TOL = 1e-9

LWR_DRIVES = dict(zip(seaic.lwr4().joint_names, LWR4_DRIVE_INERTIA))  # joint name -> kg m²


@pytest.fixture(scope="module")
def model():
    """The controller's model of the experiments (links, drives as armature, link-only energy)."""
    return ex.lwr4_paper_setup()[0]


def paper_params():
    return ex.lwr4_paper_setup()[1]


@pytest.fixture(scope="module")
def comanipulation():
    return ex.run_comanipulation(duration=6.0)  # three parts of 2 s, the last with the hand


@pytest.fixture(scope="module")
def tanks():
    # Limits on after 0.5 s; the -10 N pulse from 2 s to 3 s.
    return ex.run_tanks(duration=4.0, init_phase=0.5, force_start=2.0, force_length=1.0)


def test_drive_inertia_urdf_is_physical_and_adds_the_rotor(tmp_path):
    model = seaic.lwr4()  # the links only
    path = urdf_with_drive_inertia(seaic.LWR4_URDF, LWR_DRIVES, str(tmp_path / "drives.urdf"))
    drives = seaic.RobotModel.from_urdf_file(path, "lwr_base_link", "lwr_7_link")  # seaic validates the tensors
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.uniform(model.lower_limits, model.upper_limits)
        extra = drives.mass_matrix(q) - model.mass_matrix(q)
        assert np.linalg.eigvalsh(extra).min() > -1e-12  # the rotors only add inertia
        assert np.all(np.diag(extra) >= np.array(LWR4_DRIVE_INERTIA) - 1e-12)
        assert extra[6, 6] == pytest.approx(LWR4_DRIVE_INERTIA[6], abs=1e-12)  # only link 7 turns with joint 7
        assert drives.gravity_torques(q) == pytest.approx(model.gravity_torques(q), abs=1e-12)


def test_simulation_matches_the_model_and_holds_still(model):
    """With the controller's gravity compensation and no reference error the arm does not move: PyBullet's
    velocity motors are off, damping is zero, and its gravity equals the model's."""
    with Simulation(joint_names=model.joint_names) as sim:
        ctrl = seaic.Controller(model, paper_params())
        sim.reset(ex.ELBOW_LOW)
        ctrl.set_reference(model.forward_kinematics(ex.ELBOW_LOW))
        ctrl.reset(ex.ELBOW_LOW)
        for _ in range(1000):
            q, qd = sim.joint_state()
            sim.step(ctrl.step(q, qd))
        q, qd = sim.joint_state()
        assert np.max(np.abs(q - ex.ELBOW_LOW)) < 1e-6
        # Without any torque the arm falls: the default velocity motors really are disabled.
        for _ in range(200):
            sim.step(np.zeros(7))
        assert np.max(np.abs(sim.joint_state()[0] - ex.ELBOW_LOW)) > 0.01


def test_link_damping_is_zero_unless_asked(tmp_path, model):
    """PyBullet's default link damping (0.04) would dissipate energy: with it set to zero, gravity off and
    no torque, the arm's kinetic energy is kept (to the integrator's accuracy); with 0.04 it is not."""
    drives = seaic.RobotModel.from_urdf_file(
        urdf_with_drive_inertia(seaic.LWR4_URDF, LWR_DRIVES, str(tmp_path / "d.urdf")),
        "lwr_base_link",
        "lwr_7_link",
    )
    qd0 = np.array([0.3, -0.2, 0.4, 0.3, -0.5, 0.6, 0.8])

    def kinetic_ratio(link_damping):
        with Simulation(joint_names=model.joint_names, gravity=(0, 0, 0), link_damping=link_damping) as sim:
            sim.reset(ex.ELBOW_LOW, qd0)
            for _ in range(500):
                sim.step(np.zeros(7))
            q, qd = sim.joint_state()
        return (qd @ drives.mass_matrix(q) @ qd) / (qd0 @ drives.mass_matrix(ex.ELBOW_LOW) @ qd0)

    undamped, damped = kinetic_ratio(0.0), kinetic_ratio(0.04)
    assert abs(undamped - 1) < 0.02, undamped
    assert damped < undamped - 0.005, (damped, undamped)


def test_limits_off_converges_to_a_fixed_reference(model):
    """Bound: the equilibrium is the reference itself (the model's gravity equals PyBullet's to 1e-9, so the
    static error is ~1e-9 N m / K), and the slowest closed-loop mode decays by about e per second
    (measured: the error falls by ~0.39 per second). A 7 cm, 0.06 rad step must end below 0.1 mm and 1e-4
    rad after 8 s, falling every second."""
    with Simulation(joint_names=model.joint_names) as sim:
        p = paper_params()
        p.energy_limit = p.power_limit = False
        ctrl = seaic.Controller(model, p)
        H = model.forward_kinematics(ex.ELBOW_LOW)
        H[:3, 3] += [0.05, -0.05, 0.03]
        sim.reset(ex.ELBOW_LOW)
        ctrl.set_reference(H)
        ctrl.reset(ex.ELBOW_LOW)
        errors = []
        for k in range(8000):
            q, qd = sim.joint_state()
            sim.step(ctrl.step(q, qd))
            if k % 1000 == 999:
                errors.append(ctrl.telemetry.position_error)
        assert all(b < a for a, b in zip(errors, errors[1:])), errors
        assert errors[-1] < 1e-4
        assert ctrl.telemetry.orientation_error < 1e-4


def _limits_on(result):
    return result.columns["part"] > 0  # part 0 has the limits off in both arm experiments


def test_energy_limit_holds_at_every_step(tanks, comanipulation):
    for r in (tanks, comanipulation):
        c = r.columns
        m = _limits_on(r) & (c["kinetic_energy"] < E_MAX) & (np.linalg.norm(c["external_force"], axis=1) == 0)
        assert np.sum(m) > 1000
        assert np.max(c["total_energy"][m]) <= E_MAX * (1 + TOL)
        assert np.any(c["energy_limit_active"][m])  # the limit really acted


def test_power_limit_holds_at_every_step(tanks, comanipulation):
    for r in (tanks, comanipulation):
        c = r.columns
        m = _limits_on(r)
        assert np.max(c["controller_power"][m]) <= P_MAX * (1 + TOL)


@pytest.mark.parametrize("energy_limit", [True, False])
def test_limits_act_on_a_reference_step(model, energy_limit):
    """A 15 cm reference step, in closed loop on PyBullet. With both limits λ holds the energy at E_max while
    the arm accelerates; with the power limit alone the spring's 11 J would drive far more than P_max, and
    β must cap it. The invariants hold at every step."""
    with Simulation(joint_names=model.joint_names) as sim:
        params = paper_params()
        params.energy_limit = energy_limit
        ctrl = seaic.Controller(model, params)
        H = model.forward_kinematics(ex.ELBOW_LOW)
        H[:3, 3] += [0.0, 0.15, 0.0]
        sim.reset(ex.ELBOW_LOW)
        ctrl.set_reference(H)
        ctrl.reset(ex.ELBOW_LOW)
        power_steps = energy_steps = 0
        for _ in range(3000):
            q, qd = sim.joint_state()
            sim.step(ctrl.step(q, qd))
            t = ctrl.telemetry
            assert t.controller_power <= P_MAX * (1 + TOL)
            if energy_limit and t.kinetic_energy < E_MAX:
                assert t.total_energy <= E_MAX * (1 + TOL)
            power_steps += t.status.power_limit_active
            energy_steps += t.status.energy_limit_active
        if energy_limit:
            assert energy_steps > 100
        else:
            assert power_steps > 100 and energy_steps == 0


def test_no_power_injected_while_energy_at_or_above_limit(model, comanipulation):
    """A hard shove (150 N along y for 0.3 s) drives the arm's kinetic energy above E_max with the limits on:
    while the total energy is above E_max the controller injects no power (λ = 0, only damping)."""
    with Simulation(joint_names=model.joint_names) as sim:
        ctrl = seaic.Controller(model, paper_params())
        H = model.forward_kinematics(ex.ELBOW_LOW)
        sim.reset(ex.ELBOW_LOW)
        ctrl.set_reference(H)
        ctrl.reset(ex.ELBOW_LOW)
        above = 0
        for k in range(2000):
            sim.set_tip_force([0.0, 150.0, 0.0] if 200 <= k < 500 else [0.0, 0.0, 0.0])
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            t = ctrl.telemetry
            if t.total_energy > E_MAX * (1 + TOL):
                above += 1
                assert t.controller_power <= TOL, (k, t.controller_power)
                assert t.energy_scale == 0.0
            sim.step(tau)
        assert above > 50, above  # the shove really took the energy above the limit
    # And the simulated hand of part 3 pushes hard enough to matter.
    hand = comanipulation.columns["part"] == 2
    assert np.any(np.linalg.norm(comanipulation.columns["hand_force"][hand], axis=1) > 10.0)


def test_tanks_balance_and_stay_non_negative(tanks, comanipulation):
    for r in (tanks, comanipulation):
        c = r.columns
        assert np.min(c["tank_energy"]) >= 0.0
        assert r.summary["tank_balance_error_J"] < 1e-9
        assert r.summary["faults"] == 0


def test_tank_energies_rise_during_the_force_pulse(tanks):
    c = tanks.columns
    t = c["time"]
    start, end = np.searchsorted(t, 2.0), np.searchsorted(t, 3.0)
    gain = c["tank_energy"][end] - c["tank_energy"][start]
    assert gain[:3].sum() > 0.05, gain  # Fig. 8: the tanks of joints 1-3 are refilled by the push
    assert gain[0] > 0


def test_onedof_experiment_exercises_limits_and_tank():
    r = ex.run_onedof(duration=15.0)
    s = r.summary
    assert s["energy_limit_steps"] > 0 and s["power_limit_steps"] > 0 and s["tank_depleted_steps"] > 0
    c = r.columns
    assert np.max(c["controller_power"]) <= 2.0 * (1 + TOL)
    m = c["kinetic_energy"] < 1.0
    assert np.max(c["total_energy"][m & (c["external_force"] == 0)]) <= 1.0 * (1 + TOL)
    assert np.min(c["tank_energy"]) >= 0 and s["tank_balance_error_J"] < 1e-9


def test_cli_writes_every_file(tmp_path):
    out = tmp_path / "results"
    proc = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "all", "--duration", "2", "--out", str(out), "--joint-friction", "0.5"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    assert "paper" in proc.stdout and "limits on + hand" in proc.stdout
    for name in [
        "comanipulation.csv",
        "comanipulation.png",
        "tanks.csv",
        "tanks.png",
        "onedof.csv",
        "onedof.png",
        "summary.json",
    ]:
        assert (out / name).stat().st_size > 0, name
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"comanipulation", "tanks", "onedof", "_files"}
    del summary["_files"]
    assert summary["tanks"]["joint_friction_Nm"] == 0.5
    for s in summary.values():
        assert s["wall_time_s"] > 0 and s["real_time_factor"] > 0
        for part in s["parts"].values():
            for key in [
                "position_error_mean_m",
                "position_error_sd_m",
                "max_total_energy_J",
                "max_controller_power_W",
                "min_tank_energy_J",
            ]:
                assert key in part
    for part in summary["comanipulation"]["parts"].values():
        assert "orientation_error_mean_rad" in part and "paper_position_error_mean_m" in part
    header = (out / "comanipulation.csv").read_text().splitlines()[0].split(",")
    for col in [
        "time",
        "q_0",
        "qd_6",
        "tau_3",
        "total_energy",
        "energy_scale",
        "damping_scale",
        "controller_power",
        "tank_energy_6",
        "torque_before_tanks_0",
        "position_error",
        "orientation_error",
        "external_force_1",
    ]:
        assert col in header, col
