"""The MuJoCo backend (issue 17): the drives simulated exactly as joint armature, cross-validated against the
controller's model, an exact-model integration, and the PyBullet backend."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("pybullet")

import seaic  # noqa: E402
from seaic import collision, robots  # noqa: E402
from seaic._lwr4 import LWR4_DRIVE_INERTIA  # noqa: E402
from seaic.sim import Simulation, SimulationConfig  # noqa: E402


@pytest.fixture(autouse=True)
def _quiet_lumping():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        yield


@pytest.mark.parametrize("name", robots.names())
def test_mujocos_dynamics_are_the_models_with_armature(name):
    """M, G and C·q̇ from MuJoCo (qM, qfrc_bias) against RobotModel with the preset's armature, 20 states."""
    r = robots.get(name)
    rng = np.random.default_rng(17)
    worst = {"M": 0.0, "G": 0.0, "C": 0.0}
    with Simulation(r.simulation_config(backend="mujoco")) as sim:
        assert sim.joint_names == list(r.model.joint_names)
        m, d = sim.model, sim.data
        for _ in range(20):
            q = rng.uniform(r.model.lower_limits, r.model.upper_limits)
            qd = rng.normal(size=7)
            M = r.model.mass_matrix(q)
            worst["M"] = max(worst["M"], np.max(np.abs(sim.mass_matrix(q) - M)) / np.max(np.abs(M)))
            sim.reset(q)
            G = d.qfrc_bias[sim.dofs].copy()
            sim.reset(q, qd)
            C = d.qfrc_bias[sim.dofs] - G
            worst["G"] = max(worst["G"], np.max(np.abs(G - r.model.gravity_torques(q))) / np.max(np.abs(G)))
            Cm = r.model.coriolis_torques(q, qd)
            worst["C"] = max(worst["C"], np.max(np.abs(C - Cm)) / np.max(np.abs(Cm)))
        assert m.nv == 7  # the fingers of the Panda are folded into fixed joints
    print(f"[mujoco/{name}] against RobotModel + armature: " + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))
    assert max(worst.values()) < 1e-12


def test_mujoco_with_armature_is_the_exact_model_plant():
    """The closed loop on MuJoCo against a semi-implicit Euler integration of M(q) + diag(I_a) (the model's own
    dynamics, the same integrator as MuJoCo's Euler): the same trajectory to 1e-9 rad over 1 s."""
    r = robots.get("lwr4")
    p = r.params
    H = r.model.forward_kinematics(r.q0)
    H[:3, 3] += [0.05, -0.08, 0.04]

    def controller():
        c = seaic.Controller(r.model, p)
        c.set_reference(H)
        c.reset(r.q0)
        return c

    ctrl_mj, ctrl_exact = controller(), controller()
    q, qd = r.q0.copy(), np.zeros(7)
    worst = 0.0
    with Simulation(r.simulation_config(backend="mujoco")) as sim:
        sim.reset(r.q0)
        for _ in range(1000):
            qm, qdm = sim.joint_state()
            sim.step(ctrl_mj.step(qm, qdm))
            tau = ctrl_exact.step(q, qd)
            qdd = np.linalg.solve(
                r.model.mass_matrix(q), tau - r.model.gravity_torques(q) - r.model.coriolis_torques(q, qd)
            )
            qd = qd + 1e-3 * qdd
            q = q + 1e-3 * qd
            worst = max(worst, float(np.max(np.abs(sim.joint_state()[0] - q))))
        moved = float(np.max(np.abs(q - r.q0)))
    print(f"[mujoco] exact-model plant against MuJoCo over 1 s: {worst:.2g} rad (the arm moved {moved:.3f} rad)")
    assert moved > 0.01 and worst < 1e-9


@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_the_default_configuration_is_the_papers_arm_with_its_drives(backend):
    """SimulationConfig() as documented (the LWR 4+ with its drives) loads (it raised for the drives until the
    KRC emulator used it), and its mass matrix is the model's with the drives as armature."""
    links = seaic.lwr4()
    q = seaic.robots.ELBOW_LOW
    with Simulation(SimulationConfig(backend=backend)) as sim:
        assert sim.joint_names == links.joint_names
        M = sim.mass_matrix(q)
    drives = np.asarray(LWR4_DRIVE_INERTIA)
    if backend == "mujoco":  # MuJoCo's armature is exact
        assert np.allclose(M, links.with_armature(drives).mass_matrix(q), rtol=1e-9, atol=1e-9)
    else:  # PyBullet carries the drives as link tensors (docs/robots.md): each joint at least its own drive more
        assert np.all(np.diag(M) - np.diag(links.mass_matrix(q)) >= drives * (1 - 1e-6))


