"""The controller through the Python bindings: the same API as C++, checked against independent numpy
computations (finite differences of the spring energy, the formulas of the paper as corrected)."""

from __future__ import annotations

import numpy as np
import pytest

import seaic

ELBOW_LOW = seaic.robots.ELBOW_LOW  # parameters.md: tip at the paper's reference


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rotation(axis_angle):
    """Rodrigues' formula, independent of seaic."""
    theta = np.linalg.norm(axis_angle)
    if theta == 0:
        return np.eye(3)
    K = skew(np.asarray(axis_angle) / theta)
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K


def twist_exp(xi):
    """exp of a body twist [w; v] in se(3) (closed form)."""
    w, v = np.asarray(xi[:3]), np.asarray(xi[3:])
    theta = np.linalg.norm(w)
    H = np.eye(4)
    H[:3, :3] = rotation(w)
    if theta < 1e-12:
        H[:3, 3] = v
    else:
        K = skew(w / theta)
        V = np.eye(3) + (1 - np.cos(theta)) / theta * K + (theta - np.sin(theta)) / theta * K @ K
        H[:3, 3] = V @ v
    return H


def random_spd(rng, scale):
    A = rng.normal(size=(3, 3))
    return scale * (A @ A.T + 0.5 * np.eye(3))


def test_spring_wrench_is_minus_energy_gradient():
    rng = np.random.default_rng(3)
    worst = 0.0
    for _ in range(50):
        K_c = rng.normal(size=(3, 3)) * 5
        # K_o's eigenvalues within 0.7-1.3 of each other obey the triangle inequality the spring requires
        A = rng.normal(size=(3, 3))
        K_o = 20 * (np.eye(3) + 0.05 * (A + A.T) / max(1.0, np.abs(A).max()))
        spring = seaic.SpatialSpring(K_o=K_o, K_t=random_spd(rng, 500), K_c=K_c + K_c.T)
        H = twist_exp(rng.normal(size=6) * 0.7)
        W = spring.wrench(H)
        for _ in range(3):
            xi = rng.normal(size=6)
            h = 1e-6
            dV = (spring.energy(H @ twist_exp(h * xi)) - spring.energy(H @ twist_exp(-h * xi))) / (2 * h)
            worst = max(worst, abs(W @ xi + dV) / max(1.0, abs(dV)))
    assert worst < 1e-6
    assert spring.energy(np.eye(4)) == 0.0


def test_spring_rejects_bad_stiffness():
    with pytest.raises(ValueError, match="K_t: expected shape \\(3, 3\\)"):
        seaic.SpatialSpring(K_o=np.eye(3), K_t=np.eye(2), K_c=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="K_c: must be symmetric"):
        seaic.SpatialSpring(K_o=np.eye(3), K_t=np.eye(3), K_c=np.triu(np.ones((3, 3))))


def _spring_only():
    return seaic.ControllerParams(
        B=50 * np.eye(7), energy_limit=False, power_limit=False, tanks=False, gravity_compensation=False
    )


def test_torque_is_minus_gradient_of_spring_energy_through_the_arm(model):
    rng = np.random.default_rng(8)
    for _ in range(10):
        params = _spring_only()
        params.K_t = np.diag([800.0, 1200.0, 1000.0])
        params.K_o = np.diag([90.0, 110.0, 100.0])
        K_c = rng.normal(size=(3, 3)) * 10
        params.K_c = (K_c + K_c.T) / 2
        ctrl = seaic.Controller(model, params)
        q = rng.uniform(model.lower_limits, model.upper_limits)
        H_v0 = model.forward_kinematics(q)
        H_v0[:3, 3] += rng.normal(size=3) * 0.1
        H_v0[:3, :3] = rotation(rng.normal(size=3) * 0.4) @ H_v0[:3, :3]
        assert ctrl.set_reference(H_v0)
        ctrl.reset(q)
        tau = ctrl.step(q, np.zeros(7))
        spring = seaic.SpatialSpring(K_o=params.K_o, K_t=params.K_t, K_c=params.K_c)
        inv = np.linalg.inv(H_v0)
        V = lambda qq, spring=spring, inv=inv: spring.energy(inv @ model.forward_kinematics(qq))  # noqa: E731
        grad = np.array([(V(q + 1e-6 * e) - V(q - 1e-6 * e)) / 2e-6 for e in np.eye(7)])
        assert np.linalg.norm(tau + grad) < 1e-6 * max(1.0, np.linalg.norm(grad))


