"""ISO/TS 15066 (issue 12): the body-region table, derived energies and limits, the reflected mass against
PyBullet's own M and J, and the step's collision telemetry."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import seaic
from seaic import iso15066, robots


def test_table_values_and_derived_energies():
    names = iso15066.body_regions()
    assert len(names) == 12 and names[:2] == ["skull", "face"] and "chest" in names and "hand" in names
    assert all(n == n.lower() and " " not in n for n in names)
    chest, hand = iso15066.region("chest"), iso15066.region("hand")
    assert (chest.p_qs, chest.F_qs, chest.k, chest.m_H) == (120.0, 140.0, 25.0, 40.0)
    assert (hand.p_qs, hand.F_qs, hand.k, hand.m_H) == (200.0, 140.0, 75.0, 0.6)
    assert iso15066.transferred_energy_limit("chest") == pytest.approx(1.568, abs=1e-12)  # 280² / (2 · 25 000)
    assert iso15066.transferred_energy_limit(hand, "quasi_static") == pytest.approx(140**2 / 150_000, rel=1e-15)
    assert iso15066.permissible_force("face") == 65.0  # transient contact with the face is not permitted
    mu = 1 / (1 / 40 + 1 / 12.0)
    assert iso15066.max_relative_speed("chest", 12.0) == pytest.approx(280 / np.sqrt(mu * 25_000), rel=1e-14)
    with pytest.raises(seaic.InvalidParameter, match="unknown body region 'elbow'.*upper_arm"):
        iso15066.region("elbow")
    with pytest.raises(seaic.InvalidParameter, match="contact: 'sliding'"):
        iso15066.transferred_energy_limit("chest", "sliding")
    assert pickle.loads(pickle.dumps(chest)) == chest and hash(chest) == hash(iso15066.region("chest"))
    mine = [iso15066.BodyRegion("palm", p_qs=150, F_qs=120, k=60, m_H=0.7)]
    assert iso15066.body_regions(mine) == ["palm"] and iso15066.region("palm", mine).k == 60
    with pytest.raises(seaic.InvalidParameter, match="k: must be finite and > 0"):
        iso15066.BodyRegion("palm", p_qs=150, F_qs=120, k=-1, m_H=0.7)


def test_limits_for_a_region_and_a_robot():
    lwr = robots.get("lwr4")
    m_R = iso15066.robot_effective_mass(lwr.model, lwr.q0)
    J_v = lwr.model.jacobian(lwr.q0)[:3]
    lam = np.linalg.inv(J_v @ np.linalg.inv(lwr.model.mass_matrix(lwr.q0)) @ J_v.T)
    assert m_R == pytest.approx(np.linalg.eigvalsh(lam)[-1], rel=1e-9)  # the largest reflected mass
    limits = iso15066.limits_for("chest", lwr, K_t=1000 * np.eye(3))
    assert limits.robot_effective_mass == pytest.approx(m_R)
    assert limits.E_max == pytest.approx(0.5 * 1.568)
    assert (
        limits.clamping_force_bound == pytest.approx(np.sqrt(2 * 1000 * limits.E_max))
        and limits.clamping_force_bound < 140
    )
    assert limits.P_max == pytest.approx(140 * np.sqrt(2 * limits.E_max / m_R))
    assert "body region 'chest'" in str(limits) and "E_max = 0.5 x min(...) = 0.784 J" in limits.report
    by_mass = iso15066.limits_for("chest", 10.0, K_t=1000 * np.eye(3), safety_factor=1.0)
    assert by_mass.E_max == pytest.approx(1.568) and by_mass.robot_effective_mass == 10.0
    with pytest.raises(ValueError, match="give q with a RobotModel"):
        iso15066.limits_for("chest", lwr.model, K_t=1000 * np.eye(3))
    with pytest.raises(seaic.InvalidParameter, match="safety_factor"):
        iso15066.limits_for("chest", 10.0, K_t=1000 * np.eye(3), safety_factor=2.0)


def test_reflected_mass_against_pybullets_mass_matrix_and_jacobian(bullet, model):
    """m_u = 1 / (uᵀ J_v M⁻¹ J_vᵀ u) with M and J_v both from PyBullet (an independent dynamics), 100 configs."""
    pb, client, body = bullet
    rng = np.random.default_rng(12)
    worst = 0.0
    for _ in range(100):
        q = rng.uniform(model.lower_limits, model.upper_limits)
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        qs = [float(v) for v in q]
        M = np.array(pb.calculateMassMatrix(body, qs, physicsClientId=client))
        # calculateJacobian's point is in the link's URDF frame (bullet3 #4668): the tip origin is [0, 0, 0]
        J_v, _ = pb.calculateJacobian(body, 6, [0.0, 0.0, 0.0], qs, [0.0] * 7, [0.0] * 7, physicsClientId=client)
        J_v = np.array(J_v)
        independent = 1.0 / (u @ J_v @ np.linalg.solve(M, J_v.T) @ u)
        worst = max(worst, abs(model.reflected_mass(q, u) - independent) / independent)
    print(f"[iso15066] reflected mass against PyBullet's M and J at 100 configurations: {worst:.2g} relative")
    assert worst < 1e-9


def test_reflected_mass_of_a_point_mass_on_a_rail():
    xml = (
        '<robot name="rail"><link name="base"/><link name="cart"><inertial><mass value="2.5"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>'
        '<joint name="slide" type="prismatic"><parent link="base"/><child link="cart"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="10" velocity="1"/></joint></robot>'
    )
    m = seaic.RobotModel.from_urdf_string(xml, "base", "cart")
    assert m.reflected_mass([0.2], [0, 0, 1]) == pytest.approx(2.5, rel=1e-14)
    assert m.reflected_mass([0.2], [1, 0, 0]) == 0.0
    with pytest.raises(seaic.InvalidParameter, match="u: must be a finite, non-zero direction"):
        m.reflected_mass([0.2], [0, 0, 0])


def test_the_steps_collision_telemetry():
    """Along the tip's velocity: reflected mass as the model function gives it, E_c = ½ μ v², F_c = √(2 k E_c);
    without a region μ = m_u and no force; with the link-only energy the drives are left out."""
    lwr = robots.get("lwr4")
    p = lwr.params
    p.body_region = iso15066.region("chest")
    ctrl = seaic.Controller(lwr.model, p)
    H = lwr.model.forward_kinematics(lwr.q0)
    H[1, 3] += 0.05
    ctrl.set_reference(H)
    ctrl.reset(lwr.q0)
    qd = np.array([0.1, -0.2, 0.15, 0.3, -0.1, 0.2, 0.05])
    ctrl.step(lwr.q0, qd)
    t = ctrl.telemetry
    v = lwr.model.jacobian(lwr.q0)[:3] @ qd
    m_u = lwr.model.reflected_mass(lwr.q0, v)
    mu = 1 / (1 / 40 + 1 / m_u)
    assert t.tip_speed == pytest.approx(np.linalg.norm(v), rel=1e-12)
    assert t.reflected_mass == pytest.approx(m_u, rel=1e-9)
    assert t.collision_energy == pytest.approx(0.5 * mu * t.tip_speed**2, rel=1e-9)
    assert t.collision_force == pytest.approx(np.sqrt(2 * 25_000 * t.collision_energy), rel=1e-12)
    # At rest: along the spring's push; no region: the robot alone and no force.
    p.body_region = None
    alone = seaic.Controller(lwr.model, p)
    alone.set_reference(H)
    alone.reset(lwr.q0)
    alone.step(lwr.q0, np.zeros(7))
    f = alone.telemetry.tip_pose[:3, :3] @ alone.telemetry.spring_wrench[3:]
    assert alone.telemetry.reflected_mass == pytest.approx(lwr.model.reflected_mass(lwr.q0, f), rel=1e-9)
    assert alone.telemetry.collision_energy == 0.0 and alone.telemetry.collision_force == 0.0
    p.kinetic_energy_includes_armature = False
    links = seaic.Controller(lwr.model, p)
    links.set_reference(H)
    links.reset(lwr.q0)
    links.step(lwr.q0, qd)
    bare = lwr.model.with_armature(np.zeros(7)).reflected_mass(lwr.q0, v)
    assert links.telemetry.reflected_mass == pytest.approx(bare, rel=1e-9) and bare < 0.5 * m_u
