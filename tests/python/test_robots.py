"""Any robot (issue 11): the presets, the generic PyBullet harness, posture control and payload, the CLI's
--robot and --urdf. Every closed-loop check reads the simulated plant's state."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pybullet_data = pytest.importorskip("pybullet_data")

from invariant_checks import InvariantTracker  # noqa: E402

import seaic  # noqa: E402
from seaic import robots  # noqa: E402
from seaic.sim import Simulation, SimulationConfig  # noqa: E402

DATA = pathlib.Path(pybullet_data.getDataPath())
PANDA_READY = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


@pytest.fixture(autouse=True)
def _quiet_lumping():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        yield


def test_presets_are_complete_and_consistent():
    assert robots.names() == ["lwr4", "iiwa14", "panda"]
    for name in robots.names():
        r = robots.get(name)
        assert r.name == name and r.dof == 7 and pathlib.Path(r.urdf_path).is_file()
        assert r.urdf_path.startswith(str(pathlib.Path(seaic.__file__).parent))  # shipped in the package
        root = ET.parse(r.urdf_path).getroot()
        efforts = {
            j.get("name"): float(j.find("limit").get("effort"))
            for j in root.iter("joint")
            if j.find("limit") is not None
        }
        assert list(r.torque_limits) == [efforts[n] for n in r.model.joint_names]
        assert np.array_equal(r.model.armature, r.armature)
        p = r.params
        p.validate(r.dof)
        assert p.energy_limit and p.power_limit and p.E_max == 1.0 and p.P_max == 2.0
        assert np.all(np.linalg.eigvalsh(np.asarray(p.K_q)) > 0)  # a posture spring
        assert np.all(r.model.lower_limits <= r.q0) and np.all(r.q0 <= r.model.upper_limits)
        assert np.linalg.svd(r.model.jacobian(r.q0), compute_uv=False)[-1] > 0.1  # well-conditioned start
        p.E_max = 5.0
        assert r.params.E_max == 1.0  # params is a fresh copy
    assert robots.get("panda").model.locked_joints == [("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)]
    assert list(robots.get("iiwa14").armature) == [3.382, 3.382, 3.382, 3.382, 1.321, 1.162, 1.162]
    with pytest.raises(ValueError, match="unknown robot 'ur5': the presets are lwr4, iiwa14, panda"):
        robots.get("ur5")


def test_suggested_damping_follows_each_joints_inertia():
    """B_ii = 2 sqrt(K_j,ii M_ii): a light wrist gets a fraction of the proximal joints' damping, and every
    joint's sampled-data ratio b h / m stays far below the 1 ms loop's limit of 2."""
    for name in ("panda", "iiwa14"):
        r = robots.get(name)
        M = r.model.mass_matrix(r.q0)
        b = np.diag(r.params.B)
        J = r.model.jacobian(r.q0)
        Kj = np.diag(J.T @ np.diag([1000.0] * 3 + [100.0] * 3) @ J)
        assert b == pytest.approx(2 * np.sqrt(Kj * np.diag(M)), rel=1e-12)
        assert np.max(b * 1e-3 / np.diag(M)) < 0.5, (name, b * 1e-3 / np.diag(M))
    panda = np.diag(robots.get("panda").params.B)
    assert panda[6] < 0.1 * panda[1]


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
def test_the_harness_simulates_the_models_arm(name):
    """Our URDFs in PyBullet, joints found by the harness itself (chain order, fingers held, massless frames
    weighing nothing): PyBullet's M and G equal the model's to 1e-9 relative at 20 configurations."""
    r = robots.get(name)
    rng = np.random.default_rng(11)
    cfg = SimulationConfig(urdf_path=r.urdf_path, tip_link=r.tip_link, base_link=r.base_link)
    with Simulation(cfg) as sim:
        assert sim.joint_names == list(r.model.joint_names)
        assert sorted(
            sim.pb.getJointInfo(sim.body, i, physicsClientId=sim.client)[1].decode() for i in sim.held
        ) == sorted(n for n, _ in r.model.locked_joints)
        worst_M = worst_G = 0.0
        for _ in range(20):
            q = rng.uniform(r.model.lower_limits, r.model.upper_limits)
            links = r.model.with_armature(np.zeros(7))
            M = links.mass_matrix(q)
            worst_M = max(worst_M, np.max(np.abs(sim.mass_matrix(q) - M)) / np.max(np.abs(M)))
            sim.reset(q)
            movable = sorted(sim.joints + list(sim.held))  # PyBullet's order: every movable joint
            positions = [sim.pb.getJointState(sim.body, i, physicsClientId=sim.client)[0] for i in movable]
            zeros = [0.0] * len(movable)
            G_all = np.array(
                sim.pb.calculateInverseDynamics(sim.body, positions, zeros, zeros, physicsClientId=sim.client)
            )
            G_bullet = G_all[[movable.index(j) for j in sim.joints]]
            G = links.gravity_torques(q)
            worst_G = max(worst_G, np.max(np.abs(G_bullet - G)) / np.max(np.abs(G)))
    print(f"[robots/{name}] the harness's PyBullet arm against the model: M {worst_M:.2g}, G {worst_G:.2g} relative")
    assert worst_M < 1e-9 and worst_G < 1e-9


def test_drive_inertia_goes_to_the_joint_of_that_name_and_meshes_still_load(tmp_path):
    """pybullet_data's iiwa (meshes at relative paths) with a rotor on joint 6 only, given by name: the copy
    finds its meshes, and only M's entries that joint 6 moves change."""
    urdf = DATA / "kuka_iiwa" / "model.urdf"
    model = seaic.RobotModel.from_urdf_file(urdf, "lbr_iiwa_link_0", "lbr_iiwa_link_7")
    q = np.array([0.3, 0.5, -0.2, -1.2, 0.4, 0.8, 0.1])
    drives = {"lbr_iiwa_joint_6": 0.5}
    with Simulation(urdf_path=str(urdf), tip_link="lbr_iiwa_link_7", drive_inertia=drives) as sim:
        extra = sim.mass_matrix(q) - model.mass_matrix(q)
        shapes = sim.pb.getVisualShapeData(sim.body, physicsClientId=sim.client)
        meshes = [s[4].decode() for s in shapes if s[4]]
    assert extra[5, 5] == pytest.approx(0.5, abs=1e-9)  # I_a about joint 6's own axis
    assert np.max(np.abs(extra[6, :])) < 1e-9  # joint 7 moves link 7 only: it does not see link 6's rotor
    assert np.linalg.eigvalsh(extra).min() > -1e-9 and np.max(np.abs(extra[:5, :5])) > 1e-3  # I_a/2 across
    assert meshes and all(pathlib.Path(m).is_absolute() and pathlib.Path(m).exists() for m in meshes), meshes
    with pytest.raises(ValueError, match=r"\['lbr_iiwa_joint_9'\] are not movable joints"):
        Simulation(urdf_path=str(urdf), tip_link="lbr_iiwa_link_7", drive_inertia={"lbr_iiwa_joint_9": 1.0})
    with pytest.raises(ValueError, match="tip_link 'nope' is not a link"):
        Simulation(urdf_path=str(urdf), tip_link="nope")
    with pytest.raises(ValueError, match="tip_link: required"):
        Simulation(urdf_path=str(urdf))


