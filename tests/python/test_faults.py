"""Fault injection on PyBullet: what a real 1 kHz loop meets. Each test checks every invariant of the
randomized suite (or a fault status) at every step, and prints what it measured (shown with pytest -rP,
as scripts/test.sh runs it)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from invariant_checks import InvariantTracker  # noqa: E402

import seaic  # noqa: E402
from seaic.experiments import lwr4_paper_setup  # noqa: E402
from seaic.robots import (
    ELBOW_LOW,  # noqa: E402
    LWR4_DRIVE_INERTIA,  # noqa: E402
)
from seaic.sim import Simulation, urdf_with_drive_inertia  # noqa: E402

LWR_DRIVES = dict(zip(seaic.lwr4().joint_names, LWR4_DRIVE_INERTIA))  # joint name -> kg m²


@pytest.fixture(scope="module")
def model():
    """The controller's model as in the experiments (seaic.experiments.lwr4_paper_setup)."""
    return lwr4_paper_setup()[0]


def paper_params():
    return lwr4_paper_setup()[1]


def _setup(model, params=None, q0=ELBOW_LOW, offset=(0.0, 0.1, 0.0), **sim_args):
    sim = Simulation(joint_names=model.joint_names, **sim_args)
    ctrl = seaic.Controller(model, params or paper_params())
    sim.reset(q0)
    H = model.forward_kinematics(q0)
    H[:3, 3] += offset
    ctrl.set_reference(H)
    ctrl.reset(q0)
    return sim, ctrl, H


@pytest.fixture(scope="module")
def plant_model(tmp_path_factory):
    """The simulated arm's own model (links plus drive rotors): its kinetic energy is the plant's."""
    path = urdf_with_drive_inertia(seaic.LWR4_URDF, LWR_DRIVES, str(tmp_path_factory.mktemp("d") / "d.urdf"))
    return seaic.RobotModel.from_urdf_file(path, "lwr_base_link", "lwr_7_link")


def test_dropped_cycles(model, quote):
    """1-50 consecutive cycles lost (the drive holds the last torque), every ~0.2 s for 6 s."""
    rng = np.random.default_rng(11)
    sim, ctrl, _ = _setup(model)
    tracker = InvariantTracker(ctrl, model, "dropped cycles")
    next_drop, dropped, longest, k = 200, 0, 0, 0
    tau = np.zeros(7)
    with sim:
        while sim.time < 6.0:
            if k == next_drop:
                n = int(rng.integers(1, 51))
                for _ in range(n):
                    sim.step(tau)  # no controller step: the torque is held
                dropped += n
                longest = max(longest, n)
                next_drop = k + int(rng.integers(150, 250))
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            sim.step(tau)
            k += 1
    print(
        f"[fault/dropped cycles] {dropped} cycles dropped (longest run {longest}); lowest tank "
        f"{tracker.lowest_tank:.4g} J, tank deficit {ctrl.tank_deficit.sum():.3g} J, balance error "
        f"{tracker.balance_error:.2g} J, max (P-P_max)/P_max {tracker.power_over:.2g}"
    )
    assert dropped > 100 and longest >= 40
    assert ctrl.tank_deficit.sum() == 0.0 and tracker.monitor.report.ok
    assert tracker.balance_error < 1e-9
    quote("faults.dropped.cycles", f"{dropped} cycles dropped (longest {longest})")
    quote("faults.dropped.lowest_tank", f"{tracker.lowest_tank:.4g} J")
    quote("faults.dropped.balance", f"{tracker.balance_error:.1g} J")


def test_time_step_jitter(model, quote):
    """Periods of 0.5-1.5 ms, with spikes to 10 ms on 1 % of the cycles; the controller assumes 1 ms."""
    rng = np.random.default_rng(12)
    sim, ctrl, _ = _setup(model, offset=(0.1, 0.1, -0.05))
    tracker = InvariantTracker(ctrl, model, "jitter")
    spikes, k = 0, 0
    with sim:
        while sim.time < 6.0:
            dt = 0.010 if rng.uniform() < 0.01 else rng.uniform(0.5e-3, 1.5e-3)
            spikes += dt == 0.010
            sim.pb.setTimeStep(dt, physicsClientId=sim.client)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            sim.pb.setJointMotorControlArray(
                sim.body, sim.joints, sim.pb.TORQUE_CONTROL, forces=list(map(float, tau)), physicsClientId=sim.client
            )
            sim.pb.stepSimulation(physicsClientId=sim.client)
            sim.time += dt
            k += 1
    print(
        f"[fault/jitter] {k} cycles, {spikes} spikes of 10 ms; lowest tank {tracker.lowest_tank:.4g} J, tank "
        f"deficit {ctrl.tank_deficit.sum():.3g} J, balance error {tracker.balance_error:.2g} J, "
        f"limits acting: energy {tracker.counts['energy']} power {tracker.counts['power']} steps"
    )
    assert spikes > 10
    assert ctrl.tank_deficit.sum() == 0.0 and tracker.monitor.report.ok
    quote("faults.jitter.cycles", f"{k} cycles, {spikes} spikes")
    quote("faults.jitter.balance", f"{tracker.balance_error:.1g} J")


