"""seaic's kinematics and dynamics against PyBullet's independent implementation (same URDF).

PyBullet's calculate* functions are double precision; they are given Python lists (they crash on
numpy 2 arrays). getLinkState's pose is only good to ~2e-7, so the pose is compared at that level.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_configurations

N_CONFIGS = 60
REL = 1e-9


def _tolist(x):
    return [float(v) for v in x]


def _rel_err(a, b):
    return np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b)))


@pytest.fixture(scope="module")
def configs(model):
    return random_configurations(model, N_CONFIGS, seed=2018)


def test_joint_order_and_limits_match_pybullet(model, bullet):
    pb, client, body = bullet
    assert pb.getNumJoints(body, physicsClientId=client) == model.dof
    for i in range(model.dof):
        info = pb.getJointInfo(body, i, physicsClientId=client)
        assert info[1].decode() == model.joint_names[i]
        assert info[8] == pytest.approx(model.lower_limits[i], abs=1e-12)
        assert info[9] == pytest.approx(model.upper_limits[i], abs=1e-12)
        assert info[10] == pytest.approx(model.effort_limits[i], abs=1e-12)
        assert info[11] == pytest.approx(model.velocity_limits[i], abs=1e-12)


def test_tip_pose_matches_pybullet(model, bullet, configs):
    pb, client, body = bullet
    for q in configs:
        for i, qi in enumerate(q):
            pb.resetJointState(body, i, float(qi), 0.0, physicsClientId=client)
        state = pb.getLinkState(body, model.dof - 1, computeForwardKinematics=True, physicsClientId=client)
        pos = np.array(state[4])
        rot = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        H = model.forward_kinematics(q)
        assert np.max(np.abs(H[:3, 3] - pos)) < 1e-6
        assert np.max(np.abs(H[:3, :3] - rot)) < 1e-6


def test_jacobian_matches_pybullet(model, bullet, configs):
    pb, client, body = bullet
    # calculateJacobian's point is measured from the URDF link frame's origin, along the inertial frame's
    # axes (bullet3 issue #4668); the flange's inertial frame has rpy = 0, so the flange origin is [0, 0, 0].
    worst = 0.0
    for q in configs:
        lin, ang = pb.calculateJacobian(
            body, model.dof - 1, [0.0, 0.0, 0.0], _tolist(q), [0.0] * 7, [0.0] * 7, physicsClientId=client
        )
        J_pb = np.vstack([np.array(lin), np.array(ang)])
        J = model.jacobian(q)
        assert J.shape == (6, 7)
        worst = max(worst, _rel_err(J, J_pb))
    assert worst < REL, worst


def test_mass_matrix_matches_pybullet(model, bullet, configs):
    pb, client, body = bullet
    worst = 0.0
    for q in configs:
        M_pb = np.array(pb.calculateMassMatrix(body, _tolist(q), physicsClientId=client))
        M = model.mass_matrix(q)
        worst = max(worst, _rel_err(M, M_pb))
        assert np.allclose(M, M.T, rtol=0, atol=1e-15)
        assert np.linalg.eigvalsh(M).min() > 0
    assert worst < REL, worst


def test_gravity_torques_match_pybullet(model, bullet, configs):
    pb, client, body = bullet
    worst = 0.0
    for q in configs:
        G_pb = np.array(pb.calculateInverseDynamics(body, _tolist(q), [0.0] * 7, [0.0] * 7, physicsClientId=client))
        worst = max(worst, _rel_err(model.gravity_torques(q), G_pb))
    assert worst < REL, worst


def test_coriolis_torques_match_pybullet(model, bullet, configs):
    # Inverse dynamics at zero acceleration gives C(q, qd)qd + G(q).
    pb, client, body = bullet
    rng = np.random.default_rng(4)
    worst = 0.0
    for q in configs:
        qd = rng.uniform(-1.5, 1.5, 7)
        tau_pb = np.array(pb.calculateInverseDynamics(body, _tolist(q), _tolist(qd), [0.0] * 7, physicsClientId=client))
        ours = model.coriolis_torques(q, qd) + model.gravity_torques(q)
        worst = max(worst, _rel_err(ours, tau_pb))
    assert worst < REL, worst