def test_chain_order_not_document_order(tmp_path):
    """A URDF listing its joints tip first: the harness controls them in chain order, as the model does."""
    root = ET.parse(seaic.LWR4_URDF).getroot()
    joints = root.findall("joint")
    for j in joints:
        root.remove(j)
    for j in reversed(joints):
        root.append(j)
    path = tmp_path / "reversed.urdf"
    ET.ElementTree(root).write(path)
    model = seaic.RobotModel.from_urdf_file(path, "lwr_base_link", "lwr_7_link")
    with Simulation(urdf_path=str(path), tip_link="lwr_7_link") as sim:
        assert sim.joint_names == list(model.joint_names) == list(seaic.lwr4().joint_names)
        q = robots.ELBOW_LOW
        assert np.max(np.abs(sim.mass_matrix(q) - model.mass_matrix(q))) < 1e-12


def test_the_tool_is_where_the_harness_applies_forces():
    r = robots.get("iiwa14")
    tool = np.eye(4)
    tool[:3, 3] = [0.02, -0.01, 0.12]
    model = r.model.with_tool(tool)
    rng = np.random.default_rng(3)
    with Simulation(SimulationConfig.for_model(model, r.urdf_path, tip_link=r.tip_link)) as sim:
        for _ in range(5):
            q = rng.uniform(-1, 1, 7)
            sim.reset(q)
            p, _ = sim.tip_state()
            assert np.max(np.abs(p - model.forward_kinematics(q)[:3, 3])) < 1e-6


