"""Robot presets: arms seaic ships a model of, each with gains that track and are stable at 1 kHz, limits on.

``seaic.robots.get(name)`` returns a ``Robot``: the controller's ``model`` (armature included), ``params`` (a
fresh copy each time), a well-conditioned start ``q0``, the ``urdf_path``, the drives' ``armature`` and the
URDF's ``torque_limits``. ``names()`` lists the presets. The URDFs are written for this project (sources in
each file's header; docs/robots.md discusses their uncertainty).

The gains follow one documented rule (``suggest_params``), so a robot that is not a preset gets the same
treatment; see docs/robots.md, "Picking B and K_q".
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from . import _core
from ._core import ControllerParams, Payload, RobotModel
from ._lwr4 import LWR4_DRIVE_INERTIA

_URDF_DIR = os.path.join(os.path.dirname(__file__), "urdf")

#: LWR4_DRIVE_INERTIA (imported above, re-exported): the reflected rotor inertia of the LWR 4+ drives, kg m²,
#: joints 1-7 (one source: seaic/model/lwr4.hpp; Jubien, Gautier, Janot 2014, identified base parameters; A1 and A2
#: are not separable there and are taken as 2.0).
#: The well-conditioned elbow-low solution of the paper's reference (30) at y = 0, rad (seaic/model/lwr4.hpp).
ELBOW_LOW: np.ndarray = np.asarray(_core.lwr4_elbow_low())

#: Reflected rotor inertia r² J of the LBR iiwa 14's drives, kg m², joints 1-7: RobotLocomotion/drake,
#: manipulation/models/iiwa_description/README.md (rotor inertias 1.321e-4 kg m² at A1-A5, 4.54e-5 at A6-A7,
#: gear ratio 160; via shared/robots/parameters.md). ESTIMATES modelled on DLR LWR III drives, not KUKA data.
IIWA14_ARMATURE: tuple[float, ...] = (3.382, 3.382, 3.382, 3.382, 1.321, 1.162, 1.162)

#: The Panda's rotor inertia is not published (no Franka source; shared/robots/parameters.md): 0, the links only.
PANDA_ARMATURE: tuple[float, ...] = (0.0,) * 7

#: The Panda's torque-rate limit, N m/s, every joint (Franka's FCI documentation, "Limits for Panda": tau_dot_max;
#: libfranka's rate limiter uses the same 1000; via shared/robots/parameters.md, table 1.2).
PANDA_TORQUE_RATE_LIMIT = 1000.0

#: How much of its drives' reflected inertia each preset's damping bound counts on (armature_certainty); the
#: reasoning per robot is in docs/robots.md, "Model error". LWR 4+: identified drive inertias (Jubien et al.), but
#: the joint torque loop of the KUKA controller hides part of them, and A1/A2 are not separable: half.
LWR4_ARMATURE_CERTAINTY = 0.5
#: iiwa 14: Drake's rotor figures are estimates modelled on DLR drives, not KUKA data: a tenth.
IIWA14_ARMATURE_CERTAINTY = 0.1


@dataclass(frozen=True)
class Robot:
    """A preset arm. ``params`` returns a new copy on every access (edit it freely)."""

    name: str
    description: str
    urdf_path: str
    base_link: str
    tip_link: str
    model: RobotModel  #: the controller's model, ``armature`` included
    q0: np.ndarray  #: a well-conditioned start configuration, rad
    armature: np.ndarray  #: reflected rotor inertia per joint, kg m² (what the simulated drives carry)
    torque_limits: np.ndarray  #: the URDF's effort limits, N m
    _params: ControllerParams = field(repr=False)
    #: True: the paper's reference (30) is absolute (the LWR's start pose is on it); False: relative to q0's pose
    absolute_reference: bool = False
    #: True: the paper's own arm. The experiments then run it as the paper did (``experiments.lwr4_paper_setup``:
    #: the Section V gains, no posture spring, the links' energy only) and compare with the paper's figures.
    paper_arm: bool = False

    @property
    def params(self) -> ControllerParams:
        """The preset's gains and limits (limits on), a fresh copy."""
        return self._params.copy()

    @property
    def dof(self) -> int:
        return self.model.dof

    def simulation_config(self, **fields):
        """A ``seaic.sim.SimulationConfig`` of this arm: its URDF, joints by name, locked joints held, the
        drives' armature in the simulated links, the params' payload at the tip. ``fields`` override."""
        from .sim import SimulationConfig

        payload = self._params.payload
        fields.setdefault("payload", payload if payload.mass > 0 else None)
        return SimulationConfig.for_model(
            self.model, self.urdf_path, drive_inertia=self.armature, tip_link=self.tip_link, **fields
        )