def test_sensor_noise_drains_the_tanks_as_predicted(model, quote):
    """At rest on the reference, white noise on q (σ_q) and q̇ (σ_qd). Each cycle a tank is charged with
    −τ(k−1)·(q(k) − q(k−1)); with τ = −K_q n_q − B n_qd (K_q the controller's joint stiffness) and independent
    noise samples, its expectation is −σ_q² K_q,nn per cycle: the noise drains the tanks at a predictable rate."""
    sigma_q, sigma_qd, steps = 2e-3, 1e-2, 5000
    params = paper_params()
    sim, ctrl, H = _setup(model, params, offset=(0.0, 0.0, 0.0))
    # The controller's joint stiffness at the rest point, by central differences of its torque.
    probe = seaic.Controller(model, params)
    probe.set_reference(H)
    K_q = np.zeros((7, 7))
    for j in range(7):
        e = np.zeros(7)
        e[j] = 1e-6
        probe.reset(ELBOW_LOW + e)
        tp = probe.step(ELBOW_LOW + e, np.zeros(7)) - probe.telemetry.gravity_torque
        probe.reset(ELBOW_LOW - e)
        tm = probe.step(ELBOW_LOW - e, np.zeros(7)) - probe.telemetry.gravity_torque
        K_q[:, j] = -(tp - tm) / 2e-6
    rng = np.random.default_rng(13)
    tracker = InvariantTracker(ctrl, model, "sensor noise")
    with sim:
        for k in range(steps):
            q, qd = sim.joint_state()
            qn, qdn = q + rng.normal(0, sigma_q, 7), qd + rng.normal(0, sigma_qd, 7)
            tau = ctrl.step(qn, qdn)
            tracker.check(k, qn, qdn, tau)
            sim.step(tau)
    measured = ctrl.tank_energy - params.tank_initial_energy
    predicted = -steps * sigma_q**2 * np.diag(K_q)
    print(
        f"[fault/sensor noise] sigma_q {sigma_q} rad, sigma_qd {sigma_qd} rad/s, {steps} cycles: tank change "
        f"measured {np.array2string(measured, precision=3)} J, predicted {np.array2string(predicted, precision=3)} J"
    )
    big = np.abs(predicted) > 0.05
    assert np.all(np.abs(measured[big] - predicted[big]) < 0.25 * np.abs(predicted[big])), (measured, predicted)
    assert np.sum(measured) < 0
    quote("faults.noise.measured", ", ".join(f"{x:.2f}".replace("-", "−") for x in measured))
    quote("faults.noise.predicted", ", ".join(f"{x:.2f}".replace("-", "−") for x in predicted))


@pytest.mark.parametrize("where", ["q", "qd", "reference"])
def test_nan_bursts(model, where, quote):
    """Bursts of 1-20 NaN/Inf samples: a latched fault whose torque is the safe stop — gravity compensation plus
    damping that removes energy when q and q̇ are finite, gravity compensation alone when q̇ is not, zero when q
    itself is NaN (G(q) is then unknown) — never NaN, never an exception; the host resets on the first good
    sample and the run goes on with every invariant."""
    rng = np.random.default_rng(14)
    sim, ctrl, H = _setup(model, offset=(0.05, 0.05, 0.0))
    tracker = InvariantTracker(ctrl, model, f"NaN in {where}")
    bursts = faults = 0
    burst_left = 0
    worst_g = 0.0
    with sim:
        for k in range(4000):
            q, qd = sim.joint_state()
            if burst_left == 0 and rng.uniform() < 0.005:
                burst_left = int(rng.integers(1, 21))
                bursts += 1
            qs, qds = q.copy(), qd.copy()
            if burst_left > 0:
                burst_left -= 1
                if where == "q":
                    qs[rng.integers(0, 7)] = np.nan
                elif where == "qd":
                    qds[rng.integers(0, 7)] = np.inf
                else:
                    Hb = H.copy()
                    Hb[0, 3] = np.nan
                    assert not ctrl.set_reference(Hb)
            elif ctrl.telemetry.status.fault:
                ctrl.set_reference(H)
                ctrl.reset(q)  # what a host does once its samples are good again
                tracker.restart_balance(q)
            tau = ctrl.step(qs, qds)
            assert np.all(np.isfinite(tau))
            t = ctrl.telemetry
            if t.status.fault:
                faults += 1
                if where == "q":
                    expected = np.zeros(7)
                elif where == "qd":
                    expected = model.gravity_torques(q)
                    assert np.all(t.damping_torque == 0.0)
                else:
                    expected = model.gravity_torques(q) + t.damping_torque
                    assert t.damping_torque @ qd <= 0.0  # the safe stop's damping removes energy
                worst_g = max(worst_g, float(np.max(np.abs(tau - expected))))
            else:
                tracker.check(k, q, qd, tau)
            sim.step(tau)
    safe = {"q": "zero", "qd": "G(q)", "reference": "G(q) + dissipative damping"}[where]
    print(
        f"[fault/NaN in {where}] {bursts} bursts, {faults} faulted cycles; torque on faulted cycles equals "
        f"{safe} to {worst_g:.2g} N m; lowest tank {tracker.lowest_tank:.4g} J"
    )
    assert bursts > 5 and faults >= bursts
    assert worst_g < 1e-12
    quote(f"faults.nan_{where}.bursts", str(bursts))