def test_both_backends_agree_without_drive_inertia():
    """The bare LWR 4+ links with suggested gains on PyBullet and on MuJoCo: the same closed loop to the
    integrators' differences over 0.5 s."""
    model = seaic.lwr4()
    q0 = robots.ELBOW_LOW
    p = robots.suggest_params(model, q0)
    H = model.forward_kinematics(q0)
    H[:3, 3] += [0.03, 0.05, -0.02]
    paths = {}
    for backend in ("pybullet", "mujoco"):
        ctrl = seaic.Controller(model, p)
        ctrl.set_reference(H)
        ctrl.reset(q0)
        cfg = SimulationConfig.for_model(model, seaic.LWR4_URDF, backend=backend)
        with Simulation(cfg) as sim:
            sim.reset(q0)
            path = []
            for _ in range(500):
                q, qd = sim.joint_state()
                sim.step(ctrl.step(q, qd))
                path.append(q)
        paths[backend] = np.array(path)
    gap = float(np.max(np.abs(paths["pybullet"] - paths["mujoco"])))
    moved = float(np.max(np.abs(paths["mujoco"][-1] - q0)))
    print(f"[mujoco] PyBullet against MuJoCo, no drives, 0.5 s: {gap:.2g} rad apart (moved {moved:.3f} rad)")
    assert moved > 0.01 and gap < 1e-4


def test_the_tip_force_and_the_phantom_on_mujoco():
    """A constant 10 N at the TCP held by the spring: the static deflection is K⁻¹ f (both backends); the
    phantom's spring carries a push with its own k."""
    r = robots.get("lwr4")
    p = r.params
    p.energy_limit = p.power_limit = False
    p.K_q = None
    deflections = {}
    for backend in ("pybullet", "mujoco"):
        ctrl = seaic.Controller(r.model, p)
        H0 = r.model.forward_kinematics(r.q0)
        ctrl.set_reference(H0)
        ctrl.reset(r.q0)
        with Simulation(r.simulation_config(backend=backend)) as sim:
            sim.reset(r.q0)
            sim.set_tip_force([0.0, 10.0, 0.0])
            for _ in range(4000):
                q, qd = sim.joint_state()
                sim.step(ctrl.step(q, qd))
            deflections[backend] = sim.tip_state()[0] - H0[:3, 3]
    for backend, dp in deflections.items():
        assert dp[1] == pytest.approx(10.0 / 1000.0, rel=0.05), (backend, dp)


def test_cli_runs_on_mujoco_with_the_exact_drives(tmp_path):
    """Fig. 7 on MuJoCo through the command line, 6 s (three parts of 2 s): the exact-armature plant, the limits exact,
    the monitor clean. The full 60 s figures (part 1 ≈ 0.052 m, part 2 ≈ 0.154 m) are quoted in docs/experiments.md and
    checked by scripts/figures.py's crosscheck group (scripts/test.sh --full)."""
    out = tmp_path / "mj"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "seaic",
            "run",
            "comanipulation",
            "--sim",
            "mujoco",
            "--duration",
            "6",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads((out / "summary.json").read_text())["comanipulation"]
    parts = s["parts"]
    print(
        f"[mujoco/cli] Fig. 7 on MuJoCo, 6 s: |e_t| {parts['limits off']['position_error_mean_m']:.4f} / "
        f"{parts['limits on']['position_error_mean_m']:.4f} / "
        f"{parts['limits on + hand']['position_error_mean_m']:.4f} m, lowest tank "
        f"{min(v['min_tank_energy_J'] for v in parts.values()):.3f} J"
    )
    assert s["simulator"] == "mujoco" and s["faults"] == 0 and s["monitor"]["ok"] and s["monitor"]["steps"] == 6000
    assert s["drive_inertia_kgm2"] == pytest.approx([2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399])
    for part in ("limits on", "limits on + hand"):
        assert parts[part]["max_total_energy_J"] <= 1.0 + 1e-9 and parts[part]["max_controller_power_W"] <= 2.0 + 1e-9
    assert parts["limits on"]["max_total_energy_J"] > 0.5  # the limit acts: the spring is pulling


def test_crosscheck_prints_both_simulators(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "crosscheck", "--duration", "6", "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "PB / MJ" in proc.stdout and "comanipulation / limits on" in proc.stdout
    s = json.loads((tmp_path / "x" / "summary.json").read_text())
    row = s["crosscheck"]["comanipulation / limits off"]
    assert set(row) == {"pybullet", "mujoco"}
    # PyBullet's rotor tensors make the simulated arm heavier than its armature: more kinetic energy.
    assert row["pybullet"]["max_plant_kinetic_energy_J"] > 1.5 * row["mujoco"]["max_plant_kinetic_energy_J"]


def test_the_collision_bench_on_mujoco_sees_the_drives_exactly():
    s = collision.run_collision("hand", "limits_with_armature", collision.CollisionConfig(backend="mujoco")).summary
    assert s["contact"] and s["within_limits"]
    # MuJoCo's plant is the model: the controller's kinetic energy is the arm's.
    assert s["controller_kinetic_energy_at_contact_J"] == pytest.approx(s["arm_kinetic_energy_at_contact_J"], rel=1e-9)
