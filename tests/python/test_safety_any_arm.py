"""Safety on any arm (issue 9), on PyBullet: a robot nobody here wrote (pybullet_data's KUKA iiwa, whose last
link moves 0.001 kg·m²) with the README's gains, the LWR 4+ with its drives scaled down to nothing, and the
independent monitor catching a planted violation. Every check uses the plant's state."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

pybullet_data = pytest.importorskip("pybullet_data")

from invariant_checks import InvariantTracker  # noqa: E402

import seaic  # noqa: E402
from seaic import experiments as ex  # noqa: E402
from seaic.__main__ import report  # noqa: E402
from seaic.experiments import registry  # noqa: E402
from seaic.sim import Simulation  # noqa: E402

IIWA = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa", "model.urdf")


@pytest.mark.parametrize("limits", [True, False])
def test_iiwa_with_the_readme_gains(limits, quote):
    """Start pose + 10 cm along base y, then y + 0.3 sin(2πt/4) for 20 s, then 2 s of hold."""
    model = seaic.RobotModel.from_urdf_file(IIWA, "lbr_iiwa_link_0", "lbr_iiwa_link_7")
    p = seaic.ControllerParams(
        K_t=1000 * np.eye(3),
        K_o=100 * np.eye(3),
        K_c=np.zeros((3, 3)),
        B=50 * np.eye(7),
        E_max=1.0,
        P_max=2.0,
        energy_limit=limits,
        power_limit=limits,
    )
    ctrl = seaic.Controller(model, p)
    q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])
    H0 = model.forward_kinematics(q0)
    with Simulation(
        urdf_path=IIWA, tip_link="lbr_iiwa_link_7", drive_inertia=None, joint_names=model.joint_names
    ) as sim:
        sim.reset(q0)
        ctrl.reset(q0)
        tracker = InvariantTracker(
            ctrl, model, f"iiwa, limits {'on' if limits else 'off'}", plant_mass_matrix=sim.mass_matrix
        )
        max_T, max_speed, max_effort = 0.0, 0.0, 0.0
        for k in range(22000):
            t = k * 1e-3
            H = H0.copy()
            H[1, 3] += 0.1 + (0.3 * np.sin(2 * np.pi * t / 4.0) if t < 20.0 else 0.0)
            ctrl.set_reference(H)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            max_T = max(max_T, tracker.plant_kinetic_energy(q, qd))  # PyBullet's own mass matrix
            max_speed = max(max_speed, float(np.max(np.abs(qd))))
            max_effort = max(max_effort, float(np.max(np.abs(tau) / model.effort_limits)))
            sim.step(tau)
        error = ctrl.telemetry.position_error
    print(
        f"[safety/iiwa] limits {'on' if limits else 'off'}: max kinetic energy {max_T:.4g} J (PyBullet's M), max joint "
        f"speed {max_speed:.3g} rad/s, max |tau|/effort limit {max_effort:.3g}, tank deficit "
        f"{ctrl.tank_deficit.sum():.3g} J, error at rest {1e3 * error:.3g} mm, steps with the damping bound acting "
        f"{tracker.counts['capped']}"
    )
    assert ctrl.tank_deficit.sum() == 0.0
    assert tracker.counts["fault"] == 0
    assert tracker.counts["capped"] > 1000  # the bound is what keeps it sane
    assert error < 0.005
    assert max_effort < 1.0 and max_speed < 3.0  # bounded motion, torques within the URDF's effort limits
    if limits:
        assert max_T <= 1.02 * p.E_max
    case = "on" if limits else "off"
    quote(f"any_arm.iiwa_{case}.energy", f"{max_T:.3g} J")
    quote(f"any_arm.iiwa_{case}.effort", f"{max_effort:.2g}×")
    quote(f"any_arm.iiwa_{case}.error", f"{1e3 * error:.2g} mm")


@pytest.mark.parametrize("scale", ["0.01", "0"])
def test_lwr_with_small_or_no_drive_inertia_runs_clean(tmp_path, scale, quote):
    out = tmp_path / "out"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "seaic",
            "run",
            "comanipulation",
            "--duration",
            "12",
            "--drive-inertia-scale",
            scale,
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    print(f"[safety/LWR drives x{scale}] " + proc.stdout.strip().splitlines()[-1])
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads((out / "summary.json").read_text())["comanipulation"]
    assert s["tank_deficit_J"] == 0.0 and s["tank_balance_error_J"] < 1e-9 and s["faults"] == 0
    assert s["monitor"]["ok"] and s["monitor"]["steps"] == 12000
    assert s["damping_capped_steps"] > 1000  # on links this light the sampled-data bound is what acts
    quote("any_arm.lwr_scaled.steps", f"{s['monitor']['steps']:,}".replace(",", " "))


def test_monitor_flags_a_planted_violation_and_the_cli_check_fails(capsys, quote):
    """A test double sends 60 N·m more on joint 1, in the direction of its motion, from step 1500 (the limits
    are on from t = 1 s): the monitor's power check fires at that step, and the CLI's check exits 1."""
    planted = 1500

    def extra(k, tau, q, qd):
        if k >= planted:
            tau[0] += 60.0 * np.sign(qd[0])
        return tau

    r = ex.run_comanipulation(duration=3.0, torque_filter=extra)
    power = r.summary["monitor"]["power"]
    assert power["count"] > 0 and power["first_step"] == planted
    assert power["first_time"] == pytest.approx(planted * 1e-3)
    assert not r.columns["monitor_violation"][:planted].any() and r.columns["monitor_violation"][planted]
    cli = registry.get("comanipulation")
    assert report(cli.verdict([r]), cli.ok([r])) == 1
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("VIOLATION: comanipulation: the monitor saw") and "step 1500" in line
    clean = ex.run_comanipulation(duration=3.0)
    assert report(cli.verdict([clean]), cli.ok([clean])) == 0
    quote("any_arm.planted.step", str(power["first_step"]))
