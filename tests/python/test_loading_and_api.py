"""Robots as users have them (pybullet_data's Panda, xArm6, iiwa), and the API against hostile input: every
bad value raises a clear error naming what was wrong, nothing is silently dropped, nothing crashes."""

from __future__ import annotations

import copy
import os
import pathlib
import pickle
import warnings

import numpy as np
import pytest

import seaic
from seaic.robots import ELBOW_LOW

pybullet_data = pytest.importorskip("pybullet_data")
pb = pytest.importorskip("pybullet")
DATA = pathlib.Path(pybullet_data.getDataPath())


def _bullet(urdf):
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(str(urdf), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    return client, body


def test_panda_to_its_hand_lumps_and_locks_the_fingers_and_matches_pybullet():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = seaic.RobotModel.from_urdf_file(DATA / "franka_panda" / "panda.urdf", "panda_link0", "panda_hand")
    assert model.dof == 7
    assert model.locked_joints == [("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0)]
    assert {"panda_leftfinger", "panda_rightfinger"} <= set(model.lumped_links)
    assert any("lumped into the tip link 'panda_hand'" in str(w.message) for w in caught)
    client, body = _bullet(DATA / "franka_panda" / "panda.urdf")
    try:
        rng = np.random.default_rng(3)
        worst_M = worst_G = 0.0
        for _ in range(20):
            q = rng.uniform(model.lower_limits, model.upper_limits)
            full = list(map(float, q)) + [0.0, 0.0]  # the fingers at their locked positions
            M = np.array(pb.calculateMassMatrix(body, full, physicsClientId=client))[:7, :7]
            G = np.array(pb.calculateInverseDynamics(body, full, [0.0] * 9, [0.0] * 9, physicsClientId=client))[:7]
            worst_M = max(worst_M, np.max(np.abs(model.mass_matrix(q) - M)) / np.max(np.abs(M)))
            worst_G = max(worst_G, np.max(np.abs(model.gravity_torques(q) - G)) / np.max(np.abs(G)))
    finally:
        pb.disconnect(client)
    print(
        f"[loading/panda] fingers locked and lumped into panda_hand: M and G against PyBullet's full robot, "
        f"relative {worst_M:.2g} and {worst_G:.2g} at 20 configurations"
    )
    assert worst_M < 1e-9 and worst_G < 1e-9
    # With the tip at the flange (panda_link8) the hand and the fingers are below it: lumped too, not lost.
    with pytest.warns(UserWarning, match="panda_hand"):
        link8 = seaic.RobotModel.from_urdf_file(DATA / "franka_panda" / "panda.urdf", "panda_link0", "panda_link8")
    assert "panda_hand" in link8.lumped_links
    assert np.allclose(link8.gravity_torques(q), model.gravity_torques(q), rtol=1e-12, atol=1e-12)


def test_xarm6_names_both_bad_links_and_can_be_repaired():
    path = DATA / "xarm" / "xarm6_robot.urdf"
    with pytest.raises(seaic.ModelError) as e:
        seaic.RobotModel.from_urdf_file(path, "link_base", "link6")
    assert "2 problems" in str(e.value) and "link 'link2'" in str(e.value) and "link 'link3'" in str(e.value)
    assert "repair_inertia" in str(e.value)
    m = seaic.RobotModel.from_urdf_file(path, "link_base", "link6", repair_inertia=True)
    assert m.dof == 6 and len(m.repairs) == 2 and "link2" in m.repairs[0] and "link3" in m.repairs[1]


def test_a_massless_tool0_below_the_flange_loads(tmp_path):
    xml = (
        pathlib.Path(seaic.LWR4_URDF)
        .read_text()
        .replace(
            "</robot>",
            '<link name="tool0"/><joint name="flange_tool0" type="fixed"><parent link="lwr_7_link"/>'
            '<child link="tool0"/><origin xyz="0 0 0.05"/></joint></robot>',
        )
    )
    m = seaic.RobotModel.from_urdf_string(xml, "lwr_base_link", "tool0")
    flange = seaic.lwr4()
    q = ELBOW_LOW
    assert m.forward_kinematics(q)[:3, 3] == pytest.approx((flange.forward_kinematics(q) @ [0, 0, 0.05, 1])[:3])
    assert np.allclose(m.mass_matrix(q), flange.mass_matrix(q), atol=1e-14)


def test_paths_and_files():
    m = seaic.RobotModel.from_urdf_file(pathlib.Path(seaic.LWR4_URDF), "lwr_base_link", "lwr_7_link")
    assert m.dof == 7
    with pytest.raises(ValueError, match="NUL"):
        seaic.RobotModel.from_urdf_file(seaic.LWR4_URDF + "\0x", "lwr_base_link", "lwr_7_link")
    with pytest.raises(FileNotFoundError, match="is a directory"):
        seaic.RobotModel.from_urdf_file(os.path.dirname(seaic.LWR4_URDF), "lwr_base_link", "lwr_7_link")
    with pytest.raises(FileNotFoundError):
        seaic.RobotModel.from_urdf_file("/nonexistent.urdf", "a", "b")
    with pytest.raises(TypeError):
        seaic.RobotModel.from_urdf_file(3, "a", "b")
    with pytest.raises(ValueError, match="gravity: expected size 3"):
        seaic.RobotModel.from_urdf_file(seaic.LWR4_URDF, "lwr_base_link", "lwr_7_link", [0, 0])


def test_models_and_params_pickle_and_copy():
    m = seaic.lwr4().with_armature(np.arange(1.0, 8.0))
    for clone in (pickle.loads(pickle.dumps(m)), copy.deepcopy(m), copy.copy(m)):
        assert np.array_equal(clone.mass_matrix(ELBOW_LOW), m.mass_matrix(ELBOW_LOW))
        assert np.array_equal(clone.armature, m.armature)
    p = seaic.ControllerParams.paper(7)
    p.E_max = 3.0
    p.torque_limit = np.full(7, 50.0)
    for clone in (pickle.loads(pickle.dumps(p)), copy.deepcopy(p), p.copy()):
        assert clone.E_max == 3.0 and np.array_equal(clone.torque_limit, p.torque_limit)
        assert np.array_equal(clone.B, p.B)


def test_params_never_drop_an_edit_silently():
    p = seaic.ControllerParams.paper(7)
    with pytest.raises(ValueError, match="read-only"):
        p.K_t[0, 0] = 5.0
    with pytest.raises(ValueError, match="read-only"):
        p.B[0, 0] = 1.0
    ctrl = seaic.Controller(seaic.lwr4(), p)
    with pytest.raises(AttributeError):
        ctrl.params.E_max = 5.0  # a read-only snapshot
    snapshot = ctrl.params.copy()
    snapshot.E_max = 5.0
    ctrl.set_params(snapshot)
    assert ctrl.params.E_max == 5.0
    with pytest.raises(TypeError, match="unexpected keyword argument 'validate'"):
        seaic.ControllerParams(validate=3)
    with pytest.raises(TypeError, match="keyword arguments only"):
        seaic.ControllerParams(np.eye(3))
    for dof in (0, -1):
        with pytest.raises(ValueError, match="dof"):
            seaic.ControllerParams.paper(7).validate(dof)
    with pytest.raises(ValueError, match="dof"):
        seaic.ControllerParams(B=np.zeros((0, 0))).validate(0)
    with pytest.raises(ValueError, match="B: expected shape"):
        seaic.ControllerParams(B=np.zeros((0, 0))).validate(7)


@pytest.mark.parametrize(
    "bad, what",
    [
        (np.full(7, 1 + 1j), "complex"),
        (np.ones(7, dtype=bool), "bool"),
        (np.array(["1"] * 7), "<U1"),
        (np.array([None] * 7), "object"),
        (np.array(["2020-01-01"] * 7, dtype="datetime64[D]"), "datetime64"),
        ("1234567", "str"),
        (["a"] * 7, "<U1"),
    ],
)
def test_arrays_of_the_wrong_kind_are_refused_by_name(bad, what):
    model = seaic.lwr4()
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    with pytest.raises(TypeError, match="q: expected an array of real numbers") as e:
        ctrl.step(bad, np.zeros(7))
    assert what in str(e.value)
    with pytest.raises(TypeError, match="q: "):
        model.mass_matrix(bad)
    with pytest.raises(TypeError, match="K_t: "):
        seaic.ControllerParams(K_t=np.full((3, 3), bad.flat[0]) if isinstance(bad, np.ndarray) else bad)


def test_scalars_of_the_wrong_kind_are_refused_by_name():
    p = seaic.ControllerParams.paper(7)
    for field, value in (("E_max", True), ("E_max", "1"), ("E_max", 1j), ("energy_limit", 1), ("tank_max_energy", "x")):
        with pytest.raises(TypeError, match=field):
            setattr(p, field, value)
    p.E_max = np.float64(2.0)
    p.tank_max_energy = 20
    assert p.E_max == 2.0 and p.tank_max_energy == 20.0


def test_the_last_change_wins_whichever_entry_point():
    model = seaic.lwr4()
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    ctrl.set_reference(model.forward_kinematics(ELBOW_LOW))
    ctrl.reset(ELBOW_LOW)
    p5 = ctrl.params.copy()
    p5.E_max = 5.0
    ctrl.publish_params(p5)  # pending until the next step ...
    p7 = ctrl.params.copy()
    p7.E_max = 7.0
    ctrl.set_params(p7)  # ... but this call came later
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.params.E_max == 7.0
    ctrl.publish_params(p5)
    ctrl.set_energy_limit(False)  # later than the publication: kept over it
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.params.E_max == 5.0 and not ctrl.params.energy_limit
    ctrl.set_power_limit(False)
    ctrl.publish_params(p7)  # later than the switch: the whole set wins
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.params.E_max == 7.0 and ctrl.params.power_limit and ctrl.params.energy_limit
    H = model.forward_kinematics(ELBOW_LOW)
    H2 = H.copy()
    H2[0, 3] += 0.01
    ctrl.publish_reference(H2)
    ctrl.set_reference(H)  # later
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert np.array_equal(ctrl.reference, H)


def test_step_results_are_never_changed_while_anything_sees_them():
    # step() reuses a result array only once nothing references it (the bindings' recycled_vector): every
    # array a caller, a view or a second controller still holds keeps its values; a dropped one may come back.
    model = seaic.lwr4()
    H = model.forward_kinematics(ELBOW_LOW)
    H[1, 3] += 0.05
    ctrls = [seaic.Controller(model, seaic.ControllerParams.paper(7)) for _ in range(2)]
    for c in ctrls:
        c.set_reference(H)
        c.reset(ELBOW_LOW)
    rng = np.random.default_rng(3)
    kept, views = [], []
    for k in range(40):
        q = ELBOW_LOW + rng.normal(0, 0.02, 7)
        c = ctrls[k % 2]
        tau = c.step(q, np.zeros(7))
        assert np.array_equal(tau, c.telemetry.torque) and tau.flags.writeable and tau.flags.owndata
        if k % 5 == 0:
            kept.append((tau, tau.copy()))
        elif k % 5 == 1:
            views.append((tau[2:5], tau[2:5].copy()))
        elif k % 5 == 2:
            tau.flags.writeable = False  # a read-only result is not written into either
            kept.append((tau, tau.copy()))
        del tau
        for a, b in kept + views:
            assert np.array_equal(a, b)
    a = ctrls[0].step(ELBOW_LOW, np.zeros(7))
    b = ctrls[0].step(ELBOW_LOW + 0.01, np.zeros(7))  # `a` still held: a different array
    assert a is not b and not np.array_equal(a, b)
    assert np.array_equal(b, ctrls[0].telemetry.torque)


def test_references_are_checked_where_they_are_given():
    model = seaic.lwr4()
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    H = model.forward_kinematics(ELBOW_LOW)
    bad = H.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="H_v0"):
        ctrl.publish_reference(bad)
    skew = H.copy()
    skew[:3, :3] *= 1.1
    with pytest.raises(ValueError, match="rigid"):
        ctrl.publish_reference(skew)
    far = H.copy()
    far[0, 3] = 1e308
    assert not ctrl.set_reference(far)
    assert seaic.Controller.check_reference(far) == seaic.Fault.invalid_reference
    assert ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert not ctrl.telemetry.status.fault  # nothing bad was published


def test_model_calls_raise_on_results_that_are_not_finite():
    model = seaic.lwr4()
    with pytest.raises(ValueError, match="qd"):
        model.coriolis_torques(ELBOW_LOW, np.full(7, 1e200))
    with pytest.raises(ValueError, match="q"):
        model.gravity_torques(np.full(7, np.inf))


def test_fault_steps_leave_no_stale_telemetry():
    model = seaic.lwr4()
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    H = model.forward_kinematics(ELBOW_LOW)
    H[1, 3] += 0.05
    ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.telemetry.position_error == pytest.approx(0.05)
    q = ELBOW_LOW.copy()
    q[2] = np.nan
    ctrl.step(q, np.zeros(7))
    t = ctrl.telemetry
    assert t.status.fault and np.all(np.isnan(t.tip_pose)) and np.isnan(t.position_error) and np.isnan(t.kinetic_energy)
    assert t.total_energy != t.total_energy and t.potential_energy == 0.0
    ctrl.reset(ELBOW_LOW)
    bad = H.copy()
    bad[2, 2] = 3.0
    ctrl.set_reference(bad)
    q2 = ELBOW_LOW + 0.01
    ctrl.step(q2, np.zeros(7))
    t = ctrl.telemetry
    assert t.status.fault_code == seaic.Fault.invalid_reference
    assert np.allclose(t.tip_pose, model.forward_kinematics(q2)) and np.isnan(t.position_error)