def _sine_and_back(robot, params, periods=5, hold=3.0):
    """The tip's start pose moved by 0.3 sin(2πt/4) m along base y for ``periods`` periods, then held there.
    Returns (joint drift at the end, rad; the tracker; worst E_tot/E_max - 1; worst P_c/P_max - 1)."""
    ctrl = seaic.Controller(robot.model, params)
    H0 = robot.model.forward_kinematics(robot.q0)
    worst_E = worst_P = -np.inf
    with Simulation(robot.simulation_config()) as sim:
        sim.reset(robot.q0)
        ctrl.reset(robot.q0)
        tracker = InvariantTracker(ctrl, robot.model, f"{robot.name} sine")
        for k in range(int((periods * 4.0 + hold) * 1000)):
            t = k * 1e-3
            H = H0.copy()
            if t < periods * 4.0:
                H[1, 3] += 0.3 * np.sin(2 * np.pi * t / 4.0)
            ctrl.set_reference(H)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            tel = ctrl.telemetry
            if params.energy_limit:
                worst_E = max(worst_E, tel.total_energy / params.E_max - 1.0)
            if params.power_limit:
                worst_P = max(worst_P, tel.controller_power / params.P_max - 1.0)
            sim.step(tau)
        q, _ = sim.joint_state()
    return float(np.max(np.abs(q - robot.q0))), tracker, worst_E, worst_P


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
@pytest.mark.parametrize("limits", [False, True])
def test_posture_spring_holds_the_null_space(name, limits):
    """Back at the start reference after 5 sine periods, the joints are within 0.01 rad of where they began
    with the preset's K_q; E_tot ≤ E_max and P_c ≤ P_max to 1e-12 with the posture spring in the budget."""
    robot = robots.get(name)
    p = robot.params
    p.energy_limit = p.power_limit = limits
    drift, tracker, worst_E, worst_P = _sine_and_back(robot, p)
    print(
        f"[robots/{name}] limits {'on' if limits else 'off'}, K_q = preset: joint drift {drift:.4f} rad; "
        f"E_tot/E_max - 1 <= {worst_E:.2g}, P_c/P_max - 1 <= {worst_P:.2g}; energy-limited steps "
        f"{tracker.counts['energy']}"
    )
    assert drift <= 0.01
    if limits:
        assert worst_E <= 1e-12 and worst_P <= 1e-12
        assert tracker.counts["energy"] > 1000  # the budget really was binding, posture energy included


@pytest.mark.parametrize("name", ["panda", "iiwa14"])
def test_without_the_posture_spring_the_null_space_drifts(name):
    """The same run with K_q = 0 and the limits off: the null space is neutral and the arm ends elsewhere."""
    robot = robots.get(name)
    p = robot.params
    p.energy_limit = p.power_limit = False
    p.K_q = np.zeros((7, 7))
    drift, _, _, _ = _sine_and_back(robot, p)
    print(f"[robots/{name}] limits off, K_q = 0: joint drift {drift:.4f} rad")
    assert drift > 0.012


def _hold(robot, params, payload, seconds=10.0, tell_at=None):
    """Holds the start pose with the payload in the simulated arm; the controller is given it at ``tell_at``
    (s; None: from the start, as params say). Returns the sag before and at the end, m."""
    ctrl = seaic.Controller(robot.model, params)
    H0 = robot.model.forward_kinematics(robot.q0)
    sag_before = 0.0
    with Simulation(robot.simulation_config(payload=payload)) as sim:
        sim.reset(robot.q0)
        ctrl.set_reference(H0)
        ctrl.reset(robot.q0)
        tracker = InvariantTracker(ctrl, robot.model, f"{robot.name} payload hold")
        for k in range(int(seconds * 1000)):
            if tell_at is not None and k == int(tell_at * 1000):
                sag_before = H0[2, 3] - sim.tip_state()[0][2]
                told = params.copy()
                told.payload = payload
                ctrl.publish_params(told)  # the real-time path: taken at the next step
                tracker.monitor.set_payload(payload)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            sim.step(tau)
        sag = H0[2, 3] - sim.tip_state()[0][2]
    return sag_before, sag