def suggest_params(
    model: RobotModel,
    q0: np.ndarray,
    translational_stiffness: float = 1000.0,
    rotational_stiffness: float = 100.0,
    damping_ratio: float = 1.0,
    posture_fraction: float = 0.1,
) -> ControllerParams:
    """Gains for an arm the controller has not seen, by the rule of docs/robots.md ("Picking B and K_q").

    - K_t = ``translational_stiffness`` I (N/m), K_o = ``rotational_stiffness`` I (N m/rad): the paper's values.
    - The spring's joint-space stiffness at q0 is K_j = Jᵀ diag(K_t, K_o) J; each joint's damping is that of a
      ``damping_ratio``-damped oscillator on its own inertia: B_ii = 2 ζ sqrt(K_j,ii M_ii(q0)) with M including
      the armature. Heavy proximal joints get tens of N m s/rad, a light wrist a fraction of one: B = 50 I on
      a 0.003 kg m² wrist is 17 times what a 1 ms loop can absorb (docs/safety.md).
    - K_q = ``posture_fraction`` · diag(K_j): a posture spring weak beside the task spring (it costs energy in
      V_pi, so it must stay small against E_max when the tip moves) but enough to hold the null space.
    - E_max = 1 J, P_max = 2 W, tanks at 12 J: the paper's limits, on.
    """
    q0 = np.asarray(q0, dtype=float)
    J = model.jacobian(q0)
    K = np.diag([translational_stiffness] * 3 + [rotational_stiffness] * 3)
    joint_stiffness = np.diag(J.T @ K @ J)
    inertia = np.diag(model.mass_matrix(q0))
    damping = 2.0 * damping_ratio * np.sqrt(joint_stiffness * inertia)
    p = ControllerParams.paper(model.dof)
    p.K_t = translational_stiffness * np.eye(3)
    p.K_o = rotational_stiffness * np.eye(3)
    p.B = np.diag(damping)
    p.K_q = np.diag(posture_fraction * joint_stiffness)
    return p


def _lwr4() -> Robot:
    path = os.path.join(_URDF_DIR, "kuka_lwr4plus.urdf")
    armature = np.array(LWR4_DRIVE_INERTIA)
    model = RobotModel.from_urdf_file(path, _core.LWR4_BASE_LINK, _core.LWR4_TIP_LINK, armature=armature)
    params = ControllerParams.paper(7)  # the paper's Section V gains (B = 50 I suits these drives)
    params.K_q = suggest_params(model, ELBOW_LOW).K_q
    params.torque_limit = np.asarray(model.effort_limits)
    params.armature_certainty = LWR4_ARMATURE_CERTAINTY
    return Robot(
        "lwr4",
        "KUKA LWR 4+ (the paper's arm): links from shared/lwr4, drives from Jubien et al. 2014",
        path,
        _core.LWR4_BASE_LINK,
        _core.LWR4_TIP_LINK,
        model,
        ELBOW_LOW.copy(),
        armature,
        np.asarray(model.effort_limits),
        params,
        absolute_reference=True,
        paper_arm=True,
    )


def _iiwa14() -> Robot:
    path = os.path.join(_URDF_DIR, "kuka_iiwa14.urdf")
    armature = np.array(IIWA14_ARMATURE)
    model = RobotModel.from_urdf_file(path, "iiwa14_link_0", "iiwa14_link_ee", armature=armature)
    q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0])
    return Robot(
        "iiwa14",
        "KUKA LBR iiwa 14 R820: kinematics and limits from KUKA's figures, CAD inertials (low confidence), "
        "Drake's drive estimates",
        path,
        "iiwa14_link_0",
        "iiwa14_link_ee",
        model,
        q0,
        armature,
        np.asarray(model.effort_limits),
        _with_limits(suggest_params(model, q0), model, IIWA14_ARMATURE_CERTAINTY),
    )


