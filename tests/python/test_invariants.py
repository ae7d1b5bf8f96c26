"""Randomized invariant suite on PyBullet: seeded episodes of 2 s on the LWR 4+ with its drives, on the KUKA
iiwa that pybullet_data ships (a last link of 0.001 kg·m²) and on random chains with light distal links; random
initial states, reference steps of up to 0.5 m and 90°, random gains, SPD damping of 10-100 N·m·s/rad, E_max in
[0.25, 2.5] J, P_max in [2, 80] W, force pulses and the simulated hand. Checked from the plant's state
(invariant_checks). Replay one episode: pytest tests/python/test_invariants.py --seed S; a longer run:
pytest tests/python/test_invariants.py --episodes 1000."""

from __future__ import annotations

import os

import numpy as np
import pytest

pybullet_data = pytest.importorskip("pybullet_data")

from invariant_checks import InvariantTracker  # noqa: E402

import seaic  # noqa: E402
from seaic.experiments import lwr4_paper_setup  # noqa: E402
from seaic.robots import ELBOW_LOW, LWR4_DRIVE_INERTIA  # noqa: E402
from seaic.sim import Hand, Simulation  # noqa: E402

IIWA = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa", "model.urdf")
IIWA_Q0 = np.array([0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0])


def _rotation(rng, max_angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    a = rng.uniform(0, max_angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def random_chain_urdf(rng, n: int) -> str:
    """A serial chain of n revolute joints (axes alternating z and y); links are solid boxes of 0.3-5 kg and
    3-30 cm sides, CoM and principal axes offset at random: principal moments down to about 5e-5 kg m²."""
    parts = ['<robot name="chain"><link name="base"/>']
    for i in range(1, n + 1):
        m = np.exp(rng.uniform(np.log(0.3), np.log(5.0)))
        x, y, z = np.exp(rng.uniform(np.log(0.03), np.log(0.3), 3))
        com = [0.05 * (rng.uniform() - 0.5), 0.05 * (rng.uniform() - 0.5), 0.1 * rng.uniform()]
        rpy = rng.uniform(0, 1, 3)
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="{float(com[0])!r} {float(com[1])!r} {float(com[2])!r}" '
            f'rpy="{float(rpy[0])!r} {float(rpy[1])!r} {float(rpy[2])!r}"/><mass value="{float(m)!r}"/>'
            f'<inertia ixx="{float(m / 12 * (y * y + z * z))!r}" iyy="{float(m / 12 * (x * x + z * z))!r}" '
            f'izz="{float(m / 12 * (x * x + y * y))!r}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        )
        length = 0.1 if i == 1 else 0.05 + 0.3 * rng.uniform()
        tilt = 0.2 * (rng.uniform(0, 1, 2) - 0.5)
        parts.append(
            f'<joint name="j{i}" type="revolute"><parent link="{"base" if i == 1 else f"l{i - 1}"}"/>'
            f'<child link="l{i}"/><origin xyz="0 0 {float(length)!r}" rpy="{float(tilt[0])!r} {float(tilt[1])!r} 0"/>'
            f'<axis xyz="{"0 0 1" if i % 2 else "0 1 0"}"/>'
            '<limit lower="-3" upper="3" velocity="3" effort="200"/></joint>'
        )
    parts.append("</robot>")
    return "".join(parts)


def episode_robot(rng, tmp_path, seed):
    """50 % the LWR 4+ with its drives (the controller knows them as armature), 25 % pybullet_data's iiwa,
    25 % a random light chain (episode_params adds a posture spring to half of them and a payload, in the
    simulated arm too, to 30 %). Returns (label, model, simulation config, q0, plant_is_model)."""
    pick = rng.uniform()
    if pick < 0.5:
        model = seaic.lwr4().with_armature(LWR4_DRIVE_INERTIA)
        q0 = np.clip(ELBOW_LOW + rng.uniform(-0.3, 0.3, 7), model.lower_limits, model.upper_limits)
        return "LWR 4+ with drives", model, dict(drive_inertia=LWR4_DRIVE_INERTIA), q0, False
    if pick < 0.75:
        model = seaic.RobotModel.from_urdf_file(IIWA, "lbr_iiwa_link_0", "lbr_iiwa_link_7")
        sim = dict(urdf_path=IIWA, tip_link="lbr_iiwa_link_7", drive_inertia=None)
        return "pybullet_data iiwa", model, sim, IIWA_Q0 + rng.uniform(-0.3, 0.3, 7), True
    n = int(rng.integers(3, 8))
    path = tmp_path / f"chain-{seed}.urdf"
    path.write_text(random_chain_urdf(rng, n))
    model = seaic.RobotModel.from_urdf_file(path, "base", f"l{n}")
    sim = dict(urdf_path=str(path), tip_link=f"l{n}", drive_inertia=None)
    return f"random {n}-joint chain", model, sim, rng.uniform(-1, 1, n), True


def episode_params(rng, n: int, lwr: bool):
    p = seaic.ControllerParams.paper(n)
    p.K_t = np.diag(rng.uniform(200, 2000) * rng.uniform(0.8, 1.2, 3))
    p.K_o = np.diag(rng.uniform(20, 200) * rng.uniform(0.8, 1.2, 3))
    kc = 0.1 * np.sqrt(p.K_t[0, 0] * p.K_o[0, 0]) * rng.uniform()
    A = rng.uniform(-1, 1, (3, 3)) * kc / 3
    p.K_c = (A + A.T) / 2
    Q = np.linalg.qr(rng.normal(size=(n, n)))[0] if rng.uniform() < 0.5 else np.eye(n)
    B = Q @ np.diag(rng.uniform(10, 100, n)) @ Q.T
    p.B = (B + B.T) / 2
    p.E_max = rng.uniform(0.25, 2.5)
    p.P_max = rng.uniform(2.0, 80.0)
    p.tank_initial_energy = rng.uniform(0.5, 12.0)
    p.tank_epsilon = rng.uniform(0.05, 0.4)
    if lwr:
        p.kinetic_energy_includes_armature = bool(rng.uniform() < 0.5)
    if rng.uniform() < 0.5:  # a posture spring, inside the energy budget
        p.K_q = np.diag(rng.uniform(0.0, 5.0, n))
    if rng.uniform() < 0.3:  # a payload, in the simulated arm too (run_episode)
        mass = rng.uniform(0.1, 2.0)
        com = [rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0.0, 0.1)]
        p.payload = seaic.Payload(mass=mass, com=com, inertia=np.diag(mass * 1e-3 * rng.uniform(1, 2, 3)))
    policy = rng.uniform()  # 40 % per joint (the paper), 30 % one shared reservoir, 30 % budgeted
    if policy >= 0.4:
        p.tank_policy = seaic.TankPolicy.shared if policy < 0.7 else seaic.TankPolicy.budgeted
    if p.tank_policy == seaic.TankPolicy.budgeted:
        p.tank_budget = rng.uniform(0.0, 10.0)
        p.tank_refill_power = rng.uniform(0.05, 1.0) * p.P_max
    if rng.uniform() < 0.5:  # contact awareness: the observer, a force threshold, one of the reactions
        p.contact = seaic.ContactParams(
            observer_gain=rng.uniform(20.0, 200.0),
            force_threshold=rng.uniform(3.0, 20.0),
            reaction=list(seaic.ContactReaction.__members__.values())[int(rng.integers(0, 4))],
            contact_E_max=rng.uniform(0.2, 1.0) * p.E_max,
            contact_P_max=rng.uniform(0.2, 1.0) * p.P_max,
            retract_distance=rng.uniform(0.01, 0.1),
        )
    if rng.uniform() < 0.2:  # a wrench feedforward
        p.wrench_feedforward = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-10, 10, 3)])
    return p