def _wall(sim, face_x, stiffness=2e4, damping=50.0):
    pb = sim.pb
    half = [0.05, 0.6, 0.6]
    col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=sim.client)
    wall = pb.createMultiBody(0.0, col, basePosition=[face_x - half[0], 0.0, 0.6], physicsClientId=sim.client)
    pb.changeDynamics(
        wall, -1, contactStiffness=stiffness, contactDamping=damping, lateralFriction=0.3, physicsClientId=sim.client
    )
    return wall


def _press(model, plant_model, limits, release_at=None, duration=3.0):
    """The tool moves towards a stiff wall (2e4 N/m, face at x = −0.68 m) with its reference 0.2 m behind it."""
    params = paper_params()
    params.energy_limit = params.power_limit = limits
    sim, ctrl, _ = _setup(model, params, offset=(-0.2, 0.0, 0.0))
    wall = _wall(sim, -0.68)
    tracker = InvariantTracker(ctrl, model, f"wall, limits {'on' if limits else 'off'}")
    out = {
        "wall_work": 0.0,
        "max_force": 0.0,
        "ke_at_contact": None,
        "T_k_at_contact": None,
        "max_ke_after_release": 0.0,
        "max_total_after_release": 0.0,
    }
    with sim:
        for k in range(int(duration / 1e-3)):
            if release_at is not None and k == int(release_at / 1e-3):
                sim.pb.resetBasePositionAndOrientation(wall, [10, 10, 10], [0, 0, 0, 1], physicsClientId=sim.client)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            t = tracker.check(k, q, qd, tau)
            contacts = sim.pb.getContactPoints(sim.body, wall, physicsClientId=sim.client)
            force = sum(c[9] for c in contacts)
            if contacts and out["ke_at_contact"] is None:
                out["ke_at_contact"] = 0.5 * qd @ plant_model.mass_matrix(q) @ qd
                out["T_k_at_contact"] = t["kinetic_energy"]
            _, v = sim.tip_state()
            out["wall_work"] += force * max(0.0, -v[0]) * 1e-3  # power into the wall while the tool moves into it
            out["max_force"] = max(out["max_force"], force)
            if release_at is not None and k >= int(release_at / 1e-3):
                out["max_ke_after_release"] = max(
                    out["max_ke_after_release"], 0.5 * qd @ plant_model.mass_matrix(q) @ qd
                )
                out["max_total_after_release"] = max(out["max_total_after_release"], t["total_energy"])
            sim.step(tau)
    return out


def test_stiff_wall_contact(model, plant_model, quote):
    on, off = _press(model, plant_model, True), _press(model, plant_model, False)
    print(
        f"[fault/stiff wall] limits on: energy into the wall {on['wall_work']:.3g} J, kinetic energy at contact "
        f"{on['ke_at_contact']:.3g} J (controller's T_k {on['T_k_at_contact']:.3g} J, E_max 1 J), peak force "
        f"{on['max_force']:.3g} N | limits off: {off['wall_work']:.3g} J, {off['ke_at_contact']:.3g} J "
        f"(T_k {off['T_k_at_contact']:.3g} J), {off['max_force']:.3g} N"
    )
    assert on["ke_at_contact"] is not None and off["ke_at_contact"] is not None
    assert on["ke_at_contact"] <= 1.0  # the plant's kinetic energy (links and rotors) at contact, against E_max
    assert on["ke_at_contact"] < 0.1 * off["ke_at_contact"]
    assert on["wall_work"] < off["wall_work"]
    assert on["max_force"] < off["max_force"]
    assert on["max_force"] < 60.0  # λ caps the spring at E_max: F ≤ sqrt(2 K_t E_max) ≈ 45 N plus transients
    for name, run in (("on", on), ("off", off)):
        quote(
            f"faults.wall.{name}",
            f"{run['wall_work']:.3g} J into the wall, kinetic energy at contact {run['ke_at_contact']:.2g} J, "
            f"peak force {run['max_force']:.3g} N",
        )


