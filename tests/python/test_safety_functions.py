"""The safety functions beyond energy and power (issue 26) on simulators nobody here wrote: each scripted scene of
``seaic run safety`` on the three presets (LWR 4+ in PyBullet and MuJoCo, iiwa 14 and Panda in MuJoCo), a joint
barrier and a zone on PyBullet's own iiwa and Panda, the Python API (Zone, the new fields, protective_stop's bad
input), and the CLI's summary.json."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import warnings

import numpy as np
import pytest

import seaic
from seaic import robots, safety
from seaic.sim import Simulation

pytest.importorskip("pybullet")
pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def lwr_pybullet():
    return safety.run_safety(safety.SafetyConfig(robot="lwr4", backend="pybullet"))


def test_every_function_keeps_its_limit_on_the_papers_arm(lwr_pybullet):
    """Issue 26's targets on the LWR 4+ with its drives: no joint past its URDF limit, the TCP at most 5 mm past a
    plane, the TCP speed within 0.25 + 0.005 m/s, a stop from the Fig. 7 peak speed at rest within 50 ms and 20 mm
    and within the bounds reported as it began; no fault and no monitor violation in any scene."""
    out = lwr_pybullet
    assert safety.verdict(out) == []
    f, scenes = out["safety_functions"], out["scenes"]
    assert f["joint_limits"]["worst"] == 0.0 and scenes["joint_limits"]["barrier_steps"] > 100
    assert scenes["joint_limits"]["worst_past_limit_deg"] < 0.0
    assert scenes["zones"]["worst_below_plane_mm"] <= 5.0 and scenes["zones"]["barrier_steps"] > 100
    assert scenes["zones"]["approach_speed_m_per_s"] > 0.3  # the plane is approached fast (the reference at 0.5 m/s)
    assert f["tcp_speed"]["worst"] <= 0.255 and scenes["tcp_speed"]["limited_steps"] > 100
    for stop in scenes["stop"]:
        assert stop["speed_at_stop_m_per_s"] > 0.3
        assert stop["time_to_rest_s"] <= min(0.05, stop["time_bound_s"])
        assert stop["distance_to_rest_m"] <= min(0.02, stop["distance_bound_m"])


def test_the_stop_categories_differ_only_after_rest(lwr_pybullet):
    stops = lwr_pybullet["_runs"]["stops"]
    c2, c1 = (s.columns for s in stops)
    k0 = stops[0].stop_at
    braking = int(np.sum(c2["stopping"]))
    assert braking == int(np.sum(c1["stopping"])) > 0
    np.testing.assert_array_equal(c2["tip_speed"][: k0 + braking], c1["tip_speed"][: k0 + braking])
    # Both then stay at rest: category 2 on its spring, category 1 on gravity compensation alone.
    for c in (c2, c1):
        assert np.max(c["tip_speed"][k0 + braking + 1 :]) < 1e-2


@pytest.mark.parametrize("name", ["lwr4", "iiwa14", "panda"])
def test_each_preset_keeps_its_joints_zones_and_stop_bounds_in_mujoco(name):
    out = safety.run_safety(safety.SafetyConfig(robot=name, backend="mujoco"))
    problems = safety.verdict(out)
    if name == "panda":
        # Franka's 1000 N m/s torque rate limit holds the spring's torque for milliseconds after it is withdrawn:
        # the TCP overshoots the speed limit by a few mm/s (docs/safety.md). Everything else holds.
        assert [p for p in problems if not p.startswith("tcp_speed")] == []
        assert out["safety_functions"]["tcp_speed"]["worst"] <= 0.25 + 0.01
    else:
        assert problems == []
    assert out["safety_functions"]["joint_limits"]["worst"] == 0.0
    assert out["safety_functions"]["zones"]["worst"] <= 5.0
    for stop in out["scenes"]["stop"]:
        assert stop["time_to_rest_s"] is not None and stop["time_to_rest_s"] <= stop["time_bound_s"]
        assert stop["distance_to_rest_m"] <= stop["distance_bound_m"]
        assert stop["faults"] == 0 and stop["monitor_violations"] == 0


@pytest.mark.parametrize(
    "urdf, base, tip, q0",
    [
        ("kuka_iiwa/model.urdf", "lbr_iiwa_link_0", "lbr_iiwa_link_7", [0, 0.6, 0, -1.8, 0, 1.0, 0]),
        ("franka_panda/panda.urdf", "panda_link0", "panda_link8", [0, -0.785, 0, -2.8, 0, 1.571, 0.785]),
    ],
)
def test_a_joint_barrier_and_a_zone_hold_pybullets_own_arms(urdf, base, tip, q0):
    """PyBullet's own iiwa and Panda (not the presets' URDFs): a posture rest and reference 0.2 rad past the limit
    of the joint nearest one, and a plane 0.1 m below the TCP that the reference goes through."""
    import pybullet_data

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = robots.from_urdf(os.path.join(pybullet_data.getDataPath(), urdf), base, tip, q0=np.array(q0, float))
    p, m = robot.params, robot.model
    lower, upper = np.asarray(m.lower_limits), np.asarray(m.upper_limits)
    q0 = np.asarray(robot.q0)
    j = int(np.argmin(np.minimum(upper - q0, q0 - lower)))
    target = q0.copy()
    target[j] = (upper[j] + 0.2) if upper[j] - q0[j] < q0[j] - lower[j] else (lower[j] - 0.2)
    p.joint_limit_margin = max(0.1, 1.25 * safety.least_joint_margin(p))
    p.q_rest, p.K_q = target, 5.0 * np.eye(m.dof)
    H0 = np.asarray(m.forward_kinematics(q0))
    plane = H0[2, 3] - 0.1
    p.zones = [seaic.Zone.half_space([0, 0, 1.0], [0, 0, plane], margin=0.05)]
    c = seaic.Controller(m, p)
    worst, below, joints, zone = -np.inf, -np.inf, 0, 0
    H_target = np.asarray(m.forward_kinematics(target))
    with Simulation(robot.simulation_config(backend="pybullet")) as sim:
        sim.reset(q0)
        c.set_reference(H_target)
        c.reset(q0)
        for k in range(6000):
            H = H_target.copy()
            if k >= 3000:  # then down through the plane
                H = H0.copy()
                H[2, 3] -= min(0.5 * (k - 3000) * 1e-3, 0.3)
            c.set_reference(H)
            q, qd = sim.joint_state()
            tau = np.array(c.step(q, qd))
            t = c.telemetry
            assert not t.status.fault
            assert t.total_energy <= p.E_max * (1 + 1e-9)
            worst = max(worst, float(np.max(np.maximum(q - upper, lower - q))))
            below = max(below, plane - float(np.asarray(t.tip_pose)[2, 3]))
            joints += t.status.joint_limit_active
            zone += t.status.zone_active
            sim.step(tau)
    assert joints > 100 and zone > 100, (joints, zone)
    assert worst < 0.0, f"a joint went {worst} rad past its limit"
    assert below <= 0.005, f"the TCP went {below} m below the plane"


def test_zones_and_the_new_fields_from_python():
    z = seaic.Zone.half_space([0, 0, 2.0], [0, 0, 0.3], margin=0.04, points=[[0, 0, 0.1]])
    assert z.shape == seaic.Zone.Shape.half_space and z.margin == 0.04 and len(z.points) == 1
    b = seaic.Zone.box([-1, -1, 0], [1, 1, 1])
    assert b.shape == seaic.Zone.Shape.box and np.allclose(b.upper, [1, 1, 1])
    again = pickle.loads(pickle.dumps(z))
    assert np.allclose(again.points[0], [0, 0, 0.1]) and again.margin == 0.04
    with pytest.raises(seaic.InvalidParameter, match="zone.normal"):
        seaic.Zone.half_space([0, 0, 0], [0, 0, 0])
    with pytest.raises(seaic.InvalidParameter, match="zone.box"):
        seaic.Zone.box([0, 0, 0], [1, 1, 0.05])
    p = seaic.ControllerParams.paper(7)
    p.zones = [z, b]
    p.tcp_speed_limit = 0.25
    p.joint_limit_margin = 0.1
    assert len(p.zones) == 2 and p.tcp_speed_limit == 0.25
    copy = pickle.loads(pickle.dumps(p))
    assert len(copy.zones) == 2 and copy.joint_limit_margin == 0.1
    with pytest.raises(TypeError, match="zones"):
        p.zones = [1, 2]
    p.joint_limit_margin = 0.05
    p.torque_limit = [176, 176, 100, 100, 100, 38, 38]
    model = seaic.lwr4()
    with pytest.raises(seaic.InvalidParameter, match="joint_limit_margin.*joint 5"):
        p.validate(model)
    with pytest.raises(seaic.InvalidParameter, match="joint_limit_margin"):
        seaic.Controller(model, p)
    p.joint_limit_margin = 0.1
    c = seaic.Controller(model, p)
    with pytest.raises(seaic.InvalidParameter, match="category"):
        c.protective_stop(3)
    with pytest.raises(TypeError):
        c.protective_stop(True)
    q = np.array([0, 0.5, 0, -1.2, 0, 0.8, 0.0])
    c.set_reference(np.asarray(model.forward_kinematics(q)))
    c.reset(q)
    c.step(q, np.zeros(7))
    d = c.telemetry_dict()
    for key in (
        "barrier_energy",
        "speed_scale",
        "stop_time_bound",
        "stop_distance_bound",
        "joint_limit_active",
        "zone_active",
        "speed_limit_active",
        "stopping",
        "protective_stop",
    ):
        assert key in d
    assert np.isfinite(d["stop_time_bound"]) and d["stop_time_bound"] > 0
    c.protective_stop(1)
    c.step(q, np.zeros(7))
    assert c.telemetry.status.protective_stop
    c.resume()
    c.step(q, np.zeros(7))
    assert not c.telemetry.status.protective_stop


def test_seaic_run_safety_writes_its_summary(tmp_path):
    out = tmp_path / "safety"
    proc = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "safety", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = json.load(open(out / "summary.json"))
    functions = summary["safety_functions"]
    assert set(functions) == {"joint_limits", "zones", "tcp_speed", "stop_time", "stop_distance"}
    for f in functions.values():
        assert set(f) == {"limit", "worst", "unit", "episodes"} and f["worst"] <= f["limit"] and f["episodes"] >= 1
    assert (out / "safety.png").stat().st_size > 10_000
    assert "every function within its limit" in proc.stdout


def _pybullet_arm(urdf: str, base: str, tip: str, q0):
    import pybullet_data

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return robots.from_urdf(
            os.path.join(pybullet_data.getDataPath(), urdf),
            base,
            tip,
            q0=np.array(q0, float),
            repair_inertia=urdf.startswith("xarm"),  # two of its links' tensors are not physical
        )


def _link_indices(sim) -> dict[str, int]:
    pb = sim.pb
    n = pb.getNumJoints(sim.body, physicsClientId=sim.client)
    return {pb.getJointInfo(sim.body, i, physicsClientId=sim.client)[12].decode(): i for i in range(n)}


@pytest.mark.parametrize(
    "urdf, base, tip, q0",
    [
        ("franka_panda/panda.urdf", "panda_link0", "panda_link8", [0, -0.785, 0, -2.8, 0, 1.571, 0.785]),
        ("kuka_iiwa/model.urdf", "lbr_iiwa_link_0", "lbr_iiwa_link_7", [0, 0.6, 0, -1.8, 0, 1.0, 0]),
        ("xarm/xarm6_robot.urdf", "link_base", "link6", [0, -0.3, -0.6, 0, 0.9, 0]),
    ],
)
def test_every_link_frame_and_its_point_jacobian_is_pybullets(urdf, base, tip, q0):
    """What a zone on a link frame stands on, against PyBullet's own kinematics: each name frame_names() lists (the
    chain's links and, on the Panda, the hand, the fingers and the massless grasp target lumped into link8) at the
    pose getLinkState gives its URDF frame, and link_point_jacobian at a point off that frame as calculateJacobian
    gives it (PyBullet's Jacobian spans every movable joint, the locked fingers' included)."""
    import pybullet as pb

    robot = _pybullet_arm(urdf, base, tip, q0)
    m = robot.model
    rng = np.random.default_rng(3)
    lower, upper = np.asarray(m.lower_limits), np.asarray(m.upper_limits)
    client = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(robot.urdf_path, useFixedBase=True, physicsClientId=client)
        info = [
            pb.getJointInfo(body, i, physicsClientId=client)
            for i in range(pb.getNumJoints(body, physicsClientId=client))
        ]
        links = {j[12].decode(): j[0] for j in info}
        joint = {j[1].decode(): j[0] for j in info}
        movable = [j[0] for j in info if j[2] in (pb.JOINT_REVOLUTE, pb.JOINT_PRISMATIC)]
        arm = [movable.index(joint[name]) for name in m.joint_names]
        for name, value in m.locked_joints:
            pb.resetJointState(body, joint[name], value, physicsClientId=client)
        names = m.frame_names()
        assert names[: len(names) - len(m.lumped_links)] == [n for n in names if n not in m.lumped_links]
        for _ in range(5):
            q = rng.uniform(np.maximum(lower, -3), np.minimum(upper, 3))
            for name, value in zip(m.joint_names, q):
                pb.resetJointState(body, joint[name], float(value), physicsClientId=client)
            positions = [pb.getJointState(body, i, physicsClientId=client)[0] for i in movable]
            for name in names:
                s = pb.getLinkState(body, links[name], computeForwardKinematics=1, physicsClientId=client)
                H = np.asarray(m.link_pose(q, name))
                np.testing.assert_allclose(H[:3, 3], s[4], atol=1e-6, err_msg=name)
                R = np.array(pb.getMatrixFromQuaternion(s[5])).reshape(3, 3)
                np.testing.assert_allclose(H[:3, :3], R, atol=1e-6, err_msg=name)
                offset = np.array([0.02, -0.01, 0.03])
                x = H[:3, 3] + H[:3, :3] @ offset
                R_com = np.array(pb.getMatrixFromQuaternion(s[1])).reshape(3, 3)
                # PyBullet's local position: from the URDF link frame's origin, in the inertial frame's axes (what its
                # docs call "around its centre of mass"; bullet3 issue #4668 found it by the same comparison).
                local = R_com.T @ (x - np.asarray(s[4]))
                zeros = [0.0] * len(movable)
                J_lin, _ = pb.calculateJacobian(
                    body, links[name], local.tolist(), positions, zeros, zeros, physicsClientId=client
                )
                J = np.asarray(m.link_point_jacobian(q, name, offset))
                np.testing.assert_allclose(J, np.asarray(J_lin)[:, arm], atol=1e-6, err_msg=name)
    finally:
        pb.disconnect(client)
    with pytest.raises(seaic.InvalidParameter, match=f"'{base}' is the base link"):
        m.link_pose(np.asarray(robot.q0), base)
    with pytest.raises(seaic.InvalidParameter, match="'no_such_link'.*links: "):
        m.link_point_jacobian(np.asarray(robot.q0), "no_such_link")


def test_a_zone_on_the_pandas_grasp_target_keeps_the_fingers_above_the_table():
    """PyBullet's own Panda with its hand lumped into link8 (the TCP at the flange): the reference goes down through
    a table 0.2 m below the flange at 0.5 m/s. A zone on the TCP alone stops the flange and lets the fingers and the
    massless grasp target, 5-10 cm further down, into the table; listing them in the zone's frames keeps every one
    of them above it (PyBullet's link frames, not the model's, are what is measured)."""
    robot = _pybullet_arm(
        "franka_panda/panda.urdf", "panda_link0", "panda_link8", [0, -0.785, 0, -2.8, 0, 1.571, 0.785]
    )
    m, q0 = robot.model, np.asarray(robot.q0)
    H0 = np.asarray(m.forward_kinematics(q0))
    table = H0[2, 3] - 0.2
    held = ["panda_leftfinger", "panda_rightfinger", "panda_grasptarget"]
    lowest = {}
    for frames in ([], held):
        p = robot.params
        p.E_max = 10.0  # as the zones scene of `seaic run safety`: a spring that can drive the hand into the table
        p.zones = [seaic.Zone.half_space([0, 0, 1.0], [0, 0, table], margin=0.05, frames=frames)]
        c = seaic.Controller(m, p)
        below, active = -np.inf, 0
        with Simulation(robot.simulation_config(backend="pybullet")) as sim:
            pb, links = sim.pb, _link_indices(sim)
            sim.reset(q0)
            c.reset(q0)
            for k in range(3000):
                H = H0.copy()
                H[2, 3] -= min(0.5 * k * 1e-3, 0.35)
                c.set_reference(H)
                q, qd = sim.joint_state()
                tau = np.array(c.step(q, qd))
                t = c.telemetry
                assert not t.status.fault, t.status.fault_code
                assert t.total_energy <= p.E_max * (1 + 1e-9)
                for name in held:
                    z = pb.getLinkState(sim.body, links[name], computeForwardKinematics=1, physicsClientId=sim.client)[
                        4
                    ][2]
                    below = max(below, table - z)
                active += t.status.zone_active
                sim.step(tau)
        lowest[bool(frames)] = below
        assert active > 100
    assert lowest[False] > 0.03, f"with the TCP alone held, the hand went only {lowest[False]} m into the table"
    assert lowest[True] <= 0.005, f"a listed frame went {lowest[True]} m below the table"


def test_zone_frames_from_python():
    z = seaic.Zone.box([-1, -1, 0], [1, 1, 1], frames=["lwr_4_link", "lwr_6_link"])
    assert z.frames == ("lwr_4_link", "lwr_6_link") and "2 link frame(s)" in repr(z)
    again = pickle.loads(pickle.dumps(z))
    assert again.frames == z.frames and again.points == ()
    with pytest.raises(seaic.InvalidParameter, match=r"frames.*\['lwr_4_link'\]"):
        seaic.Zone.half_space([0, 0, 1], [0, 0, 0], frames="lwr_4_link")
    with pytest.raises(seaic.InvalidParameter, match="frames: expected a list of link names, got dict"):
        seaic.Zone.half_space([0, 0, 1], [0, 0, 0], frames={"lwr_4_link": 1})
    with pytest.raises(seaic.InvalidParameter, match="zone.frames"):
        seaic.Zone.half_space([0, 0, 1], [0, 0, 0], frames=[""])
    model = seaic.lwr4()
    p = seaic.ControllerParams.paper(7)
    p.zones = [
        seaic.Zone.half_space([0, 0, 1], [0, 0, 0]),
        seaic.Zone.half_space([0, 0, 1], [0, 0, 0], frames=["lwr_elbow"]),
    ]
    with pytest.raises(seaic.InvalidParameter, match=r"zones\[1\]\.frames: 'lwr_elbow' is not a link.*lwr_4_link"):
        seaic.Controller(model, p)
    with pytest.raises(seaic.InvalidParameter, match=r"zones\[1\]\.frames"):
        p.validate(model)
    c = seaic.Controller(model, seaic.ControllerParams.paper(7))
    with pytest.raises(seaic.InvalidParameter, match=r"zones\[1\]\.frames: 'lwr_base_link' is the base link"):
        p.zones = [p.zones[0], seaic.Zone.half_space([0, 0, 1], [0, 0, 0], frames=["lwr_base_link"])]
        c.set_params(p)