def test_panda_holds_a_one_kilogram_payload():
    payload = seaic.Payload(mass=1.0, com=[0.0, 0.0, 0.05], inertia=np.diag([1e-3, 1e-3, 1e-3]))
    told = robots.get("panda", payload=payload)
    assert told.params.payload.mass == 1.0 and told.params.energy_limit
    _, sag = _hold(told, told.params, payload)
    untold = robots.get("panda")
    _, sag_untold = _hold(untold, untold.params, payload, seconds=5.0)
    late_before, late = _hold(untold, untold.params, payload, seconds=8.0, tell_at=3.0)
    print(
        f"[robots/panda] 1 kg payload, limits on: sag {1e3 * sag:.3g} mm when told, {1e3 * sag_untold:.3g} mm "
        f"when not, {1e3 * late_before:.3g} -> {1e3 * late:.3g} mm when told at t = 3 s (publish_params)"
    )
    assert abs(sag) < 0.005
    assert sag_untold > 0.005  # the check can fail: untold, the spring carries 9.8 N
    assert late_before > 0.005 and abs(late) < 0.001


def _cli(*args, timeout=600):
    return subprocess.run(
        [sys.executable, "-m", "seaic", "run", *args], capture_output=True, text=True, timeout=timeout
    )


def test_cli_runs_a_preset_and_any_urdf(tmp_path):
    out = tmp_path / "panda"
    proc = _cli("comanipulation", "--robot", "panda", "--duration", "6", "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert {p.name for p in out.iterdir() if not p.name.startswith(".")} == {
        "comanipulation.csv",
        "comanipulation.png",
        "summary.json",
    }
    s = json.loads((out / "summary.json").read_text())["comanipulation"]
    assert s["robot"]["name"] == "panda" and s["robot"]["reference"].endswith("relative to q0's pose")
    assert s["faults"] == 0 and s["monitor"]["ok"] and s["monitor"]["steps"] == 6000
    assert "paper_position_error_mean_m" not in s["parts"]["limits off"]  # the paper's numbers are the LWR's

    out = tmp_path / "urdf"
    urdf = DATA / "franka_panda" / "panda.urdf"
    q0 = ",".join(map(str, PANDA_READY))
    proc = _cli(
        "tanks",
        "--urdf",
        str(urdf),
        "--base",
        "panda_link0",
        "--tip",
        "panda_hand",
        "--q0",
        q0,
        "--duration",
        "6",
        "--out",
        str(out),
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads((out / "summary.json").read_text())["tanks"]
    assert s["robot"]["urdf"] == str(urdf) and s["robot"]["locked_joints"] == {
        "panda_finger_joint1": 0.0,
        "panda_finger_joint2": 0.0,
    }
    assert s["faults"] == 0 and s["monitor"]["ok"] and s["tank_deficit_J"] == 0.0
    print(f"[robots/cli] --robot panda and --urdf panda.urdf: {proc.stdout.strip().splitlines()[-1]}")


@pytest.mark.parametrize(
    "args, message",
    [
        (["--urdf", "x.urdf", "--tip", "t"], "--urdf needs --base LINK and --tip LINK"),
        (["--robot", "panda", "--urdf", "x.urdf", "--base", "b", "--tip", "t"], "--robot and --urdf: give one"),
        (["--base", "b"], "--base, --tip and --q0 go with --urdf"),
        (["--urdf", "nope.urdf", "--base", "b", "--tip", "t"], "--urdf nope.urdf: "),
        (["--urdf", "{panda}", "--base", "panda_link0", "--tip", "panda_hand", "--q0", "0,1"], "q0: expected 7 values"),
        (["--urdf", "{panda}", "--base", "panda_link0", "--tip", "panda_hand", "--q0", "a,b"], "not a list of numbers"),
        (["--urdf", "{xarm}", "--base", "link_base", "--tip", "link6"], "link 'link2'"),
        (["--robot", "ur5"], "invalid choice: 'ur5'"),
    ],
)
def test_cli_refuses_a_bad_arm_in_one_line(tmp_path, args, message):
    paths = {"{panda}": str(DATA / "franka_panda" / "panda.urdf"), "{xarm}": str(DATA / "xarm" / "xarm6_robot.urdf")}
    proc = _cli("tanks", *[paths.get(a, a) for a in args], "--duration", "1", "--out", str(tmp_path / "o"), timeout=120)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())
