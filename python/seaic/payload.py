"""Payload identification from rest poses: the mass and centre of mass a tool adds at the tip.

At rest the drives hold the arm against gravity: the torque they apply is G(q) of the links plus the payload's
share. The payload's weight m·g acts at its centre of mass c (tip frame) and is linear in θ = [m, m·c]:

    τ_hold(q) − G_model(q) = Y(q) θ,   Y(q) = [−J_vᵀ g,  J_ωᵀ [g]_× R_t^0]   (n × 4)

(J_v, J_ω: the tip origin's Jacobian rows, base frame; R_t^0 the tip's orientation; g the model's gravity vector;
[g]_× its cross-product matrix). ``identify`` stacks Y over a few rest poses and solves for θ by least squares; the
poses must turn the tip about more than one axis for c to be observable (a single orientation leaves c along g
free). The payload's rotational inertia does not show at rest and is not estimated.

``seaic identify-payload --robot R`` runs this on the simulator: the preset carries a known payload, holds a
sequence of poses under the controller (gravity compensated for the links only), and the estimate is compared
with what was mounted.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ._core import Payload, RobotModel


@dataclass(frozen=True)
class PayloadEstimate:
    """What ``identify`` found. ``com`` is in the tip frame (the frame ``Payload.com`` uses)."""

    mass: float  #: kg
    com: np.ndarray  #: m, tip frame (3,)
    residual: float  #: RMS of the fit's torque residual over every joint and pose, N m
    condition: float  #: condition number of the stacked regressor (large: the poses do not separate m and c)
    poses: int  #: how many rest poses were used

    def payload(self) -> Payload:
        """A ``seaic.Payload`` of this mass and CoM (a point mass: zero inertia), for ``ControllerParams.payload``.

        Raises ValueError if the estimated mass is negative (the arm carries less than its model: see the
        residual and the model's tip mass)."""
        if not self.mass >= 0.0:
            raise ValueError(
                f"payload: the estimated mass {self.mass:.4g} kg is negative (the arm carries less "
                "than its model's tip); it cannot be declared as a payload"
            )
        return Payload(mass=float(self.mass), com=np.asarray(self.com, dtype=float))


def regressor(model: RobotModel, q: npt.ArrayLike) -> np.ndarray:
    """Y(q) (n × 4): the holding torque of a payload θ = [m, m c_x, m c_y, m c_z] at the tip is Y(q) θ, N m."""
    qa = np.asarray(q, dtype=float)
    J = np.asarray(model.jacobian(qa))
    R = np.asarray(model.forward_kinematics(qa))[:3, :3]
    g = np.asarray(model.gravity, dtype=float)
    g_cross = np.array([[0.0, -g[2], g[1]], [g[2], 0.0, -g[0]], [-g[1], g[0], 0.0]])
    return np.column_stack([-J[:3].T @ g, J[3:].T @ g_cross @ R])


def identify(model: RobotModel, samples: Iterable[tuple[npt.ArrayLike, npt.ArrayLike]]) -> PayloadEstimate:
    """The payload's mass and CoM from rest samples ``(q, tau_hold)``: ``q`` a configuration (rad) where the arm
    was still, ``tau_hold`` the joint torque that held it there (N m, gravity included: what the drives applied).
    The model's own G(q) (links, tip, armature-free) is subtracted; what is left is the payload's.

    Raises ValueError naming the problem: fewer than 2 samples, a sample of the wrong size or not finite, or poses
    that do not determine the CoM (the regressor's rank is below 4: turn the tip about another axis)."""
    n = model.dof
    rows, rhs = [], []
    for i, (q_in, tau_in) in enumerate(samples):
        q = np.asarray(q_in, dtype=float).reshape(-1)
        tau = np.asarray(tau_in, dtype=float).reshape(-1)
        if q.size != n or tau.size != n:
            raise ValueError(f"samples[{i}]: expected q and tau of {n} values each, got {q.size} and {tau.size}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(tau))):
            raise ValueError(f"samples[{i}]: q and tau must be finite")
        rows.append(regressor(model, q))
        rhs.append(tau - np.asarray(model.gravity_torques(q)))
    if len(rows) < 2:
        raise ValueError(f"samples: need at least 2 rest poses with different tip orientations, got {len(rows)}")
    Y, b = np.vstack(rows), np.concatenate(rhs)
    singular = np.linalg.svd(Y, compute_uv=False)
    if singular[-1] <= 1e-9 * singular[0]:
        raise ValueError(
            "samples: the poses do not determine the centre of mass (regressor rank below 4): add poses that turn "
            "the tip about another axis"
        )
    theta, *_ = np.linalg.lstsq(Y, b, rcond=None)
    mass = float(theta[0])
    com = theta[1:] / mass if abs(mass) > 1e-12 else np.full(3, np.nan)
    residual = float(np.sqrt(np.mean((Y @ theta - b) ** 2)))
    return PayloadEstimate(mass, np.asarray(com), residual, float(singular[0] / singular[-1]), len(rows))


def rest_poses(model: RobotModel, q0: npt.ArrayLike, count: int = 6, spread: float = 0.6) -> list[np.ndarray]:
    """``count`` configurations around q0 that turn the tip about different axes: the last three joints (the wrist
    on the arms seaic ships) moved by ±``spread`` rad in turn, clamped into the joint limits."""
    start = np.asarray(q0, dtype=float)
    lower, upper = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
    wrist = list(range(max(0, model.dof - 3), model.dof))
    poses = [start.copy()]
    k = 0
    while len(poses) < count:
        q = start.copy()
        joint = wrist[k % len(wrist)]
        q[joint] += spread * (1 if (k // len(wrist)) % 2 == 0 else -1)
        if k >= 2 * len(wrist):  # then two wrist joints at once
            q[wrist[(k + 1) % len(wrist)]] += 0.5 * spread
        poses.append(np.clip(q, lower, upper))
        k += 1
    return poses


def identify_on_simulator(
    robot_name: str,
    payload: Payload,
    backend: str = "mujoco",
    poses: int = 6,
    settle: float = 1.5,
    average: float = 0.2,
) -> tuple[PayloadEstimate, list[tuple[np.ndarray, np.ndarray]]]:
    """The preset ``robot_name`` carries ``payload`` in the simulator; its controller (declaring no payload)
    holds each of ``poses`` rest poses (``rest_poses``) for ``settle`` s, and the torque sent over the last
    ``average`` s there, with the arm still, is the holding torque. Returns the estimate and the samples."""
    import warnings

    import seaic

    from . import robots
    from .sim import Simulation

    with warnings.catch_warnings():  # the Panda's fingers are lumped into its hand: said once, at its own load
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        robot = robots.get(robot_name)
    params = robot.params
    params.payload = Payload()  # the controller does not know the payload: it holds it with its spring
    config = robot.simulation_config(backend=backend, payload=payload)
    samples = []
    sim = Simulation(config)
    try:
        controller = seaic.Controller(robot.model, params)
        dt = config.time_step
        for q_target in rest_poses(robot.model, robot.q0, poses):
            controller.set_reference(np.asarray(robot.model.forward_kinematics(q_target)))
            params.q_rest = q_target
            controller.set_params(params)
            sim.reset(q_target)
            controller.reset(q_target)
            held, qs = [], []
            steps, tail = int(round(settle / dt)), int(round(average / dt))
            for k in range(steps):
                q, qd = sim.joint_state()
                tau = np.array(controller.step(q, qd))
                if k >= steps - tail:
                    held.append(tau)
                    qs.append(q)
                sim.step(tau)
            samples.append((np.mean(qs, axis=0), np.mean(held, axis=0)))
    finally:
        sim.close()
    return identify(robot.model, samples), samples