def test_energy_and_damping_scales_follow_the_paper(model):
    params = seaic.ControllerParams.paper(7)
    params.tanks = False
    params.gravity_compensation = False
    ctrl = seaic.Controller(model, params)
    q = ELBOW_LOW
    H = model.forward_kinematics(q)
    spring = seaic.SpatialSpring(K_o=params.K_o, K_t=params.K_t, K_c=params.K_c)
    M = model.mass_matrix(q)
    rng = np.random.default_rng(2)
    seen = set()
    for _ in range(40):
        H_v0 = H.copy()
        H_v0[:3, 3] += rng.normal(size=3) * 0.03
        ctrl.set_reference(H_v0)
        ctrl.reset(q)
        ctrl.step(q, np.zeros(7))
        along = ctrl.telemetry.torque_before_tanks  # the spring torque: moving along it the spring delivers power
        direction = along / np.linalg.norm(along) if rng.random() < 0.5 else rng.normal(size=7)
        qd = direction * rng.choice([0.0, 0.05, 0.1, 0.2, 0.5, 3.0])
        ctrl.step(q, qd)
        t = ctrl.telemetry
        T_k = 0.5 * qd @ M @ qd
        V_pi = spring.energy(np.linalg.inv(H_v0) @ H)
        lam = 1.0 if T_k + V_pi <= params.E_max else float(np.clip((params.E_max - T_k) / V_pi, 0, 1))
        assert t.energy_scale == pytest.approx(lam, abs=1e-12)
        tau_s = t.torque_before_tanks + t.damping_scale * params.B @ qd  # the spring part of what was sent
        P_s, D = tau_s @ qd, qd @ params.B @ qd
        beta = 1.0 if P_s - D <= params.P_max else (P_s - params.P_max) / D
        assert t.damping_scale == pytest.approx(beta, rel=1e-12)
        if lam < 1 and T_k < params.E_max:
            assert t.total_energy == pytest.approx(params.E_max, abs=1e-12)
            seen.add("energy")
        if T_k > params.E_max:
            assert t.energy_scale == 0.0
            seen.add("kinetic")
        if beta > 1:
            assert t.controller_power == pytest.approx(params.P_max, rel=1e-12)
            assert t.status.power_limit_active
            seen.add("power")
        assert t.controller_power <= params.P_max * (1 + 1e-9)
    assert seen == {"energy", "kinetic", "power"}


def test_limits_can_be_switched_between_steps(model):
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    H = model.forward_kinematics(ELBOW_LOW)
    H[1, 3] += 0.1  # 5 J in the spring
    ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.telemetry.status.energy_limit_active and ctrl.telemetry.energy_scale < 1
    ctrl.set_energy_limit(False)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.telemetry.energy_scale == 1.0
    p = ctrl.params.copy()
    p.E_max = 10.0
    p.energy_limit = True
    ctrl.set_params(p)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.telemetry.energy_scale == 1.0 and ctrl.telemetry.total_energy == pytest.approx(5.0, rel=1e-3)


def test_nan_input_faults_without_raising(model):
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    ctrl.set_reference(model.forward_kinematics(ELBOW_LOW))
    ctrl.reset(ELBOW_LOW)
    bad = np.zeros(7)
    bad[2] = np.nan
    tau = ctrl.step(ELBOW_LOW, bad)
    assert np.all(np.isfinite(tau))
    assert ctrl.telemetry.status.fault and ctrl.telemetry.status.fault_code == seaic.Fault.nonfinite_state
    assert tau == pytest.approx(model.gravity_torques(ELBOW_LOW), abs=1e-12)
    assert ctrl.step(ELBOW_LOW, np.zeros(7)) == pytest.approx(model.gravity_torques(ELBOW_LOW), abs=1e-12)
    assert ctrl.telemetry.status.fault  # latched
    H = model.forward_kinematics(ELBOW_LOW)
    H[0, 3] = np.inf
    assert not ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    assert np.all(np.isfinite(ctrl.step(ELBOW_LOW, np.zeros(7))))
    assert ctrl.telemetry.status.fault_code == seaic.Fault.nonfinite_reference


