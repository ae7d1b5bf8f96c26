"""Python-side benchmarks: seaic's step through the bindings, the same step written with NumPy on
PyBullet's dynamics (what a Python user would write), and the closed loop with PyBullet.

Writes a JSON file (argv[1], default bench-python.json); argv[2], the folder of the benchmark-only module
seaic_step_loop (build/bench/bench), adds the paired measurement of the bindings' overhead (Python step and
C++ step in alternating rounds of a few milliseconds). Run through bench/run.sh.
"""

from __future__ import annotations

import json
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb

import seaic
from seaic.robots import ELBOW_LOW, LWR4_DRIVE_INERTIA
from seaic.sim import Simulation


def _ring(n=64, seed=1):
    rng = np.random.default_rng(seed)
    return [ELBOW_LOW + rng.normal(0, 0.05, 7) for _ in range(n)]


def _time(fn, n, repeats=5):
    """Median over `repeats` of the mean time per call of fn(k), in µs."""
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for k in range(n):
            fn(k)
        out.append((time.perf_counter() - t0) / n * 1e6)
    return float(np.median(out))


# ------------------------------------------------------------------ the NumPy baseline
def _skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _as_vec(A):  # vee(A − Aᵀ) = vee(2 as(A))
    return np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])


def _axis_rotation(a, t):
    K = _skew(a)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


class NumpyStep:
    """The controller step as a Python user would write it: forward kinematics in NumPy from the URDF's
    joints, the Jacobian, M(q) and G(q) from PyBullet (double precision; M plus the drives' ``armature``, which
    PyBullet's links do not carry), the spatial spring, λ, β and the tanks in NumPy. It leaves out what seaic's
    step adds when it does not act on these inputs (the sampled-data damping bound, the delivered-power guard,
    the contact stage, the collision estimate, the telemetry) and guards the tanks with the first law (half the
    tank over one period), which the benchmark's 1e9 J tanks never reach."""

    def __init__(self, urdf, params, client, body, armature):
        self.p, self.client, self.body = params, client, body
        self.armature = np.asarray(armature, dtype=float)
        root = ET.parse(urdf).getroot()
        self.joints = []
        for j in root.findall("joint"):
            if j.get("type") != "revolute":
                continue
            xyz = np.array([float(v) for v in j.find("origin").get("xyz").split()])
            assert j.find("origin").get("rpy", "0 0 0").split() == ["0", "0", "0"]
            axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
            self.joints.append((xyz, axis / np.linalg.norm(axis)))
        co = lambda K: 0.5 * np.trace(K) * np.eye(3) - K  # noqa: E731
        self.Go, self.Gt, self.Gc = co(params.K_o), co(params.K_t), co(params.K_c)
        self.B = np.asarray(params.B)
        self.tanks = np.full(7, params.tank_initial_energy)
        self.q_prev = None
        self.held = np.zeros(7)

    def set_reference(self, H):
        self.Hinv = np.linalg.inv(H)

    def forward_kinematics(self, q):
        R, p = np.eye(3), np.zeros(3)
        for (o, a), qi in zip(self.joints, q):
            p = p + R @ o
            R = R @ _axis_rotation(a, qi)
        H = np.eye(4)
        H[:3, :3], H[:3, 3] = R, p
        return H

    def step(self, q, qd):
        p = self.p
        if self.q_prev is not None:
            self.tanks = np.maximum(self.tanks - self.held * (q - self.q_prev), 0.0)  # overdrawn: set to 0
        ql, zeros = q.tolist(), [0.0] * 7
        lin, ang = pb.calculateJacobian(self.body, 6, [0.0, 0.0, 0.0], ql, zeros, zeros, physicsClientId=self.client)
        J = np.vstack([np.array(lin), np.array(ang)])
        M = np.array(pb.calculateMassMatrix(self.body, ql, physicsClientId=self.client))
        if p.kinetic_energy_includes_armature:
            M += np.diag(self.armature)
        G = np.array(pb.calculateInverseDynamics(self.body, ql, zeros, zeros, physicsClientId=self.client))
        H = self.forward_kinematics(q)
        Htv = self.Hinv @ H
        R, P = Htv[:3, :3], _skew(Htv[:3, 3])
        m = -_as_vec(self.Go @ R) - 0.5 * _as_vec(self.Gt @ R.T @ P @ P @ R) - _as_vec(self.Gc @ P @ R)
        f = -0.5 * _as_vec(R.T @ self.Gt @ P @ R) - 0.5 * _as_vec(self.Gt @ R.T @ P @ R) - _as_vec(self.Gc @ R)
        V = (
            -0.25 * np.trace(P @ self.Gt @ P)
            - 0.25 * np.trace(P @ R @ self.Gt @ R.T @ P)
            + np.trace(self.Go)
            - np.trace(self.Go @ R)
            + np.trace(self.Gc @ R.T @ P)
        )
        T = 0.5 * qd @ M @ qd
        lam = 1.0
        if T + V > p.E_max:
            lam = float(np.clip((p.E_max - T) / V, 0, 1)) if V > 0 else 0.0
        R0 = H[:3, :3]
        tau_s = J.T @ np.concatenate([lam * (R0 @ f), lam * (R0 @ m)])
        Bqd = self.B @ qd
        Ps, D = tau_s @ qd, qd @ Bqd
        beta = (Ps - p.P_max) / D if (Ps - D > p.P_max and D > 0) else 1.0
        tau_c = tau_s - beta * Bqd
        scale = np.where(self.tanks > p.tank_epsilon, 1.0, self.tanks / p.tank_epsilon)
        tau_o = tau_c * scale
        draw = tau_o * qd * p.period
        allowed = 0.5 * self.tanks
        tau_o = np.where(draw > allowed, tau_o * allowed / np.where(draw > allowed, draw, 1.0), tau_o)
        self.held, self.q_prev = tau_o, q.copy()
        return tau_o + G