def _panda() -> Robot:
    path = os.path.join(_URDF_DIR, "franka_panda.urdf")
    armature = np.array(PANDA_ARMATURE)
    model = RobotModel.from_urdf_file(path, "panda_link0", "panda_hand_tcp")
    q0 = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])  # Franka's "ready" pose
    return Robot(
        "panda",
        "Franka Emika Panda with the Franka Hand (fingers locked closed): Franka's kinematics and limits, "
        "Gaz et al. 2019 identified inertials, no drive inertia (none published)",
        path,
        "panda_link0",
        "panda_hand_tcp",
        model,
        q0,
        armature,
        np.asarray(model.effort_limits),
        _with_limits(suggest_params(model, q0), model, 1.0, torque_rate_limit=PANDA_TORQUE_RATE_LIMIT),
    )


def _with_limits(
    params: ControllerParams, model: RobotModel, certainty: float, torque_rate_limit: Optional[float] = None
) -> ControllerParams:
    """``params`` with the maker's torque limits (the URDF's effort limits, where every joint states one), its
    rate limit, and the armature certainty the preset declares (docs/robots.md, "Model error")."""
    effort = np.asarray(model.effort_limits, dtype=float)
    if effort.size and np.all(effort > 0):
        params.torque_limit = effort
    params.torque_rate_limit = torque_rate_limit
    params.armature_certainty = certainty
    return params


def from_urdf(
    urdf_path: str,
    base_link: str,
    tip_link: str,
    q0: Optional[np.ndarray] = None,
    armature: Optional[np.ndarray] = None,
    name: Optional[str] = None,
    **load_options,
) -> Robot:
    """A ``Robot`` from any URDF, with ``suggest_params`` gains at ``q0`` (default: every joint at 0 clamped into
    its limits; a warning when the Jacobian there is nearly singular, smallest singular value < 0.05).
    ``armature``: the drives' reflected inertia, kg m² per joint (default none). ``load_options`` go to
    ``RobotModel.from_urdf_file`` (``locked_joints``, ``repair_inertia``, ``tool``, ``gravity``).

    Raises seaic.ModelError / seaic.InvalidParameter as the loader does, ValueError for a q0 of the wrong
    size or outside the joint limits."""
    model = RobotModel.from_urdf_file(urdf_path, base_link, tip_link, armature=armature, **load_options)
    lower, upper = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
    if q0 is None:
        q0 = np.clip(np.zeros(model.dof), lower, upper)
        sigma = np.linalg.svd(model.jacobian(q0), compute_uv=False)[-1]
        if sigma < 0.05:
            import warnings

            warnings.warn(
                f"seaic.robots.from_urdf: the start pose (joints at 0, clamped into their limits) is nearly "
                f"singular (smallest singular value of J {sigma:.3g}); give q0",
                stacklevel=2,
            )
    q0 = np.asarray(q0, dtype=float).reshape(-1)
    if q0.size != model.dof:
        raise ValueError(f"q0: expected {model.dof} values (one per joint), got {q0.size}")
    outside = [model.joint_names[i] for i in range(model.dof) if not lower[i] <= q0[i] <= upper[i]]
    if outside:
        raise ValueError(f"q0: outside the joint limits at {', '.join(outside)}")
    return Robot(
        name or os.path.splitext(os.path.basename(str(urdf_path)))[0],
        f"{urdf_path} from {base_link} to {tip_link}",
        str(urdf_path),
        base_link,
        tip_link,
        model,
        q0,
        np.asarray(model.armature),
        np.asarray(model.effort_limits),
        _with_limits(suggest_params(model, q0), model, 1.0),
    )


_PRESETS: dict[str, Callable[[], Robot]] = {"lwr4": _lwr4, "iiwa14": _iiwa14, "panda": _panda}


def names() -> list[str]:
    """The preset names, for ``get``."""
    return list(_PRESETS)


def get(name: str, payload: Optional[Payload] = None) -> Robot:
    """The preset ``name`` (see ``names()``), loaded afresh. ``payload``: a load at the tip, put in
    ``params.payload`` (the controller's M, G and kinetic energy carry it; so does ``simulation_config()``).

    Raises ValueError when ``name`` is not a preset (the message lists them)."""
    if name not in _PRESETS:
        raise ValueError(f"unknown robot '{name}': the presets are {', '.join(_PRESETS)}")
    robot = _PRESETS[name]()
    if payload is not None:
        params = robot.params
        params.payload = payload
        robot = Robot(**{**robot.__dict__, "_params": params})
    return robot