def test_wrong_sizes_raise_value_error(model):
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    with pytest.raises(ValueError, match="qd: expected size 7, got size 6"):
        ctrl.step(np.zeros(7), np.zeros(6))
    with pytest.raises(ValueError, match="H_v0: expected shape \\(4, 4\\)"):
        ctrl.set_reference(np.eye(3))


@pytest.mark.parametrize(
    "field, value",
    [
        ("K_t", -np.eye(3)),
        ("K_t", np.array([[1, 2, 0], [0, 1, 0], [0, 0, 1.0]])),
        ("K_o", np.diag([10.0, 10, 100])),
        ("K_o", np.full((3, 3), np.nan)),
        ("K_c", 500 * np.eye(3)),
        ("K_c", np.triu(np.ones((3, 3)))),
        ("B", np.eye(6)),
        ("B", -np.eye(7)),
        ("E_max", 0.0),
        ("E_max", np.inf),
        ("P_max", -2.0),
        ("P_max", np.nan),
        ("tank_epsilon", 0.0),
        ("tank_epsilon", 13.0),
        ("tank_initial_energy", np.ones(3) * 12),
        ("tank_max_energy", 5.0),
        ("period", 0.0),
    ],
)
def test_every_bad_parameter_is_rejected_by_name(model, field, value):
    params = seaic.ControllerParams.paper(7)
    setattr(params, field, value)
    with pytest.raises(ValueError) as info:
        params.validate(7)
    assert info.value.parameter == field
    with pytest.raises(ValueError, match=field):
        seaic.Controller(model, params)


def test_bad_shapes_are_refused_when_set():
    with pytest.raises(ValueError, match="K_o: expected shape \\(3, 3\\), got shape \\(2, 2\\)"):
        seaic.ControllerParams(K_o=np.eye(2))
    with pytest.raises(TypeError, match="unexpected keyword argument 'Kt'"):
        seaic.ControllerParams(Kt=np.eye(3))


def test_rejected_params_keep_the_old_ones(model):
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    bad = ctrl.params.copy()
    bad.P_max = -1
    with pytest.raises(ValueError, match="P_max"):
        ctrl.set_params(bad)
    assert ctrl.params.P_max == 2.0


def test_tank_initial_energy_per_joint(model):
    params = seaic.ControllerParams.paper(7)
    params.tank_initial_energy = np.arange(1.0, 8.0)
    params.tank_max_energy = 20.0
    ctrl = seaic.Controller(model, params)
    assert ctrl.tank_energy == pytest.approx(np.arange(1.0, 8.0))
    assert seaic.ControllerParams().tank_initial_energy == 12.0
    assert seaic.ControllerParams().tank_max_energy is None


def test_paper_gains_loop_tracks_a_fixed_reference(model):
    """The README loop: paper gains, the drives as armature, exact-model plant; the tip settles on the reference
    and the monitor sees nothing wrong."""
    model = model.with_armature([2.0, 2.0, 2.01, 1.92, 0.776, 0.391, 0.399])
    params = seaic.ControllerParams(B=50 * np.eye(7))
    ctrl = seaic.Controller(model, params)
    monitor = seaic.EnergyMonitor(model, seaic.MonitorConfig.from_params(params))
    q, qd = ELBOW_LOW.copy(), np.zeros(7)
    H = model.forward_kinematics(q)
    H[1, 3] += 0.05
    ctrl.set_reference(H)
    ctrl.reset(q)
    monitor.reset(q)
    for k in range(3000):
        tau = ctrl.step(q, qd)
        assert monitor.update(k * 1e-3, q, qd, tau, ctrl.telemetry.potential_energy)
        qdd = np.linalg.solve(model.mass_matrix(q), tau - model.gravity_torques(q) - model.coriolis_torques(q, qd))
        qd += 1e-3 * qdd
        q += 1e-3 * qd
        t = ctrl.telemetry
        assert t.total_energy <= 1.0 * (1 + 1e-9) or t.kinetic_energy > 1.0
        assert t.controller_power <= 2.0 * (1 + 1e-9)
    # With λ = E_max / V at rest the spring holds at most E_max: ‖e‖ ≤ sqrt(2 E_max / K_t) ≈ 4.5 cm,
    # less the gravity-free equilibrium; a 5 cm step ends within 2 cm once λ = 1 again.
    assert t.position_error < 0.02
    assert np.all(t.tank_energy >= 0)