def _paired_overhead(ctrl, ring, qd, module_dir, rounds=300, n=2000):
    """The bindings' overhead, paired: each round of a few milliseconds times n Python steps, the bare loop and
    n C++ steps of BM_ControllerStep's fixture (bench/bench_step_loop.cpp, timed inside C++), back to back, so
    that this VM's slow and fast spells, which last seconds, fall on all three alike; the overhead is the
    median over the rounds of (Python - loop - C++)."""
    sys.path.insert(0, module_dir)
    import seaic_step_loop  # built by bench/CMakeLists.txt

    seaic_step_loop.step_loop_us(n)  # warm up (and build the fixture)
    out = []
    for _ in range(rounds):
        py = _time(lambda k: ctrl.step(ring[k & 63], qd), n, repeats=1)
        loop = _time(lambda k: (ring[k & 63], qd), n, repeats=1)
        out.append((py, loop, seaic_step_loop.step_loop_us(n)))
    return {
        "paired_rounds": len(out),
        "paired_overhead_us": float(np.median([py - loop - cpp for py, loop, cpp in out])),
        "paired_cpp_step_us": float(np.median([r[2] for r in out])),
        "paired_python_step_us": float(np.median([r[0] - r[1] for r in out])),
    }


def main(out_path="bench-python.json", module_dir=""):
    results = {}
    # The LWR 4+ with its drives and tanks the ring's jumps cannot overdraw (as the C++ BM_ControllerStep).
    model = seaic.lwr4().with_armature(LWR4_DRIVE_INERTIA)
    bench_params = seaic.ControllerParams.paper(7)
    bench_params.tank_initial_energy = 1e9
    ring = _ring()
    qd = np.full(7, 0.2)
    H = model.forward_kinematics(ELBOW_LOW)
    H[1, 3] += 0.1

    # 1. seaic's step through the bindings (the same fixture as the C++ BM_ControllerStep).
    ctrl = seaic.Controller(model, bench_params)
    ctrl.set_reference(H)
    ctrl.reset(ELBOW_LOW)
    results["python_step_us"] = _time(lambda k: ctrl.step(ring[k & 63], qd), 100000)
    results["python_loop_overhead_us"] = _time(lambda k: (ring[k & 63], qd), 100000)  # the loop itself
    if module_dir:
        results.update(_paired_overhead(ctrl, ring, qd, module_dir))

    # 2. The NumPy step on PyBullet's dynamics; first it must agree with seaic to 1e-9.
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(seaic.LWR4_URDF, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)  # calculateInverseDynamics(q, 0, 0) is then G(q)
    params = bench_params
    ref_ctrl = seaic.Controller(model, params)
    ref_ctrl.set_reference(H)
    ref_ctrl.reset(ELBOW_LOW)
    npstep = NumpyStep(seaic.LWR4_URDF, params, client, body, LWR4_DRIVE_INERTIA)
    npstep.set_reference(H)
    worst = 0.0
    for k in range(500):
        a = ref_ctrl.step(ring[k & 63], qd)
        b = npstep.step(ring[k & 63], qd)
        worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(a)))))
    results["numpy_agreement_rel"] = worst
    if not worst < 1e-9:
        raise SystemExit(f"NumPy baseline disagrees with seaic by {worst:.2e} (> 1e-9): not timing it")
    results["numpy_step_us"] = _time(lambda k: npstep.step(ring[k & 63], qd), 5000)
    pb.disconnect(client)

    # 3. The closed loop with PyBullet at 1 kHz (joint states, seaic step, torque, stepSimulation).
    with Simulation(joint_names=model.joint_names) as sim:
        loop = seaic.Controller(model, seaic.ControllerParams.paper(7))
        sim.reset(ELBOW_LOW)
        loop.set_reference(H)
        loop.reset(ELBOW_LOW)

        def closed(k):
            q, v = sim.joint_state()
            sim.step(loop.step(q, v))

        us = _time(closed, 20000, repeats=3)
        results["closed_loop_steps_per_s"] = 1e6 / us
        step_only = _time(lambda k: sim.pb.stepSimulation(physicsClientId=sim.client), 20000, repeats=3)
        results["pybullet_step_us"] = step_only
    with open(out_path, "w") as fh:
        json.dump(results, fh, indent=2)
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main(*sys.argv[1:])