def test_loss_of_contact_while_pressing(model, plant_model, quote):
    on = _press(model, plant_model, True, release_at=2.0, duration=3.5)
    off = _press(model, plant_model, False, release_at=2.0, duration=3.5)
    print(
        f"[fault/loss of contact] after the wall vanishes: max kinetic energy {on['max_ke_after_release']:.3g} J "
        f"with limits on (controller's total energy ≤ {on['max_total_after_release']:.3g} J, E_max 1 J), "
        f"{off['max_ke_after_release']:.3g} J with limits off"
    )
    assert on["max_total_after_release"] <= 1.0 * (1 + 1e-9)
    assert on["max_ke_after_release"] <= 1.0  # the plant's, links and rotors, against E_max
    assert on["max_ke_after_release"] < 0.5 * off["max_ke_after_release"]
    quote("faults.release.on", f"{on['max_ke_after_release']:.2g} J")
    quote("faults.release.off", f"{off['max_ke_after_release']:.2g} J")


@pytest.mark.parametrize(
    "name, q0",
    [
        ("elbow stretched", np.zeros(7)),
        ("wrist aligned", ELBOW_LOW * np.array([1, 1, 1, 1, 1, 0, 1])),
    ],
)
def test_singular_configurations(model, name, q0, quote):
    J = model.jacobian(q0)
    smallest = np.linalg.svd(J, compute_uv=False)[-1]
    sim, ctrl, _ = _setup(model, q0=q0, offset=(0.1, -0.1, 0.05))
    tracker = InvariantTracker(ctrl, model, name)
    peak_tau = peak_qd = 0.0
    with sim:
        for k in range(3000):
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            peak_tau = max(peak_tau, float(np.max(np.abs(tau - ctrl.telemetry.gravity_torque))))
            peak_qd = max(peak_qd, float(np.max(np.abs(qd))))
            sim.step(tau)
    print(
        f"[fault/singular: {name}] smallest singular value of J at start {smallest:.2g}, |J_5 - J_7| "
        f"{np.linalg.norm(J[:, 4] - J[:, 6]):.2g}; peak controller torque {peak_tau:.3g} N m, peak joint speed "
        f"{peak_qd:.3g} rad/s, final position error {ctrl.telemetry.position_error:.3g} m"
    )
    if name == "elbow stretched":
        assert smallest < 1e-6  # a true singularity: J loses rank
    else:
        assert np.linalg.norm(J[:, 4] - J[:, 6]) < 1e-12  # A4 and A6 coaxial: the arm loses its redundancy
    # The outcome: bounded motion (E_max = 1 J bounds the speed), progress towards the reference, no deficit.
    assert peak_qd < 1.0 and peak_tau < 50.0
    assert ctrl.telemetry.position_error < 0.9 * np.linalg.norm([0.1, -0.1, 0.05])
    assert ctrl.tank_deficit.sum() == 0.0
    key = name.replace(" ", "_")
    quote(f"faults.{key}.torque", f"{peak_tau:.2g} N·m")
    quote(f"faults.{key}.speed", f"{peak_qd:.2g} rad/s")


def test_joint_limits(model, quote):
    """From A1 = 160°, a reference turned a further 30° round the base: A1 must run into its 170° limit."""
    q0 = ELBOW_LOW.copy()
    q0[0] = np.deg2rad(160.0)
    H = model.forward_kinematics(q0)
    c, s_ = np.cos(np.deg2rad(30.0)), np.sin(np.deg2rad(30.0))
    Rz = np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]])
    target = np.eye(4)
    target[:3, :3] = Rz @ H[:3, :3]
    target[:3, 3] = Rz @ H[:3, 3]
    sim, ctrl, _ = _setup(model, q0=q0, offset=(0, 0, 0))
    ctrl.set_reference(target)
    tracker = InvariantTracker(ctrl, model, "joint limits")
    max_q1 = 0.0
    with sim:
        for k in range(6000):
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            tracker.check(k, q, qd, tau)
            max_q1 = max(max_q1, abs(q[0]))
            sim.step(tau)
    print(
        f"[fault/joint limits] |A1| reached {np.rad2deg(max_q1):.2f} deg (limit 170.00); final position error "
        f"{ctrl.telemetry.position_error:.3g} m; lowest tank {tracker.lowest_tank:.4g} J; energy limit acting "
        f"{tracker.counts['energy']} steps"
    )
    assert np.rad2deg(max_q1) > 165
    assert np.rad2deg(max_q1) < 170.5  # PyBullet's joint limit stops it, with the energy limit acting throughout
    assert tracker.counts["energy"] > 0
    quote("faults.joint_limit.reached", f"{np.rad2deg(max_q1):.2f}°")