def test_monitor_subtracts_the_gravity_a_drive_can_send(model):
    """With torque limits the monitor's gravity compensation is its own G within them (what the controller sends as
    telemetry.gravity_torque): on a joint whose limit is below G the cut part is not power the controller
    delivers. A hand computation of (tau - clip(G)) . qd, and the validation of the field."""
    G = np.asarray(model.gravity_torques(ELBOW_LOW))
    limit = np.full(7, 200.0)
    limit[1] = 0.5 * abs(G[1])
    params = seaic.ControllerParams.paper(7)
    params.torque_limit = limit
    config = seaic.MonitorConfig.from_params(params)
    assert config.torque_limit == pytest.approx(limit)
    monitor = seaic.EnergyMonitor(model, config)
    monitor.reset(ELBOW_LOW)
    qd = np.linspace(-0.3, 0.3, 7)
    tau = np.clip(G, -limit, limit) + 0.1
    monitor.update(0.0, ELBOW_LOW, qd, tau, 0.0)
    assert monitor.delivered_power == pytest.approx(0.1 * qd.sum(), abs=1e-12)
    ctrl = seaic.Controller(model, params)
    ctrl.set_reference(model.forward_kinematics(ELBOW_LOW))
    ctrl.reset(ELBOW_LOW)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    assert ctrl.telemetry.gravity_torque == pytest.approx(np.clip(G, -limit, limit), abs=1e-12)
    assert ctrl.telemetry.status.gravity_limited
    for bad in [np.ones(3), np.r_[limit[:6], 0.0]]:
        with pytest.raises(seaic.InvalidParameter, match="torque_limit"):
            seaic.EnergyMonitor(model, seaic.MonitorConfig(torque_limit=bad))


def test_telemetry_as_dict(model):
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    ctrl.set_reference(model.forward_kinematics(ELBOW_LOW))
    ctrl.reset(ELBOW_LOW)
    ctrl.step(ELBOW_LOW, np.zeros(7))
    d = ctrl.telemetry.as_dict()
    for key in [
        "kinetic_energy",
        "potential_energy",
        "initial_potential_energy",
        "total_energy",
        "energy_scale",
        "controller_power",
        "damping_scale",
        "tank_energy",
        "torque_before_tanks",
        "torque",
        "energy_limit_active",
        "power_limit_active",
        "tank_depleted",
        "fault",
    ]:
        assert key in d
    # One list gives the properties and the dict (for_each_telemetry_field, for_each_status_flag): every property
    # of Telemetry and of its status is a key, with the same value, and nothing else is; each has a docstring.
    t = ctrl.telemetry
    fields = {n for n, v in vars(type(t)).items() if isinstance(v, property)} - {"status"}
    flags = {n for n, v in vars(type(t.status)).items() if isinstance(v, property)}
    assert fields.isdisjoint(flags) and set(d) == fields | flags and len(d) == 64
    for name in d:
        value = getattr(t.status, name) if name in flags else getattr(t, name)
        np.testing.assert_array_equal(np.asarray(d[name]), np.asarray(value), err_msg=name)
        assert (vars(type(t.status)) if name in flags else vars(type(t)))[name].__doc__, name
    assert d["tank_energy"].shape == (7,) and d["tank_depleted"].dtype == bool


def test_one_dof_hand_computed_case():
    p = seaic.OneDofParams(mass=2.0, stiffness=100.0, damping=10.0, E_max=1.0, P_max=2.0, tank=False)
    c = seaic.OneDofController(p)
    c.set_reference(0.1)
    c.reset(0.0)
    assert c.step(0.0, 0.5) == pytest.approx(4.0, abs=1e-12)  # b = (100*0.1*0.5 - 2)/0.25 = 12: F = 10 - 6
    assert c.telemetry.damping == pytest.approx(12.0) and c.telemetry.power_limit_active
    c.set_reference(0.2)
    assert c.step(0.0, 0.5) == pytest.approx(2.5, abs=1e-12)  # k = (2 - 2*0.25)/0.04 = 37.5
    assert c.telemetry.total_energy == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(ValueError, match="stiffness"):
        seaic.OneDofController(seaic.OneDofParams(stiffness=-1.0))


