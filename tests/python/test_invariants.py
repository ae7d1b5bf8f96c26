"""Randomized invariant suite on PyBullet: seeded episodes of 2 s with random initial states, reference
steps of up to 0.5 m and 90°, random gains, E_max in [0.25, 2.5] J, P_max in [2, 80] W, force pulses and the
simulated hand. Replay one episode: pytest tests/python/test_invariants.py --seed S; a longer run:
pytest tests/python/test_invariants.py --episodes 1000."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

import seaic  # noqa: E402
from seaic.experiments import ELBOW_LOW  # noqa: E402
from seaic.sim import LWR4_DRIVE_INERTIA, Hand, Simulation  # noqa: E402

from invariant_checks import InvariantTracker  # noqa: E402


def _rotation(rng, max_angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    a = rng.uniform(0, max_angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def run_episode(model, sim, seed):
    rng = np.random.default_rng(seed)
    p = seaic.ControllerParams.paper(7)
    p.K_t = np.diag(rng.uniform(200, 2000) * rng.uniform(0.8, 1.2, 3))
    p.K_o = np.diag(rng.uniform(20, 200) * rng.uniform(0.8, 1.2, 3))
    kc = 0.1 * np.sqrt(p.K_t[0, 0] * p.K_o[0, 0]) * rng.uniform()
    A = rng.uniform(-1, 1, (3, 3)) * kc / 3
    p.K_c = (A + A.T) / 2
    p.B = np.diag(rng.uniform(10, 80, 7))
    p.E_max = rng.uniform(0.25, 2.5)
    p.P_max = rng.uniform(2.0, 80.0)
    p.tank_initial_energy = rng.uniform(0.5, 12.0)
    p.tank_epsilon = rng.uniform(0.05, 0.4)
    ctrl = seaic.Controller(model, p)
    q0 = np.clip(ELBOW_LOW + rng.uniform(-0.3, 0.3, 7), model.lower_limits, model.upper_limits)
    sim.reset(q0, rng.normal(size=7) * 0.2)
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
    hand = Hand(grasp=lambda t: H0[:3, 3] + offset * np.sin(2 * np.pi * t), stiffness=300.0, damping=20.0,
                max_force=40.0) if rng.uniform() < 0.5 else None
    change, switch = rng.integers(0, steps), rng.integers(0, steps)
    flip_energy, flip_power = rng.uniform() < 0.5, rng.uniform() < 0.5
    tracker = InvariantTracker(ctrl, f"seed {seed} (replay: pytest tests/python/test_invariants.py --seed {seed})")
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
        tracker.check(k, q, tau, float(np.linalg.norm(f)))
        sim.step(tau, external_force=f)
    return tracker


def test_random_episodes_on_pybullet(model, episode_seeds):
    trackers = []
    with Simulation(joint_names=model.joint_names) as sim:
        for seed in episode_seeds:
            trackers.append((seed, run_episode(model, sim, seed)))
    e = max(trackers, key=lambda st: st[1].energy_over)
    pw = max(trackers, key=lambda st: st[1].power_over)
    lo = min(trackers, key=lambda st: st[1].lowest_tank)
    counts = {k: sum(t.counts[k] for _, t in trackers) for k in ("energy", "power", "depleted")}
    print(f"[invariants/pybullet] episodes {len(trackers)} (seeds {episode_seeds[0]}..{episode_seeds[-1]}), "
          f"{2000 * len(trackers)} steps: max (E_tot-E_max)/E_max = {e[1].energy_over:.3g} (seed {e[0]}), "
          f"max (P_c-P_max)/P_max = {pw[1].power_over:.3g} (seed {pw[0]}), "
          f"max P_c while E_tot > E_max = {max(t.injected_above for _, t in trackers):.3g} W, "
          f"lowest tank = {lo[1].lowest_tank:.3g} J (seed {lo[0]}), "
          f"max tank balance error = {max(t.balance_error for _, t in trackers):.3g} J; steps with the energy "
          f"limit acting {counts['energy']}, power limit {counts['power']}, a tank depleted {counts['depleted']}")
    if len(trackers) > 20:
        assert counts["energy"] > 0 and counts["power"] > 0 and counts["depleted"] > 0