def run_episode(seed, tmp_path):
    rng = np.random.default_rng(seed)
    label, model, sim_args, q0, plant_is_model = episode_robot(rng, tmp_path, seed)
    n = model.dof
    p = episode_params(rng, n, not plant_is_model)
    ctrl = seaic.Controller(model, p)
    payload = p.payload if p.payload.mass > 0 else None
    with Simulation(joint_names=model.joint_names, payload=payload, **sim_args) as sim:
        q0 = np.clip(q0, model.lower_limits, model.upper_limits)
        sim.reset(q0, rng.normal(size=n) * 0.2)
        H0 = model.forward_kinematics(q0)

        def reference():
            H = H0.copy()
            d = rng.normal(size=3)
            H[:3, 3] += rng.uniform(0, 0.5) * d / np.linalg.norm(d)
            H[:3, :3] = _rotation(rng, np.pi / 2) @ H0[:3, :3]
            return H

        ctrl.set_reference(reference())
        q, _ = sim.joint_state()
        ctrl.reset(q)
        steps = 2000
        pulse_start, pulse_len = rng.integers(0, steps), rng.integers(200, 500)
        pulse = rng.uniform(0, 40) * (lambda v: v / np.linalg.norm(v))(rng.normal(size=3))
        offset = rng.uniform(-0.1, 0.1, 3)
        hand = (
            Hand(
                grasp=lambda t: H0[:3, 3] + offset * np.sin(2 * np.pi * t),
                stiffness=300.0,
                damping=20.0,
                max_force=40.0,
            )
            if rng.uniform() < 0.5
            else None
        )
        change, switch = rng.integers(0, steps), rng.integers(0, steps)
        flip_energy, flip_power = rng.uniform() < 0.5, rng.uniform() < 0.5
        tracker = InvariantTracker(
            ctrl,
            model,
            f"seed {seed} ({label}; replay: pytest tests/python/test_invariants.py --seed {seed})",
            plant_mass_matrix=sim.mass_matrix if plant_is_model else None,
        )
        for k in range(steps):
            if k == change:
                ctrl.set_reference(reference())
            if k == switch:
                if flip_energy:
                    ctrl.set_energy_limit(not ctrl.params.energy_limit)
                if flip_power:
                    ctrl.set_power_limit(not ctrl.params.power_limit)
            sim.set_tip_force(pulse if pulse_start <= k < pulse_start + pulse_len else np.zeros(3))
            sim.attach_hand(hand if k > steps // 2 else None)
            q, qd = sim.joint_state()
            tau = ctrl.step(q, qd)
            f = sim.external_force()
            tracker.check(k, q, qd, tau)
            sim.step(tau, external_force=f)
    return label, tracker


def test_random_episodes_on_pybullet(episode_seeds, tmp_path, quote):
    runs = [(seed,) + run_episode(seed, tmp_path) for seed in episode_seeds]
    e = max(runs, key=lambda r: r[2].energy_over)
    pw = max(runs, key=lambda r: r[2].power_over)
    lo = min(runs, key=lambda r: r[2].lowest_tank)
    counts = {k: sum(r[2].counts[k] for r in runs) for k in ("energy", "power", "depleted", "capped")}
    kind = [("random chains" if r[1].startswith("random") else r[1]) for r in runs]
    robots = {k: kind.count(k) for k in sorted(set(kind))}
    light = [r[2] for r in runs if r[2].plant_mass_matrix is not None]
    posture = sum(r[2].ctrl.params.K_q is not None and np.any(np.asarray(r[2].ctrl.params.K_q) != 0) for r in runs)
    payload = sum(r[2].ctrl.params.payload.mass > 0 for r in runs)
    policies = [r[2].ctrl.params.tank_policy for r in runs]
    shared = policies.count(seaic.TankPolicy.shared)
    budgeted = policies.count(seaic.TankPolicy.budgeted)
    refilled = sum(r[2].refill_seen > 0 for r in runs)
    sensing = sum(r[2].ctrl.params.contact.force_threshold is not None for r in runs)
    contact_steps = sum(r[2].counts["contact"] for r in runs)
    reactions = {str(r[2].ctrl.params.contact.reaction).split(".")[-1] for r in runs if r[2].counts["contact"] > 0}
    print(
        f"[invariants/pybullet] episodes {len(runs)} (seeds {episode_seeds[0]}..{episode_seeds[-1]}; "
        f"{', '.join(f'{v} {k}' for k, v in robots.items())}; {posture} with a posture spring, {payload} with "
        f"a payload; {shared} with a shared tank, {budgeted} budgeted, {refilled} of them "
        f"refilled; {sensing} with contact detection, {contact_steps} steps in contact, "
        f"reactions {sorted(reactions)}), {2000 * len(runs)} steps: "
        f"max (E_tot-E_max)/E_max = {e[2].energy_over:.3g} (seed {e[0]}), "
        f"max (P-P_max)/P_max = {pw[2].power_over:.3g} (seed {pw[0]}), "
        f"max delivered power while T >= E_max = {max(r[2].injected_above for r in runs):.3g} W, "
        f"lowest tank = {lo[2].lowest_tank:.3g} J (seed {lo[0]}), "
        f"max tank balance error = {max(r[2].balance_error for r in runs):.3g} J, tank deficit 0 J, "
        f"controller vs PyBullet kinetic energy on the model-exact plants <= "
        f"{max([t.plant_energy_error for t in light] or [0.0]):.2g} J; steps with the energy limit acting "
        f"{counts['energy']}, power limit {counts['power']}, damping bound {counts['capped']}, "
        f"a tank depleted {counts['depleted']}"
    )
    if len(runs) > 20:
        assert counts["energy"] > 0 and counts["power"] > 0 and counts["depleted"] > 0 and counts["capped"] > 0
        assert len(robots) == 3 and posture > 0 and payload > 0 and shared > 0 and refilled > 0
        assert contact_steps > 0 and len(reactions) == 4
    if episode_seeds == list(range(1, 61)):  # the default episodes: the ones docs/safety.md quotes
        steps = 2000 * len(runs)
        quote("pybullet_invariants.episodes", str(len(runs)))
        quote("pybullet_invariants.robots", ", ".join(f"{v} {k}" for k, v in robots.items()))
        quote("pybullet_invariants.steps", f"{steps:,}".replace(",", " "))
        quote("pybullet_invariants.energy_over", f"{e[2].energy_over:.2g} (seed {e[0]})")
        quote("pybullet_invariants.power_over", f"{pw[2].power_over:.2g} (seed {pw[0]})")
        quote("pybullet_invariants.lowest_tank", f"{lo[2].lowest_tank:.2g} J (seed {lo[0]})")
        quote("pybullet_invariants.balance", f"{max(r[2].balance_error for r in runs):.2g} J")
        quote("pybullet_invariants.contact_episodes", str(sensing))
        quote("pybullet_invariants.contact_steps", f"{contact_steps:,}".replace(",", " "))
        for name in ("energy", "power", "depleted"):
            quote(f"pybullet_invariants.{name}_share", f"{100 * counts[name] / steps:.2g} %")
        quote("pybullet_invariants.damping_share", f"{100 * counts['capped'] / steps:.2g} %")


class _Mutant:
    """A controller whose telemetry or torque carries one planted defect from step `start` on."""

    def __init__(self, ctrl, kind, start):
        self.ctrl, self.kind, self.start, self.k = ctrl, kind, start, 0

    def __getattr__(self, name):
        return getattr(self.ctrl, name)

    def step(self, q, qd):
        self.k += 1
        tau = self.ctrl.step(q, qd)
        return tau + np.eye(len(tau))[1] * 2.0 if self.kind == "extra_torque" and self.k > self.start else tau

    def telemetry_dict(self):
        t = dict(self.ctrl.telemetry_dict())
        if self.k > self.start:
            qd = self._qd
            if self.kind == "kinetic_identity":
                t["kinetic_energy"] = 0.5 * qd @ qd
            elif self.kind == "kinetic_no_half":
                t["kinetic_energy"] = 2 * t["kinetic_energy"]
            elif self.kind == "hidden_deficit":
                t["tank_energy"] = t["tank_energy"] + np.eye(len(qd))[2] * 1e-3
            elif self.kind == "negative_tank":
                t["tank_energy"] = t["tank_energy"] * np.r_[-1.0, np.ones(len(qd) - 1)] - 1e-6
            elif self.kind == "energy_above":
                t["potential_energy"] = self.ctrl.params.E_max
        return t


@pytest.mark.parametrize(
    "kind",
    ["none", "kinetic_identity", "kinetic_no_half", "hidden_deficit", "negative_tank", "energy_above", "extra_torque"],
)
def test_the_checks_catch_mutants(kind):
    """The tracker must fail on the defects it exists to catch (and pass the real controller)."""
    model, params, drives = lwr4_paper_setup()
    params.kinetic_energy_includes_armature = True
    mutant = _Mutant(seaic.Controller(model, params), kind, start=300)
    with Simulation(joint_names=model.joint_names, drive_inertia=drives) as sim:
        sim.reset(ELBOW_LOW, np.full(7, 0.2))
        H = model.forward_kinematics(ELBOW_LOW)
        H[1, 3] += 0.15
        mutant.set_reference(H)
        mutant.reset(ELBOW_LOW)
        tracker = InvariantTracker(mutant, model, f"mutant {kind}")
        caught = None
        for k in range(1000):
            q, qd = sim.joint_state()
            mutant._qd = qd
            tau = mutant.step(q, qd)
            try:
                tracker.check(k, q, qd, tau)
            except AssertionError as e:
                caught = str(e)
                break
            sim.step(tau)
    if kind == "none":
        assert caught is None, caught
    else:
        assert caught is not None and "step 3" in caught, f"mutant {kind} was not caught at once: {caught}"