def test_the_spring_has_a_saddle_at_a_half_turn():
    """A reference turned by exactly π from the tip, about any axis for an isotropic K_o (about a principal axis
    otherwise): no orientation torque (a critical point of V_o); slightly less than π: a torque that turns the
    tip towards the reference the shorter way round."""
    iso = seaic.SpatialSpring(K_o=100 * np.eye(3), K_t=1000 * np.eye(3), K_c=np.zeros((3, 3)))
    aniso = seaic.SpatialSpring(K_o=np.diag([100.0, 80.0, 60.0]), K_t=1000 * np.eye(3), K_c=np.zeros((3, 3)))
    rng = np.random.default_rng(8)
    cases = [(iso, a / np.linalg.norm(a)) for a in rng.normal(size=(20, 3))] + [(aniso, e) for e in np.eye(3)]
    for spring, axis in cases:
        H = np.eye(4)
        H[:3, :3] = rotation(axis * np.pi)
        assert np.linalg.norm(spring.wrench(H)[:3]) < 1e-12
        H[:3, :3] = rotation(axis * (np.pi - 0.05))
        m = spring.wrench(H)[:3]
        assert m @ axis < 0.0  # the moment turns the tip back through the shorter way, towards R = I


def test_building_blocks_follow_the_controllers_rules():
    """SpatialSpring refuses what ControllerParams refuses and poses that are not rigid; OneDofController faults
    (with its code, zero force) where the arm's controller faults."""
    I3, Z = np.eye(3), np.zeros((3, 3))
    with pytest.raises(seaic.InvalidParameter, match="K_o"):
        seaic.SpatialSpring(K_o=-I3, K_t=100 * I3, K_c=Z)
    with pytest.raises(seaic.InvalidParameter, match="K_o.*triangle"):
        seaic.SpatialSpring(K_o=np.diag([1.0, 1.0, 10.0]), K_t=100 * I3, K_c=Z)
    spring = seaic.SpatialSpring(K_o=10 * I3, K_t=100 * I3, K_c=Z)
    with pytest.raises(seaic.InvalidParameter, match="H_tv: is not a rigid transform"):
        spring.energy(2 * np.eye(4))  # its "energy" was -1.5 J
    H = np.eye(4)
    H[0, 3] = np.nan
    with pytest.raises(seaic.InvalidParameter, match="H_tv: contains NaN"):
        spring.wrench(H)
    flip = np.eye(4)
    flip[:3, :3] = np.diag([1.0, -1.0, -1.0])  # pi about x
    assert np.allclose(spring.wrench(flip)[:3], 0.0, atol=1e-12) and spring.at_rotational_saddle(flip)

    c = seaic.OneDofController(seaic.OneDofParams())
    c.reset(0.1)
    assert c.step(0.1, 0.0) == 0.0 and c.telemetry.fault_code == seaic.Fault.no_reference
    for x_d, x, xd, why in (
        (1e200, 0.0, 0.0, seaic.Fault.invalid_reference),
        (0.0, 0.0, 1e200, seaic.Fault.nonfinite_output),
        (0.0, 0.0, np.inf, seaic.Fault.nonfinite_state),
    ):
        c.reset(0.0)
        c.set_reference(x_d)
        assert c.step(x, xd) == 0.0 and c.telemetry.fault and c.telemetry.fault_code == why, (x_d, xd)


def test_a_reference_half_a_turn_away_is_flagged_by_the_step():
    model = seaic.lwr4()
    ctrl = seaic.Controller(model, seaic.ControllerParams.paper(7))
    q = np.deg2rad([0, 101.29, 0, 81.86, 0, 70.57, 0])
    H = model.forward_kinematics(q)
    H[:3, :3] = H[:3, :3] @ np.diag([1.0, -1.0, -1.0])  # the tip turned by pi about its own x axis
    ctrl.set_reference(H)
    ctrl.reset(q)
    ctrl.step(q, np.zeros(7))
    t = ctrl.telemetry
    assert t.status.rotational_saddle and not t.status.fault
    assert t.orientation_error == pytest.approx(np.pi)
    assert np.linalg.norm(t.spring_wrench[:3]) < 1e-9  # what the flag is for: no moment to turn it back
    H2 = model.forward_kinematics(q)
    ctrl.set_reference(H2)
    ctrl.step(q, np.zeros(7))
    assert not ctrl.telemetry.status.rotational_saddle
