"""
seaic core: robot model, spatial spring, safety- and energy-aware impedance controller, monitor
"""
from __future__ import annotations
import builtins
import collections.abc
import numpy
import numpy.typing
import os
import typing
__all__: list[str] = ['BodyRegion', 'ContactParams', 'ContactParamsSnapshot', 'ContactReaction', 'Controller', 'ControllerParams', 'ControllerParamsSnapshot', 'EnergyMonitor', 'EnergyVerdict', 'Error', 'Fault', 'FileNotFoundError', 'InvalidParameter', 'InvalidParameterError', 'Iso15066Limits', 'LWR4_BASE_LINK', 'LWR4_TIP_LINK', 'ModelError', 'MonitorConfig', 'MonitorConfigSnapshot', 'MonitorReport', 'OneDofController', 'OneDofParams', 'OneDofParamsSnapshot', 'OneDofTelemetry', 'Payload', 'PowerVerdict', 'RobotModel', 'SpatialSpring', 'StepStatus', 'TankPolicy', 'Telemetry', 'ViolationRecord', 'Zone', 'episode_result_fields', 'episode_spec_fields', 'invariants_check_energy', 'invariants_check_power', 'invariants_exceeds', 'invariants_tank_balance_error', 'invariants_tank_ledger_error', 'invariants_tolerance', 'iso15066_contact_force', 'iso15066_limits_for', 'iso15066_max_relative_speed', 'iso15066_permissible_force', 'iso15066_reduced_mass', 'iso15066_region', 'iso15066_table', 'iso15066_transferred_energy_limit', 'lwr4_drive_inertia', 'lwr4_elbow_low', 'lwr4_paper_reference', 'run_episode', 'run_episode_trace']
class Error(RuntimeError):
    """
    Base of every error seaic raises.
    """
class ModelError(Error, ValueError):
    """
    A robot description is malformed or cannot be modelled.
    """
class InvalidParameter(Error, ValueError):
    """
    A parameter or argument is out of range or has the wrong size; .parameter names it.
    """
class BodyRegion:
    """
    One body region of ISO/TS 15066 (Annex A): permissible quasi-static pressure p_qs (N/cm^2) and force F_qs (N),
    effective spring constant k (N/mm), effective mass m_H (kg), and the factor of the permissible transient
    force over F_qs (2; 1 where transient contact is not permitted). Immutable; picklable.
    """
    def __eq__(self, arg0: typing.Any) -> typing.Any:
        ...
    def __getstate__(self) -> tuple[str, float, float, float, float, float]:
        ...
    def __hash__(self) -> int:
        ...
    def __init__(self, name: str, *, p_qs: float, F_qs: float, k: float, m_H: float, transient_factor: float = 2.0) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def F_qs(self) -> float:
        """
        N
        """
    @property
    def k(self) -> float:
        """
        N/mm
        """
    @property
    def m_H(self) -> float:
        """
        kg
        """
    @property
    def name(self) -> str:
        ...
    @property
    def p_qs(self) -> float:
        """
        N/cm^2
        """
    @property
    def transient_factor(self) -> float:
        ...
class Iso15066Limits:
    """
    E_max and P_max suggested for one body region, and why (report).
    """
    def __str__(self) -> str:
        ...
    @property
    def E_max(self) -> float:
        """
        J
        """
    @property
    def P_max(self) -> float:
        """
        W
        """
    @property
    def clamping_energy_limit(self) -> float:
        """
        F_qs^2 / (2 k_max(K_t)), J
        """
    @property
    def clamping_force_bound(self) -> float:
        """
        sqrt(2 k_max E_max), N
        """
    @property
    def max_relative_speed(self) -> float:
        """
        m/s
        """
    @property
    def permissible_quasi_static_force(self) -> float:
        """
        N
        """
    @property
    def permissible_transient_force(self) -> float:
        """
        N
        """
    @property
    def report(self) -> str:
        ...
    @property
    def robot_effective_mass(self) -> float:
        """
        kg
        """
    @property
    def speed_at_E_max(self) -> float:
        """
        m/s
        """
    @property
    def transient_energy_limit(self) -> float:
        """
        F_t^2 / (2k), J
        """
class RobotModel:
    """
    A serial chain of a URDF robot between a base link and a tip link (KDL chain loaded through urdfdom).
    
    Immutable once loaded. Frames: poses, Jacobians and wrenches are in the base link frame; the tip frame is
    the URDF frame of the tip link. Units: m, kg, rad, s, N, N m. Every array argument must have the size
    `dof`; a wrong size raises seaic.InvalidParameter (a ValueError) naming the argument and both sizes, a
    non-numeric array raises TypeError. Picklable.
    """
    @staticmethod
    def from_urdf_file(path: str | os.PathLike[str], base_link: str, tip_link: str, gravity: numpy.typing.ArrayLike = (0.0, 0.0, -9.81), *, locked_joints: dict[str, float] | None = None, repair_inertia: bool = False, tool: numpy.typing.ArrayLike | None = None, armature: numpy.typing.ArrayLike | None = None) -> RobotModel:
        """
        Load the chain base_link -> tip_link from a URDF file (str or os.PathLike).
        
        Raises seaic.FileNotFoundError (missing, unreadable or a directory), seaic.ModelError listing every problem (element, attribute, text), seaic.InvalidParameter for a path with a NUL character or a bad option.
        
        gravity: m/s^2 in the base frame. locked_joints: {name: position} for movable joints below the tip (others are locked at 0 clamped into their limits); the tree below the tip is lumped into the tip body (lumped_links, locked_joints; a UserWarning says so). repair_inertia: replace non-physical tensors by the nearest physical ones (listed in repairs). tool: 4x4 transform of the tool centre point from the tip link. armature: the drives' reflected rotor inertia per joint, kg m^2.
        """
    @staticmethod
    def from_urdf_string(xml: str, base_link: str, tip_link: str, gravity: numpy.typing.ArrayLike = (0.0, 0.0, -9.81), *, locked_joints: dict[str, float] | None = None, repair_inertia: bool = False, tool: numpy.typing.ArrayLike | None = None, armature: numpy.typing.ArrayLike | None = None) -> RobotModel:
        """
        Load the chain base_link -> tip_link from a URDF document in a string. Raises seaic.ModelError, seaic.InvalidParameter.
        
        gravity: m/s^2 in the base frame. locked_joints: {name: position} for movable joints below the tip (others are locked at 0 clamped into their limits); the tree below the tip is lumped into the tip body (lumped_links, locked_joints; a UserWarning says so). repair_inertia: replace non-physical tensors by the nearest physical ones (listed in repairs). tool: 4x4 transform of the tool centre point from the tip link. armature: the drives' reflected rotor inertia per joint, kg m^2.
        """
    def __copy__(self) -> RobotModel:
        ...
    def __deepcopy__(self, memo: dict) -> RobotModel:
        ...
    def __getstate__(self) -> tuple:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def coriolis_torques(self, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        C(q, qd) qd: Coriolis and centrifugal torques (n,), N m (the vector, not C).
        """
    def forward_kinematics(self, q: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        Tip pose H_t^0 (4x4 homogeneous transform, base frame) at q (rad, m).
        """
    def frame_names(self) -> list[str]:
        """
        The links link_pose() and a Zone's frames can name: the chain's links below the base, base to tip, the lumped links, then 'tcp' if the model has a tool.
        """
    def gravity_torques(self, q: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        G(q): the joint torques that hold the arm still against gravity (n,), N m.
        """
    def jacobian(self, q: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Geometric Jacobian (6 x n): rows [linear; angular], base frame, reference point at the tip origin.
        """
    def link_point_jacobian(self, q: numpy.typing.ArrayLike, link: str, offset: typing.Any = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Translational Jacobian (3 x n, base frame) of the point at offset (m, in the link's frame; default its origin) carried by link, at q.
        """
    def link_pose(self, q: numpy.typing.ArrayLike, link: str) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        Pose of a link's frame (4x4, base frame) at q; link: one of frame_names(). Raises seaic.InvalidParameter naming an unknown link (or the base) and listing the known ones.
        """
    def mass_matrix(self, q: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Joint-space mass matrix M(q) + diag(armature) (n x n), kg m^2.
        """
    def reflected_mass(self, q: numpy.typing.ArrayLike, u: numpy.typing.ArrayLike) -> float:
        """
        Reflected mass at the tip origin along u (base frame, normalised), 1 / (u^T J_v M^-1 J_v^T u), kg (M with the armature); 0 if the arm cannot move along u.
        """
    def with_armature(self, armature: numpy.typing.ArrayLike) -> RobotModel:
        """
        A copy whose joints carry the drives' reflected rotor inertia (n values, kg m^2, >= 0): M(q) gains diag(armature).
        """
    def with_tool(self, tool: numpy.typing.ArrayLike) -> RobotModel:
        """
        A copy whose tool centre point is at `tool` (4x4) from the tip link.
        """
    @property
    def armature(self) -> numpy.ndarray:
        """
        reflected rotor inertia per joint, kg m^2 (n,)
        """
    @property
    def base_link(self) -> str:
        ...
    @property
    def dof(self) -> int:
        """
        Number of movable joints n.
        """
    @property
    def effort_limits(self) -> numpy.ndarray:
        """
        N m or N (n,), 0 where the URDF gives none
        """
    @property
    def gravity(self) -> numpy.ndarray:
        """
        m/s^2, base frame (3,)
        """
    @property
    def joint_names(self) -> list[str]:
        """
        Movable joints, base to tip.
        """
    @property
    def locked_joints(self) -> list[tuple[str, float]]:
        """
        movable joints below the tip, locked: (name, position) pairs
        """
    @property
    def lower_limits(self) -> numpy.ndarray:
        """
        rad or m (n,)
        """
    @property
    def lumped_links(self) -> list[str]:
        """
        links below the tip lumped into the tip body
        """
    @property
    def repairs(self) -> list[str]:
        """
        what repair_inertia changed
        """
    @property
    def tip_link(self) -> str:
        ...
    @property
    def tool(self) -> numpy.ndarray:
        """
        the tool centre point from the tip link (4x4)
        """
    @property
    def upper_limits(self) -> numpy.ndarray:
        """
        rad or m (n,)
        """
    @property
    def velocity_limits(self) -> numpy.ndarray:
        """
        rad/s or m/s (n,), 0 where the URDF gives none
        """
class SpatialSpring:
    """
    The geometric spatial spring on SE(3) (paper eqs. 7-11, 16-17 with the corrections of docs/controller.md).
    
    H_tv = inv(H_v0) @ H_t0 is the tip in the virtual frame; wrench() is [moment; force] on the manipulator in tip
    coordinates (the paper's order), energy() in J (0 at H_tv = I).
    """
    def __init__(self, *, K_o: numpy.typing.ArrayLike, K_t: numpy.typing.ArrayLike, K_c: numpy.typing.ArrayLike) -> None:
        """
        Rotational (N m/rad), translational (N/m) and coupling stiffness, 3x3 symmetric.
        """
    def at_rotational_saddle(self, H_tv: numpy.typing.ArrayLike, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> bool:
        """
        True where the rotation error is pi about an eigenvector of G_o: no moment, an unstable equilibrium.
        """
    def energy(self, H_tv: numpy.typing.ArrayLike) -> float:
        """
        V(H_tv), J. Raises InvalidParameter for a non-rigid H_tv.
        """
    def wrench(self, H_tv: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        W^t = [m; f] (6,), N m and N, tip coordinates. Raises InvalidParameter for a non-rigid H_tv.
        """
    @property
    def G_c(self) -> numpy.ndarray:
        """
        co-stiffness tr(K_c)/2 I - K_c
        """
    @property
    def G_o(self) -> numpy.ndarray:
        """
        co-stiffness tr(K_o)/2 I - K_o
        """
    @property
    def G_t(self) -> numpy.ndarray:
        """
        co-stiffness tr(K_t)/2 I - K_t
        """
class Payload:
    """
    A rigid payload at the tip: mass (kg), centre of mass in the tip frame (m), inertia about it in the tip frame's axes (kg m^2).
    """
    def __getstate__(self) -> tuple[float, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]]:
        ...
    def __init__(self, *, mass: float = 0.0, com: numpy.typing.ArrayLike | None = None, inertia: numpy.typing.ArrayLike | None = None) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def com(self) -> numpy.ndarray:
        """
        m, tip frame (3,)
        """
    @property
    def inertia(self) -> numpy.ndarray:
        """
        kg m^2 about the CoM (3x3)
        """
    @property
    def mass(self) -> float:
        """
        kg
        """
class Zone:
    """
    A region of base coordinates the TCP (or the points listed instead, offsets in the tip frame, m) and the origins of
    the links listed in frames (RobotModel.frame_names(): a link of the chain or one lumped into it, such as a hand or
    a finger) must stay in, with a barrier of width margin (m) inside its boundary: Zone.half_space(normal, point)
    allows (x - point) . normal >= 0, Zone.box(lower, upper) allows lower <= x <= upper. Give them to
    ControllerParams(zones=[...]); the frames are checked against the model when a Controller takes the params.
    """
    class Shape:
        """
        Members:
        
          half_space
        
          box
        """
        __members__: typing.ClassVar[dict[str, Zone.Shape]]
        box: typing.ClassVar[Zone.Shape]
        half_space: typing.ClassVar[Zone.Shape]
        @typing.overload
        def __eq__(self, other: Zone.Shape) -> bool:
            ...
        @typing.overload
        def __eq__(self, other: typing.Any) -> bool:
            ...
        def __getstate__(self) -> int:
            ...
        def __hash__(self) -> int:
            ...
        def __index__(self) -> int:
            ...
        def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __int__(self) -> int:
            ...
        @typing.overload
        def __ne__(self, other: Zone.Shape) -> bool:
            ...
        @typing.overload
        def __ne__(self, other: typing.Any) -> bool:
            ...
        def __repr__(self) -> str:
            ...
        def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
            ...
        def __str__(self) -> str:
            ...
        @property
        def name(self) -> str:
            ...
        @property
        def value(self) -> int:
            ...
    @staticmethod
    def box(lower: numpy.typing.ArrayLike, upper: numpy.typing.ArrayLike, margin: float = 0.05, points: typing.Any | None = None, frames: typing.Any | None = None) -> Zone:
        """
        The box lower <= x <= upper (base coordinates, m; wider than 2 margin on every axis); points and frames as for half_space.
        """
    @staticmethod
    def half_space(normal: numpy.typing.ArrayLike, point: numpy.typing.ArrayLike, margin: float = 0.05, points: typing.Any | None = None, frames: typing.Any | None = None) -> Zone:
        """
        The half space (x - point) . normal >= 0 (base coordinates, m); points: tip-frame offsets that replace the TCP; frames: link names whose frame origins it holds as well. Raises seaic.InvalidParameter.
        """
    def __getstate__(self) -> tuple[int, typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], float, list, typing.Any]:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def frames(self) -> tuple:
        """
        the links whose frame origins the zone holds as well (names)
        """
    @property
    def lower(self) -> numpy.ndarray:
        ...
    @property
    def margin(self) -> float:
        """
        m
        """
    @property
    def normal(self) -> numpy.ndarray:
        ...
    @property
    def point(self) -> numpy.ndarray:
        ...
    @property
    def points(self) -> tuple:
        ...
    @property
    def shape(self) -> Zone.Shape:
        ...
    @property
    def upper(self) -> numpy.ndarray:
        ...
class TankPolicy:
    """
    How the arm's energy tanks are organised (ControllerParams.tank_policy).
    
    Members:
    
      per_joint : One tank per joint, law (28) (the paper).
    
      shared : One reservoir for the arm: no energy stranded in a still joint.
    
      budgeted : Per-joint tanks topped up from tank_budget at tank_refill_power at most.
    """
    __members__: typing.ClassVar[dict[str, TankPolicy]]
    budgeted: typing.ClassVar[TankPolicy]
    per_joint: typing.ClassVar[TankPolicy]
    shared: typing.ClassVar[TankPolicy]
    @typing.overload
    def __eq__(self, other: TankPolicy) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TankPolicy) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ContactReaction:
    """
    What the controller does on a detected contact.
    
    Members:
    
      none : Report only.
    
      lower_limits : contact_E_max, contact_P_max while in contact.
    
      retract : Back off by retract_distance along the estimated force.
    
      stop : Reference frozen, spring released: damping only.
    """
    __members__: typing.ClassVar[dict[str, ContactReaction]]
    lower_limits: typing.ClassVar[ContactReaction]
    none: typing.ClassVar[ContactReaction]
    retract: typing.ClassVar[ContactReaction]
    stop: typing.ClassVar[ContactReaction]
    @typing.overload
    def __eq__(self, other: ContactReaction) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ContactReaction) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ContactParams:
    """
    Contact estimation, detection and reaction (ControllerParams.contact), keyword arguments only.
    """
    _field_types: typing.ClassVar[dict] = {'observer_gain': 'float', 'wrench_damping': 'float', 'torque_threshold': 'numpy.typing.ArrayLike | None', 'force_threshold': 'float | None', 'release_ratio': 'float', 'reaction': 'ContactReaction', 'contact_E_max': 'float', 'contact_P_max': 'float', 'retract_distance': 'float', 'payload_threshold': 'float | None', 'rest_speed': 'float', 'payload_settle_time': 'float'}
    def __copy__(self) -> ContactParams:
        ...
    def __deepcopy__(self, memo: dict) -> ContactParams:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, observer_gain: float | None = None, wrench_damping: float | None = None, torque_threshold: numpy.typing.ArrayLike | None = None, force_threshold: float | None = None, release_ratio: float | None = None, reaction: ContactReaction | None = None, contact_E_max: float | None = None, contact_P_max: float | None = None, retract_distance: float | None = None, payload_threshold: float | None = None, rest_speed: float | None = None, payload_settle_time: float | None = None) -> None:
        """
        Defaults, then each given field (None keeps the default).
        """
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> ContactParams:
        """
        An independent copy.
        """
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex, E_max: typing.SupportsFloat | typing.SupportsIndex = 1.0, P_max: typing.SupportsFloat | typing.SupportsIndex = 2.0, period: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> None:
        """
        Checks every field.
        """
    @property
    def contact_E_max(self) -> float:
        """
        lower_limits: E_max while in contact, J (0 < it <= E_max).
        """
    @contact_E_max.setter
    def contact_E_max(self, arg1: float) -> None:
        ...
    @property
    def contact_P_max(self) -> float:
        """
        lower_limits: P_max while in contact, W (0 < it <= P_max).
        """
    @contact_P_max.setter
    def contact_P_max(self, arg1: float) -> None:
        ...
    @property
    def force_threshold(self) -> float | None:
        """
        Detection on the estimated TCP force |f_ext|, N (> 0), or None.
        """
    @force_threshold.setter
    def force_threshold(self, arg1: float | None) -> None:
        ...
    @property
    def observer_gain(self) -> float:
        """
        Momentum observer gain K_O, 1/s (>= 0; 0: no estimation; K_O period <= 1): time constant 1/K_O.
        """
    @observer_gain.setter
    def observer_gain(self, arg1: float) -> None:
        ...
    @property
    def payload_settle_time(self) -> float:
        """
        How long at rest before the payload check reports, s (>= 0).
        """
    @payload_settle_time.setter
    def payload_settle_time(self, arg1: float) -> None:
        ...
    @property
    def payload_threshold(self) -> float | None:
        """
        Payload check: |payload_error_N| at rest beyond this, N (> 0), sets payload_mismatch; None.
        """
    @payload_threshold.setter
    def payload_threshold(self, arg1: float | None) -> None:
        ...
    @property
    def reaction(self) -> ContactReaction:
        """
        ContactReaction.none, lower_limits, retract or stop (or its name).
        """
    @reaction.setter
    def reaction(self, arg1: ContactReaction) -> None:
        ...
    @property
    def release_ratio(self) -> float:
        """
        Hysteresis: released below this fraction of every threshold, (0, 1).
        """
    @release_ratio.setter
    def release_ratio(self, arg1: float) -> None:
        ...
    @property
    def rest_speed(self) -> float:
        """
        The tip counts as at rest below this speed, m/s (> 0).
        """
    @rest_speed.setter
    def rest_speed(self, arg1: float) -> None:
        ...
    @property
    def retract_distance(self) -> float:
        """
        retract: how far the reference backs off along the estimated force, m (> 0).
        """
    @retract_distance.setter
    def retract_distance(self, arg1: float) -> None:
        ...
    @property
    def torque_threshold(self) -> numpy.typing.ArrayLike | None:
        """
        Detection on |tau_ext| per joint, N m (n values, > 0), or None.
        """
    @torque_threshold.setter
    def torque_threshold(self, arg1: numpy.typing.ArrayLike | None) -> None:
        ...
    @property
    def wrench_damping(self) -> float:
        """
        Damping mu of the TCP wrench's pseudo-inverse (J J^T + mu^2 I)^-1 J (> 0).
        """
    @wrench_damping.setter
    def wrench_damping(self, arg1: float) -> None:
        ...
class ContactParamsSnapshot:
    """
    A read-only snapshot of ContactParams (Controller.params): copy() gives an editable ContactParams to pass to set_params().
    """
    _field_types: typing.ClassVar[dict] = {'observer_gain': 'float', 'wrench_damping': 'float', 'torque_threshold': 'numpy.typing.ArrayLike | None', 'force_threshold': 'float | None', 'release_ratio': 'float', 'reaction': 'ContactReaction', 'contact_E_max': 'float', 'contact_P_max': 'float', 'retract_distance': 'float', 'payload_threshold': 'float | None', 'rest_speed': 'float', 'payload_settle_time': 'float'}
    def __getstate__(self) -> dict:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> ContactParams:
        """
        An editable ContactParams.
        """
    @property
    def contact_E_max(self) -> float:
        """
        lower_limits: E_max while in contact, J (0 < it <= E_max).
        """
    @property
    def contact_P_max(self) -> float:
        """
        lower_limits: P_max while in contact, W (0 < it <= P_max).
        """
    @property
    def force_threshold(self) -> float | None:
        """
        Detection on the estimated TCP force |f_ext|, N (> 0), or None.
        """
    @property
    def observer_gain(self) -> float:
        """
        Momentum observer gain K_O, 1/s (>= 0; 0: no estimation; K_O period <= 1): time constant 1/K_O.
        """
    @property
    def payload_settle_time(self) -> float:
        """
        How long at rest before the payload check reports, s (>= 0).
        """
    @property
    def payload_threshold(self) -> float | None:
        """
        Payload check: |payload_error_N| at rest beyond this, N (> 0), sets payload_mismatch; None.
        """
    @property
    def reaction(self) -> ContactReaction:
        """
        ContactReaction.none, lower_limits, retract or stop (or its name).
        """
    @property
    def release_ratio(self) -> float:
        """
        Hysteresis: released below this fraction of every threshold, (0, 1).
        """
    @property
    def rest_speed(self) -> float:
        """
        The tip counts as at rest below this speed, m/s (> 0).
        """
    @property
    def retract_distance(self) -> float:
        """
        retract: how far the reference backs off along the estimated force, m (> 0).
        """
    @property
    def torque_threshold(self) -> numpy.typing.ArrayLike | None:
        """
        Detection on |tau_ext| per joint, N m (n values, > 0), or None.
        """
    @property
    def wrench_damping(self) -> float:
        """
        Damping mu of the TCP wrench's pseudo-inverse (J J^T + mu^2 I)^-1 J (> 0).
        """
class ControllerParams:
    """
    Gains, limits and tank settings of seaic.Controller (keyword arguments only). Defaults: the paper's Section V
    values (K_t = 1000 I N/m, K_o = 100 I N m/rad, K_c = 0, E_max = 1 J, P_max = 2 W, tanks at 12 J), except B,
    which must be set (n x n, N m s/rad), e.g. ControllerParams(B=50*np.eye(7)) or ControllerParams.paper(7).
    Array fields read back as read-only arrays: assign a new array to change one. Invalid values raise
    seaic.InvalidParameter (a ValueError; .parameter names the field) in validate() and when a Controller is built or
    given them; a wrong type (a bool for a number, a complex array) raises TypeError at once.
    """
    _field_types: typing.ClassVar[dict] = {'K_t': 'numpy.typing.ArrayLike', 'K_o': 'numpy.typing.ArrayLike', 'K_c': 'numpy.typing.ArrayLike', 'B': 'numpy.typing.ArrayLike', 'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tanks': 'bool', 'gravity_compensation': 'bool', 'tank_initial_energy': 'numpy.typing.ArrayLike', 'tank_epsilon': 'float', 'tank_max_energy': 'float | None', 'tank_policy': 'TankPolicy', 'tank_budget': 'float', 'tank_refill_power': 'float', 'task_energy_window': 'float', 'period': 'float', 'torque_limit': 'numpy.typing.ArrayLike | None', 'torque_rate_limit': 'float | None', 'damping_bound': 'float', 'armature_certainty': 'float', 'inertia_mismatch_tolerance': 'float', 'overdraft_tolerance': 'float', 'position_noise': 'float', 'velocity_noise': 'float', 'kinetic_energy_includes_armature': 'bool', 'K_q': 'numpy.typing.ArrayLike | None', 'q_rest': 'numpy.typing.ArrayLike | None', 'payload': 'Payload', 'body_region': 'BodyRegion | None', 'contact': 'ContactParams | ContactParamsSnapshot', 'wrench_feedforward': 'numpy.typing.ArrayLike', 'joint_limit_margin': 'float', 'zones': 'list[Zone]', 'tcp_speed_limit': 'float | None', 'stop_rest_speed': 'float'}
    @staticmethod
    def paper(dof: typing.SupportsInt | typing.SupportsIndex) -> ControllerParams:
        """
        The paper's Section V parameters for dof joints, B = 50 I.
        """
    def __copy__(self) -> ControllerParams:
        ...
    def __deepcopy__(self, memo: dict) -> ControllerParams:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, K_t: numpy.typing.ArrayLike | None = None, K_o: numpy.typing.ArrayLike | None = None, K_c: numpy.typing.ArrayLike | None = None, B: numpy.typing.ArrayLike | None = None, E_max: float | None = None, P_max: float | None = None, energy_limit: bool | None = None, power_limit: bool | None = None, tanks: bool | None = None, gravity_compensation: bool | None = None, tank_initial_energy: numpy.typing.ArrayLike | None = None, tank_epsilon: float | None = None, tank_max_energy: float | None = None, tank_policy: TankPolicy | None = None, tank_budget: float | None = None, tank_refill_power: float | None = None, task_energy_window: float | None = None, period: float | None = None, torque_limit: numpy.typing.ArrayLike | None = None, torque_rate_limit: float | None = None, damping_bound: float | None = None, armature_certainty: float | None = None, inertia_mismatch_tolerance: float | None = None, overdraft_tolerance: float | None = None, position_noise: float | None = None, velocity_noise: float | None = None, kinetic_energy_includes_armature: bool | None = None, K_q: numpy.typing.ArrayLike | None = None, q_rest: numpy.typing.ArrayLike | None = None, payload: Payload | None = None, body_region: BodyRegion | None = None, contact: ContactParams | ContactParamsSnapshot | None = None, wrench_feedforward: numpy.typing.ArrayLike | None = None, joint_limit_margin: float | None = None, zones: list[Zone] | None = None, tcp_speed_limit: float | None = None, stop_rest_speed: float | None = None) -> None:
        """
        Defaults, then each given field (None keeps the default).
        """
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> ControllerParams:
        """
        An independent copy.
        """
    @typing.overload
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Checks every field for a robot with dof joints.
        """
    @typing.overload
    def validate(self, model: RobotModel) -> None:
        """
        Checks every field for this robot model, joint_limit_margin against its ranges and torque limits too.
        """
    @property
    def B(self) -> numpy.typing.ArrayLike:
        """
        Initial joint damping B, N m s/rad (n x n, SPD); beta scales it up (eq. 23).
        """
    @B.setter
    def B(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def E_max(self) -> float:
        """
        Energy limit, J (> 0): kinetic plus spring energy is capped here by lambda (eq. 19).
        """
    @E_max.setter
    def E_max(self, arg1: float) -> None:
        ...
    @property
    def K_c(self) -> numpy.typing.ArrayLike:
        """
        Coupling stiffness K_c, N/rad (3x3, symmetric; [[K_o, K_c], [K_c^T, K_t]] positive definite).
        """
    @K_c.setter
    def K_c(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def K_o(self) -> numpy.typing.ArrayLike:
        """
        Rotational stiffness K_o, N m/rad (3x3, SPD; its eigenvalues obey the triangle inequality).
        """
    @K_o.setter
    def K_o(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def K_q(self) -> numpy.typing.ArrayLike | None:
        """
        Posture stiffness K_q, N m/rad (n x n, symmetric PSD), or None: part of the spring energy, scaled by lambda, paid from the tanks; holds a redundant arm's null space.
        """
    @K_q.setter
    def K_q(self, arg1: numpy.typing.ArrayLike | None) -> None:
        ...
    @property
    def K_t(self) -> numpy.typing.ArrayLike:
        """
        Translational stiffness K_t at the set point, N/m (3x3, symmetric positive definite).
        """
    @K_t.setter
    def K_t(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def P_max(self) -> float:
        """
        Power limit, W (> 0): the power of spring plus damping is capped here by beta (eq. 22).
        """
    @P_max.setter
    def P_max(self, arg1: float) -> None:
        ...
    @property
    def armature_certainty(self) -> float:
        """
        Share of the model's armature the damping bound and tank guard count on, [0, 1] (1: trust it).
        """
    @armature_certainty.setter
    def armature_certainty(self, arg1: float) -> None:
        ...
    @property
    def body_region(self) -> BodyRegion | None:
        """
        The ISO/TS 15066 body region the collision telemetry is computed for (seaic.iso15066.region), or None: the robot alone.
        """
    @body_region.setter
    def body_region(self, arg1: BodyRegion | None) -> None:
        ...
    @property
    def contact(self) -> ContactParams | ContactParamsSnapshot:
        """
        Contact awareness (seaic.ContactParams): the observer, detection and reaction. Reads back read-only: assign a new ContactParams (p.contact = seaic.ContactParams(...)) to change it.
        """
    @contact.setter
    def contact(self, arg1: ContactParams | ContactParamsSnapshot) -> None:
        ...
    @property
    def damping_bound(self) -> float:
        """
        Sampled-data damping bound, (0, 2]: no damping mode beyond bound/period on M(q).
        """
    @damping_bound.setter
    def damping_bound(self, arg1: float) -> None:
        ...
    @property
    def energy_limit(self) -> bool:
        """
        Scale the spring with lambda.
        """
    @energy_limit.setter
    def energy_limit(self, arg1: bool) -> None:
        ...
    @property
    def gravity_compensation(self) -> bool:
        """
        Add G(q) to the output (not paid from the tanks).
        """
    @gravity_compensation.setter
    def gravity_compensation(self, arg1: bool) -> None:
        ...
    @property
    def inertia_mismatch_tolerance(self) -> float:
        """
        Work beyond the declared plant's most in one period before the links-only fallback, J (>= 0).
        """
    @inertia_mismatch_tolerance.setter
    def inertia_mismatch_tolerance(self, arg1: float) -> None:
        ...
    @property
    def joint_limit_margin(self) -> float:
        """
        Joint ranges: a barrier this wide (rad or m) inside each finite limit of the model, 0: off. Its energy is part of what E_max bounds; it acts with empty tanks and never pushes a joint outward.
        """
    @joint_limit_margin.setter
    def joint_limit_margin(self, arg1: float) -> None:
        ...
    @property
    def kinetic_energy_includes_armature(self) -> bool:
        """
        T_k with the model's armature (True) or the links only (False).
        """
    @kinetic_energy_includes_armature.setter
    def kinetic_energy_includes_armature(self, arg1: bool) -> None:
        ...
    @property
    def overdraft_tolerance(self) -> float:
        """
        Largest total tank deficit tolerated before the energy_overdraft fault, J.
        """
    @overdraft_tolerance.setter
    def overdraft_tolerance(self, arg1: float) -> None:
        ...
    @property
    def payload(self) -> Payload:
        """
        A payload at the tip beyond the model's (seaic.Payload), applied through the same lock-free path.
        """
    @payload.setter
    def payload(self, arg1: Payload) -> None:
        ...
    @property
    def period(self) -> float:
        """
        Nominal control period, s (> 0): tank guard, rate limit, sampled-data damping bound.
        """
    @period.setter
    def period(self, arg1: float) -> None:
        ...
    @property
    def position_noise(self) -> float:
        """
        Largest error of a measured joint position, rad (0..1): the tank guard's margin for noise.
        """
    @position_noise.setter
    def position_noise(self, arg1: float) -> None:
        ...
    @property
    def power_limit(self) -> bool:
        """
        Scale the damping with beta.
        """
    @power_limit.setter
    def power_limit(self, arg1: bool) -> None:
        ...
    @property
    def q_rest(self) -> numpy.typing.ArrayLike | None:
        """
        The posture's rest configuration, rad (n,), or None: the q given to reset().
        """
    @q_rest.setter
    def q_rest(self, arg1: numpy.typing.ArrayLike | None) -> None:
        ...
    @property
    def stop_rest_speed(self) -> float:
        """
        TCP speed below which a protective stop counts the arm at rest, m/s (> 0).
        """
    @stop_rest_speed.setter
    def stop_rest_speed(self, arg1: float) -> None:
        ...
    @property
    def tank_budget(self) -> float:
        """
        Energy budget of a run under TankPolicy.budgeted, J (>= 0): what the tanks may be topped up with.
        """
    @tank_budget.setter
    def tank_budget(self, arg1: float) -> None:
        ...
    @property
    def tank_epsilon(self) -> float:
        """
        Depletion threshold epsilon, J: 0 < epsilon < every initial energy (eq. 28).
        """
    @tank_epsilon.setter
    def tank_epsilon(self, arg1: float) -> None:
        ...
    @property
    def tank_initial_energy(self) -> numpy.typing.ArrayLike:
        """
        Initial energy of each tank, J: one value for every joint, or one per joint.
        """
    @tank_initial_energy.setter
    def tank_initial_energy(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def tank_max_energy(self) -> float | None:
        """
        Upper bound of every tank, J (>= initial energy), or None (shared: n times it).
        """
    @tank_max_energy.setter
    def tank_max_energy(self, arg1: float | None) -> None:
        ...
    @property
    def tank_policy(self) -> TankPolicy:
        """
        How the tanks are organised: TankPolicy.per_joint (the paper), shared (one reservoir for the arm) or budgeted (per-joint tanks topped up from tank_budget); a name string is accepted.
        """
    @tank_policy.setter
    def tank_policy(self, arg1: TankPolicy) -> None:
        ...
    @property
    def tank_refill_power(self) -> float:
        """
        Largest refill power under TankPolicy.budgeted, W (0 < power <= P_max when budgeted).
        """
    @tank_refill_power.setter
    def tank_refill_power(self, arg1: float) -> None:
        ...
    @property
    def tanks(self) -> bool:
        """
        Pass the torque through the energy tanks (eqs. 27-29).
        """
    @tanks.setter
    def tanks(self, arg1: bool) -> None:
        ...
    @property
    def task_energy_window(self) -> float:
        """
        Window of Telemetry.task_energy_rate, s (> 0): e.g. the task's period.
        """
    @task_energy_window.setter
    def task_energy_window(self, arg1: float) -> None:
        ...
    @property
    def tcp_speed_limit(self) -> float | None:
        """
        TCP speed limit, m/s (> 0), or None: the spring and feedforward are scaled to keep to it (ISO 10218-1's reduced speed: 0.25 m/s); damping is never reduced.
        """
    @tcp_speed_limit.setter
    def tcp_speed_limit(self, arg1: float | None) -> None:
        ...
    @property
    def torque_limit(self) -> numpy.typing.ArrayLike | None:
        """
        Per-joint limit on the torque sent, N m (n values, > 0), or None.
        """
    @torque_limit.setter
    def torque_limit(self, arg1: numpy.typing.ArrayLike | None) -> None:
        ...
    @property
    def torque_rate_limit(self) -> float | None:
        """
        Limit on the rate of change of tau_o (gravity excluded), N m/s, or None.
        """
    @torque_rate_limit.setter
    def torque_rate_limit(self, arg1: float | None) -> None:
        ...
    @property
    def velocity_noise(self) -> float:
        """
        Largest error of a measured joint velocity, rad/s (0..1000): the inertia check's margin for noise.
        """
    @velocity_noise.setter
    def velocity_noise(self, arg1: float) -> None:
        ...
    @property
    def wrench_feedforward(self) -> numpy.typing.ArrayLike:
        """
        Wrench feedforward [m; f] at the tip, tip coordinates (N m, N): paid from the tanks, limited with the rest.
        """
    @wrench_feedforward.setter
    def wrench_feedforward(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def zones(self) -> list[Zone]:
        """
        Zones the TCP (and each zone's points) must stay in (seaic.Zone.half_space, Zone.box), base coordinates; reads back as a tuple.
        """
    @zones.setter
    def zones(self, arg1: list[Zone]) -> None:
        ...
class ControllerParamsSnapshot:
    """
    A read-only snapshot of ControllerParams (Controller.params): copy() gives an editable ControllerParams to pass to set_params().
    """
    _field_types: typing.ClassVar[dict] = {'K_t': 'numpy.typing.ArrayLike', 'K_o': 'numpy.typing.ArrayLike', 'K_c': 'numpy.typing.ArrayLike', 'B': 'numpy.typing.ArrayLike', 'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tanks': 'bool', 'gravity_compensation': 'bool', 'tank_initial_energy': 'numpy.typing.ArrayLike', 'tank_epsilon': 'float', 'tank_max_energy': 'float | None', 'tank_policy': 'TankPolicy', 'tank_budget': 'float', 'tank_refill_power': 'float', 'task_energy_window': 'float', 'period': 'float', 'torque_limit': 'numpy.typing.ArrayLike | None', 'torque_rate_limit': 'float | None', 'damping_bound': 'float', 'armature_certainty': 'float', 'inertia_mismatch_tolerance': 'float', 'overdraft_tolerance': 'float', 'position_noise': 'float', 'velocity_noise': 'float', 'kinetic_energy_includes_armature': 'bool', 'K_q': 'numpy.typing.ArrayLike | None', 'q_rest': 'numpy.typing.ArrayLike | None', 'payload': 'Payload', 'body_region': 'BodyRegion | None', 'contact': 'ContactParams | ContactParamsSnapshot', 'wrench_feedforward': 'numpy.typing.ArrayLike', 'joint_limit_margin': 'float', 'zones': 'list[Zone]', 'tcp_speed_limit': 'float | None', 'stop_rest_speed': 'float'}
    def __getstate__(self) -> dict:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> ControllerParams:
        """
        An editable ControllerParams.
        """
    @property
    def B(self) -> numpy.typing.ArrayLike:
        """
        Initial joint damping B, N m s/rad (n x n, SPD); beta scales it up (eq. 23).
        """
    @property
    def E_max(self) -> float:
        """
        Energy limit, J (> 0): kinetic plus spring energy is capped here by lambda (eq. 19).
        """
    @property
    def K_c(self) -> numpy.typing.ArrayLike:
        """
        Coupling stiffness K_c, N/rad (3x3, symmetric; [[K_o, K_c], [K_c^T, K_t]] positive definite).
        """
    @property
    def K_o(self) -> numpy.typing.ArrayLike:
        """
        Rotational stiffness K_o, N m/rad (3x3, SPD; its eigenvalues obey the triangle inequality).
        """
    @property
    def K_q(self) -> numpy.typing.ArrayLike | None:
        """
        Posture stiffness K_q, N m/rad (n x n, symmetric PSD), or None: part of the spring energy, scaled by lambda, paid from the tanks; holds a redundant arm's null space.
        """
    @property
    def K_t(self) -> numpy.typing.ArrayLike:
        """
        Translational stiffness K_t at the set point, N/m (3x3, symmetric positive definite).
        """
    @property
    def P_max(self) -> float:
        """
        Power limit, W (> 0): the power of spring plus damping is capped here by beta (eq. 22).
        """
    @property
    def armature_certainty(self) -> float:
        """
        Share of the model's armature the damping bound and tank guard count on, [0, 1] (1: trust it).
        """
    @property
    def body_region(self) -> BodyRegion | None:
        """
        The ISO/TS 15066 body region the collision telemetry is computed for (seaic.iso15066.region), or None: the robot alone.
        """
    @property
    def contact(self) -> ContactParams | ContactParamsSnapshot:
        """
        Contact awareness (seaic.ContactParams): the observer, detection and reaction. Reads back read-only: assign a new ContactParams (p.contact = seaic.ContactParams(...)) to change it.
        """
    @property
    def damping_bound(self) -> float:
        """
        Sampled-data damping bound, (0, 2]: no damping mode beyond bound/period on M(q).
        """
    @property
    def energy_limit(self) -> bool:
        """
        Scale the spring with lambda.
        """
    @property
    def gravity_compensation(self) -> bool:
        """
        Add G(q) to the output (not paid from the tanks).
        """
    @property
    def inertia_mismatch_tolerance(self) -> float:
        """
        Work beyond the declared plant's most in one period before the links-only fallback, J (>= 0).
        """
    @property
    def joint_limit_margin(self) -> float:
        """
        Joint ranges: a barrier this wide (rad or m) inside each finite limit of the model, 0: off. Its energy is part of what E_max bounds; it acts with empty tanks and never pushes a joint outward.
        """
    @property
    def kinetic_energy_includes_armature(self) -> bool:
        """
        T_k with the model's armature (True) or the links only (False).
        """
    @property
    def overdraft_tolerance(self) -> float:
        """
        Largest total tank deficit tolerated before the energy_overdraft fault, J.
        """
    @property
    def payload(self) -> Payload:
        """
        A payload at the tip beyond the model's (seaic.Payload), applied through the same lock-free path.
        """
    @property
    def period(self) -> float:
        """
        Nominal control period, s (> 0): tank guard, rate limit, sampled-data damping bound.
        """
    @property
    def position_noise(self) -> float:
        """
        Largest error of a measured joint position, rad (0..1): the tank guard's margin for noise.
        """
    @property
    def power_limit(self) -> bool:
        """
        Scale the damping with beta.
        """
    @property
    def q_rest(self) -> numpy.typing.ArrayLike | None:
        """
        The posture's rest configuration, rad (n,), or None: the q given to reset().
        """
    @property
    def stop_rest_speed(self) -> float:
        """
        TCP speed below which a protective stop counts the arm at rest, m/s (> 0).
        """
    @property
    def tank_budget(self) -> float:
        """
        Energy budget of a run under TankPolicy.budgeted, J (>= 0): what the tanks may be topped up with.
        """
    @property
    def tank_epsilon(self) -> float:
        """
        Depletion threshold epsilon, J: 0 < epsilon < every initial energy (eq. 28).
        """
    @property
    def tank_initial_energy(self) -> numpy.typing.ArrayLike:
        """
        Initial energy of each tank, J: one value for every joint, or one per joint.
        """
    @property
    def tank_max_energy(self) -> float | None:
        """
        Upper bound of every tank, J (>= initial energy), or None (shared: n times it).
        """
    @property
    def tank_policy(self) -> TankPolicy:
        """
        How the tanks are organised: TankPolicy.per_joint (the paper), shared (one reservoir for the arm) or budgeted (per-joint tanks topped up from tank_budget); a name string is accepted.
        """
    @property
    def tank_refill_power(self) -> float:
        """
        Largest refill power under TankPolicy.budgeted, W (0 < power <= P_max when budgeted).
        """
    @property
    def tanks(self) -> bool:
        """
        Pass the torque through the energy tanks (eqs. 27-29).
        """
    @property
    def task_energy_window(self) -> float:
        """
        Window of Telemetry.task_energy_rate, s (> 0): e.g. the task's period.
        """
    @property
    def tcp_speed_limit(self) -> float | None:
        """
        TCP speed limit, m/s (> 0), or None: the spring and feedforward are scaled to keep to it (ISO 10218-1's reduced speed: 0.25 m/s); damping is never reduced.
        """
    @property
    def torque_limit(self) -> numpy.typing.ArrayLike | None:
        """
        Per-joint limit on the torque sent, N m (n values, > 0), or None.
        """
    @property
    def torque_rate_limit(self) -> float | None:
        """
        Limit on the rate of change of tau_o (gravity excluded), N m/s, or None.
        """
    @property
    def velocity_noise(self) -> float:
        """
        Largest error of a measured joint velocity, rad/s (0..1000): the inertia check's margin for noise.
        """
    @property
    def wrench_feedforward(self) -> numpy.typing.ArrayLike:
        """
        Wrench feedforward [m; f] at the tip, tip coordinates (N m, N): paid from the tanks, limited with the rest.
        """
    @property
    def zones(self) -> list[Zone]:
        """
        Zones the TCP (and each zone's points) must stay in (seaic.Zone.half_space, Zone.box), base coordinates; reads back as a tuple.
        """
class OneDofParams:
    """
    Parameters of OneDofController (kg, N/m, N s/m, J, W, s), keyword arguments only.
    """
    _field_types: typing.ClassVar[dict] = {'mass': 'float', 'stiffness': 'float', 'damping': 'float', 'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tank': 'bool', 'tank_initial_energy': 'float', 'tank_epsilon': 'float', 'tank_max_energy': 'float | None', 'period': 'float', 'damping_bound': 'float', 'overdraft_tolerance': 'float'}
    def __copy__(self) -> OneDofParams:
        ...
    def __deepcopy__(self, memo: dict) -> OneDofParams:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, mass: float | None = None, stiffness: float | None = None, damping: float | None = None, E_max: float | None = None, P_max: float | None = None, energy_limit: bool | None = None, power_limit: bool | None = None, tank: bool | None = None, tank_initial_energy: float | None = None, tank_epsilon: float | None = None, tank_max_energy: float | None = None, period: float | None = None, damping_bound: float | None = None, overdraft_tolerance: float | None = None) -> None:
        """
        Defaults, then each given field (None keeps the default).
        """
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> OneDofParams:
        """
        An independent copy.
        """
    def validate(self) -> None:
        """
        Checks every field.
        """
    @property
    def E_max(self) -> float:
        """
        J (> 0).
        """
    @E_max.setter
    def E_max(self, arg1: float) -> None:
        ...
    @property
    def P_max(self) -> float:
        """
        W (> 0).
        """
    @P_max.setter
    def P_max(self, arg1: float) -> None:
        ...
    @property
    def damping(self) -> float:
        """
        b0, N s/m (> 0).
        """
    @damping.setter
    def damping(self, arg1: float) -> None:
        ...
    @property
    def damping_bound(self) -> float:
        """
        Sampled-data bound on b period / m, (0, 2].
        """
    @damping_bound.setter
    def damping_bound(self, arg1: float) -> None:
        ...
    @property
    def energy_limit(self) -> bool:
        """
        Scale k (eq. 2).
        """
    @energy_limit.setter
    def energy_limit(self, arg1: bool) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        Moving mass m, kg (> 0).
        """
    @mass.setter
    def mass(self, arg1: float) -> None:
        ...
    @property
    def overdraft_tolerance(self) -> float:
        """
        J (>= 0).
        """
    @overdraft_tolerance.setter
    def overdraft_tolerance(self, arg1: float) -> None:
        ...
    @property
    def period(self) -> float:
        """
        Nominal control period, s.
        """
    @period.setter
    def period(self, arg1: float) -> None:
        ...
    @property
    def power_limit(self) -> bool:
        """
        Scale b (eq. 4).
        """
    @power_limit.setter
    def power_limit(self, arg1: bool) -> None:
        ...
    @property
    def stiffness(self) -> float:
        """
        k0, N/m (> 0).
        """
    @stiffness.setter
    def stiffness(self, arg1: float) -> None:
        ...
    @property
    def tank(self) -> bool:
        """
        Pass the force through the tank (eq. 26).
        """
    @tank.setter
    def tank(self, arg1: bool) -> None:
        ...
    @property
    def tank_epsilon(self) -> float:
        """
        J (> 0).
        """
    @tank_epsilon.setter
    def tank_epsilon(self, arg1: float) -> None:
        ...
    @property
    def tank_initial_energy(self) -> float:
        """
        J (> epsilon).
        """
    @tank_initial_energy.setter
    def tank_initial_energy(self, arg1: float) -> None:
        ...
    @property
    def tank_max_energy(self) -> float | None:
        """
        J (>= initial), or None.
        """
    @tank_max_energy.setter
    def tank_max_energy(self, arg1: float | None) -> None:
        ...
class OneDofParamsSnapshot:
    """
    A read-only snapshot of OneDofParams (Controller.params): copy() gives an editable OneDofParams to pass to set_params().
    """
    _field_types: typing.ClassVar[dict] = {'mass': 'float', 'stiffness': 'float', 'damping': 'float', 'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tank': 'bool', 'tank_initial_energy': 'float', 'tank_epsilon': 'float', 'tank_max_energy': 'float | None', 'period': 'float', 'damping_bound': 'float', 'overdraft_tolerance': 'float'}
    def __getstate__(self) -> dict:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> OneDofParams:
        """
        An editable OneDofParams.
        """
    @property
    def E_max(self) -> float:
        """
        J (> 0).
        """
    @property
    def P_max(self) -> float:
        """
        W (> 0).
        """
    @property
    def damping(self) -> float:
        """
        b0, N s/m (> 0).
        """
    @property
    def damping_bound(self) -> float:
        """
        Sampled-data bound on b period / m, (0, 2].
        """
    @property
    def energy_limit(self) -> bool:
        """
        Scale k (eq. 2).
        """
    @property
    def mass(self) -> float:
        """
        Moving mass m, kg (> 0).
        """
    @property
    def overdraft_tolerance(self) -> float:
        """
        J (>= 0).
        """
    @property
    def period(self) -> float:
        """
        Nominal control period, s.
        """
    @property
    def power_limit(self) -> bool:
        """
        Scale b (eq. 4).
        """
    @property
    def stiffness(self) -> float:
        """
        k0, N/m (> 0).
        """
    @property
    def tank(self) -> bool:
        """
        Pass the force through the tank (eq. 26).
        """
    @property
    def tank_epsilon(self) -> float:
        """
        J (> 0).
        """
    @property
    def tank_initial_energy(self) -> float:
        """
        J (> epsilon).
        """
    @property
    def tank_max_energy(self) -> float | None:
        """
        J (>= initial), or None.
        """
class Fault:
    """
    Why a step is in its fault state (latched until reset, except no_reference).
    
    Members:
    
      none
    
      nonfinite_state
    
      nonfinite_reference
    
      invalid_reference
    
      wrong_size
    
      model_failure
    
      nonfinite_output
    
      no_reference
    
      energy_overdraft
    """
    __members__: typing.ClassVar[dict[str, Fault]]
    energy_overdraft: typing.ClassVar[Fault]
    invalid_reference: typing.ClassVar[Fault]
    model_failure: typing.ClassVar[Fault]
    no_reference: typing.ClassVar[Fault]
    none: typing.ClassVar[Fault]
    nonfinite_output: typing.ClassVar[Fault]
    nonfinite_reference: typing.ClassVar[Fault]
    nonfinite_state: typing.ClassVar[Fault]
    wrong_size: typing.ClassVar[Fault]
    @typing.overload
    def __eq__(self, other: Fault) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Fault) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StepStatus:
    """
    Status flags of one step (see docs/controller.md).
    """
    @property
    def contact(self) -> bool:
        """
        a contact is detected (with hysteresis)
        """
    @property
    def contact_reaction_active(self) -> bool:
        """
        the configured reaction acts
        """
    @property
    def damping_capped(self) -> bool:
        """
        the sampled-data bound held some damping mode below beta B
        """
    @property
    def delivered_power_limited(self) -> bool:
        """
        after the tanks and output limits, joints delivering power were lowered
        """
    @property
    def energy_limit_active(self) -> bool:
        """
        lambda < 1: the spring was scaled for E_max (or P_max)
        """
    @property
    def fault(self) -> bool:
        """
        the step is in its fault state
        """
    @property
    def fault_code(self) -> Fault:
        """
        why, when fault is set
        """
    @property
    def gravity_limited(self) -> bool:
        """
        the torque limit is below |G(q)| on some joint: gravity was cut
        """
    @property
    def inertia_fallback(self) -> bool:
        """
        the step counts on the links only: a period proved the plant lighter than declared (to reset)
        """
    @property
    def joint_limit_active(self) -> bool:
        """
        a joint is inside params.joint_limit_margin of a limit
        """
    @property
    def payload_mismatch(self) -> bool:
        """
        at rest, the observer's force along gravity exceeds contact.payload_threshold
        """
    @property
    def power_limit_active(self) -> bool:
        """
        beta > 1: the damping was scaled up for P_max
        """
    @property
    def protective_stop(self) -> bool:
        """
        a protective stop is in force (until resume())
        """
    @property
    def rotational_saddle(self) -> bool:
        """
        the rotation error is pi about an eigen-axis of G_o: the spring has no moment (unstable)
        """
    @property
    def speed_limit_active(self) -> bool:
        """
        the spring was scaled to keep the TCP within tcp_speed_limit
        """
    @property
    def spring_power_limited(self) -> bool:
        """
        even the bounded damping could not hold P_max: spring scaled
        """
    @property
    def stopping(self) -> bool:
        """
        a protective stop is braking the arm, until it is at rest
        """
    @property
    def tank_depleted(self) -> numpy.ndarray:
        """
        per joint: H_n <= epsilon (eq. 28) (n,)
        """
    @property
    def tank_guard_active(self) -> bool:
        """
        a tank's foreseen draw was capped
        """
    @property
    def torque_limit_active(self) -> bool:
        """
        the output was clamped to +-torque_limit
        """
    @property
    def torque_rate_limit_active(self) -> bool:
        """
        tau_o's change was limited to torque_rate_limit
        """
    @property
    def zone_active(self) -> bool:
        """
        the TCP or a listed point is inside a zone's margin
        """
class Telemetry:
    """
    A snapshot of what one Controller step computed (J, W, N m, m, rad).
    """
    def as_dict(self) -> dict:
        """
        Every field (and status flag) in a dict, for logging.
        """
    @property
    def barrier_energy(self) -> float:
        """
        J: the joint-range and zone barriers' stored energy (in total_energy)
        """
    @property
    def budget_remaining(self) -> float:
        """
        J: what is left of params.tank_budget (budgeted)
        """
    @property
    def collision_energy(self) -> float:
        """
        J: 1/2 mu v^2 for params.body_region
        """
    @property
    def collision_force(self) -> float:
        """
        N: sqrt(2 k E), the predicted transient contact force
        """
    @property
    def contact_time(self) -> float:
        """
        s since reset when the contact in force was detected (NaN: none)
        """
    @property
    def controller_power(self) -> float:
        """
        W: P_c after scaling (21), gravity excluded, held to P_max
        """
    @property
    def damping_cap_ratio(self) -> float:
        """
        damping_power / (beta qd^T B qd) in (0, 1]: 1 when uncapped
        """
    @property
    def damping_power(self) -> float:
        """
        W: qd^T B_a qd, what the applied damping removes
        """
    @property
    def damping_scale(self) -> float:
        """
        beta >= 1 (22), on the damping applied
        """
    @property
    def damping_torque(self) -> numpy.ndarray:
        """
        N m: -B_a qd, the applied damping (n,)
        """
    @property
    def delivered_energy(self) -> float:
        """
        J: sum of tau_o(k-1) dq since reset
        """
    @property
    def delivered_power(self) -> float:
        """
        W: tau_o^T qd, what was sent less gravity compensation
        """
    @property
    def energy_scale(self) -> float:
        """
        lambda in [0, 1] (19, corrected)
        """
    @property
    def external_torque(self) -> numpy.ndarray:
        """
        N m: the momentum observer's tau_ext estimate (n,)
        """
    @property
    def external_wrench(self) -> numpy.ndarray:
        """
        The estimated external wrench [m; f] at the tip, tip coordinates, N m and N (6,)
        """
    @property
    def gravity_torque(self) -> numpy.ndarray:
        """
        N m: G(q) added to the output, within the torque limit (n,)
        """
    @property
    def inertia_mismatch_joint(self) -> int:
        """
        the joint that set off the inertia fallback, or -1
        """
    @property
    def initial_potential_energy(self) -> float:
        """
        J: V_pi, the spring energy at the initial gains (17)
        """
    @property
    def kinetic_energy(self) -> float:
        """
        J: T_k = 1/2 qd^T M(q) qd (15)
        """
    @property
    def orientation_error(self) -> float:
        """
        rad in [0, pi]: the tip's rotation from the reference
        """
    @property
    def overdraft_joint(self) -> int:
        """
        the joint overdrawn when energy_overdraft latched, or -1
        """
    @property
    def payload_error_N(self) -> float:
        """
        N: the observer's tip force along gravity, the weight carried beyond the declared payload
        """
    @property
    def position_error(self) -> float:
        """
        m: the tip's distance from the reference
        """
    @property
    def posture_energy(self) -> float:
        """
        J: lambda V_q, the posture spring's part of potential_energy
        """
    @property
    def potential_energy(self) -> float:
        """
        J: lambda V_pi, in the scaled springs (spatial and posture)
        """
    @property
    def refill_power(self) -> float:
        """
        W: this step's refill from the budget
        """
    @property
    def reflected_mass(self) -> float:
        """
        kg, along the tip's velocity (or the spring's force)
        """
    @property
    def speed_scale(self) -> float:
        """
        sigma in [0, 1]: the share of the spring the speed limit passed
        """
    @property
    def spring_wrench(self) -> numpy.ndarray:
        """
        The scaled spring's wrench [m; f] on the tip, tip coordinates (6,)
        """
    @property
    def status(self) -> StepStatus:
        ...
    @property
    def stop_distance_bound(self) -> float:
        """
        m: the most the TCP travels in a protective stop started now
        """
    @property
    def stop_time_bound(self) -> float:
        """
        s: the most a protective stop started now needs until the TCP is below params.stop_rest_speed
        """
    @property
    def tank_deficit(self) -> numpy.ndarray:
        """
        J: what each tank delivered beyond what it held since reset (n,)
        """
    @property
    def tank_energy(self) -> numpy.ndarray:
        """
        J: each tank after this step (shared: the reservoir in every entry) (n,)
        """
    @property
    def task_energy_rate(self) -> float:
        """
        W: the energy rate the task draws, over params.task_energy_window
        """
    @property
    def tip_pose(self) -> numpy.ndarray:
        """
        H_t^0, the tip's pose in the base frame (4, 4)
        """
    @property
    def tip_speed(self) -> float:
        """
        m/s: |J_v qd| at the tip origin
        """
    @property
    def torque(self) -> numpy.ndarray:
        """
        N m: what is sent, tau_o + G(q) (n,)
        """
    @property
    def torque_before_tanks(self) -> numpy.ndarray:
        """
        N m: tau_c, spring plus damping before the tanks (n,)
        """
    @property
    def total_energy(self) -> float:
        """
        J: T_k + lambda V_pi (20) + barrier_energy, held to E_max
        """
    @property
    def total_tank_deficit(self) -> float:
        """
        J: the sum of tank_deficit
        """
    @property
    def total_tank_energy(self) -> float:
        """
        J: the sum of the tanks (shared: the reservoir)
        """
    @property
    def unforeseen_work(self) -> float:
        """
        J: the last period's work beyond the most it could do on the declared plant (<= 0; NaN: none)
        """
class Controller:
    """
    The Safety- and Energy-Aware Impedance Controller (docs/controller.md has the control law).
    
    Controller(model, params); set_reference(H_v0); reset(q); step(q, qd) -> torque. step never raises for NaN/Inf
    input: it reports a latched fault in telemetry.status and returns the safe stop (gravity compensation plus
    damping). A wrong-size q or qd raises seaic.InvalidParameter, a non-numeric one TypeError.
    """
    @staticmethod
    def check_reference(H_v0: numpy.typing.ArrayLike) -> Fault:
        """
        Fault.none, or why the reference would fault.
        """
    def __init__(self, model: RobotModel, params: ControllerParams) -> None:
        """
        Raises seaic.InvalidParameter if params.validate(model.dof) fails.
        """
    def protective_stop(self, category: typing.Any = 2) -> None:
        """
        Starts a protective stop from the next step on (IEC 60204-1 category 1 or 2): the spring is dropped and the arm braked dissipatively to rest within telemetry.stop_time_bound / stop_distance_bound; then category 2 holds the stopped pose with the spring, category 1 sends gravity compensation only. In force until resume(), across reset(). Safe from any thread.
        """
    def publish_params(self, params: ControllerParams) -> None:
        """
        From another thread: validates and hands over parameters; the next step applies them whole.
        """
    def publish_reference(self, H_v0: numpy.typing.ArrayLike) -> None:
        """
        From another thread: validates (raises seaic.InvalidParameter) and hands over a reference.
        """
    def release_contact(self) -> None:
        """
        Lets a latched contact reaction (retract, stop) go: the spring pulls to the set reference again.
        """
    def reset(self, q: numpy.typing.ArrayLike) -> None:
        """
        Starts a run at q: tanks to their initial energy, fault cleared (the rate limit ramps from the last torque).
        """
    def resume(self) -> None:
        """
        Ends a protective stop from the next step on: the spring pulls to the reference again (under lambda).
        """
    def set_energy_limit(self, on: bool) -> None:
        ...
    @typing.overload
    def set_params(self, params: ControllerParams) -> None:
        """
        Replaces every parameter from the next step on (raises seaic.InvalidParameter and keeps the old ones).
        """
    @typing.overload
    def set_params(self, params: ControllerParamsSnapshot) -> None:
        ...
    def set_power_limit(self, on: bool) -> None:
        ...
    def set_reference(self, H_v0: numpy.typing.ArrayLike) -> bool:
        """
        Sets the reference H_v^0 (4x4, base frame). Returns False for a reference whose use would fault (not finite, not rigid, farther than 1e6 m); the next step then faults.
        """
    def step(self, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike) -> numpy.typing.NDArray[numpy.float64]:
        """
        One control step at the measured q (rad), qd (rad/s); returns the torque to send (n,), N m, gravity compensation included when on. Never raises for NaN/Inf: the fault is in telemetry.status. The array is new or one this controller's module returned before and nothing references any more (no allocation in a loop); a weak reference to a dropped result may therefore see it change.
        """
    def telemetry_dict(self) -> dict:
        """
        The last step's telemetry as a dict.
        """
    @property
    def budget_spent(self) -> float:
        """
        J: what the budgeted tanks received since reset
        """
    @property
    def dof(self) -> int:
        ...
    @property
    def params(self) -> ControllerParamsSnapshot:
        """
        A read-only snapshot of the parameters in force; params.copy() is editable.
        """
    @property
    def reference(self) -> numpy.ndarray:
        ...
    @property
    def tank_deficit(self) -> numpy.ndarray:
        """
        J (n,)
        """
    @property
    def tank_discarded(self) -> numpy.ndarray:
        """
        J (n,)
        """
    @property
    def tank_energy(self) -> numpy.ndarray:
        """
        J (n,)
        """
    @property
    def tank_refilled(self) -> numpy.ndarray:
        """
        J (n,): what the budget added to each tank since reset
        """
    @property
    def telemetry(self) -> Telemetry:
        """
        A snapshot of the last step.
        """
    @property
    def total_tank_energy(self) -> float:
        """
        J: the sum of the tanks (shared: the reservoir)
        """
class OneDofTelemetry:
    """
    What one OneDofController step computed (J, W, N, m).
    """
    @property
    def controller_power(self) -> float:
        ...
    @property
    def damping(self) -> float:
        ...
    @property
    def damping_capped(self) -> bool:
        ...
    @property
    def damping_scale(self) -> float:
        ...
    @property
    def delivered_energy(self) -> float:
        ...
    @property
    def energy_limit_active(self) -> bool:
        ...
    @property
    def energy_scale(self) -> float:
        ...
    @property
    def fault(self) -> bool:
        ...
    @property
    def fault_code(self) -> Fault:
        ...
    @property
    def force(self) -> float:
        ...
    @property
    def force_before_tank(self) -> float:
        ...
    @property
    def initial_potential_energy(self) -> float:
        ...
    @property
    def kinetic_energy(self) -> float:
        ...
    @property
    def potential_energy(self) -> float:
        ...
    @property
    def power_limit_active(self) -> bool:
        ...
    @property
    def stiffness(self) -> float:
        ...
    @property
    def tank_deficit(self) -> float:
        ...
    @property
    def tank_depleted(self) -> bool:
        ...
    @property
    def tank_energy(self) -> float:
        ...
    @property
    def tank_guard_active(self) -> bool:
        ...
    @property
    def total_energy(self) -> float:
        ...
class OneDofController:
    """
    The 1-DOF safety- and energy-aware impedance controller for a mass on a line (paper eqs. 1-5, 24-26), on the
    arm's safety layer and tank core. set_reference(x_d); reset(x); step(x, xd) -> force (N).
    """
    def __init__(self, params: OneDofParams) -> None:
        ...
    def reset(self, x: float) -> None:
        """
        m
        """
    def set_params(self, params: OneDofParams) -> None:
        ...
    def set_reference(self, x_d: float) -> None:
        """
        m
        """
    def step(self, x: float, xd: float) -> float:
        """
        One step at x (m), xd (m/s); returns the force, N.
        """
    @property
    def params(self) -> OneDofParamsSnapshot:
        """
        A read-only snapshot; params.copy() is editable.
        """
    @property
    def reference(self) -> float:
        ...
    @property
    def telemetry(self) -> OneDofTelemetry:
        ...
class MonitorConfig:
    """
    What the EnergyMonitor is told (keyword arguments only).
    """
    _field_types: typing.ClassVar[dict] = {'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tanks': 'bool', 'gravity_compensation': 'bool', 'kinetic_energy_includes_armature': 'bool', 'tank_initial_energy': 'numpy.typing.ArrayLike', 'tank_max_energy': 'float | None', 'tank_policy': 'TankPolicy', 'torque_limit': 'numpy.typing.ArrayLike | None', 'tank_budget': 'float', 'energy_tolerance': 'float', 'power_tolerance': 'float', 'tank_tolerance': 'float', 'payload': 'Payload'}
    @staticmethod
    @typing.overload
    def from_params(params: ControllerParams) -> MonitorConfig:
        """
        The configuration matching a controller's parameters.
        """
    @staticmethod
    @typing.overload
    def from_params(params: ControllerParamsSnapshot) -> MonitorConfig:
        ...
    def __copy__(self) -> MonitorConfig:
        ...
    def __deepcopy__(self, memo: dict) -> MonitorConfig:
        ...
    def __getstate__(self) -> dict:
        ...
    def __init__(self, *, E_max: float | None = None, P_max: float | None = None, energy_limit: bool | None = None, power_limit: bool | None = None, tanks: bool | None = None, gravity_compensation: bool | None = None, kinetic_energy_includes_armature: bool | None = None, tank_initial_energy: numpy.typing.ArrayLike | None = None, tank_max_energy: float | None = None, tank_policy: TankPolicy | None = None, torque_limit: numpy.typing.ArrayLike | None = None, tank_budget: float | None = None, energy_tolerance: float | None = None, power_tolerance: float | None = None, tank_tolerance: float | None = None, payload: Payload | None = None) -> None:
        """
        Defaults, then each given field (None keeps the default).
        """
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> MonitorConfig:
        """
        An independent copy.
        """
    def validate(self, dof: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def E_max(self) -> float:
        """
        J (> 0).
        """
    @E_max.setter
    def E_max(self, arg1: float) -> None:
        ...
    @property
    def P_max(self) -> float:
        """
        W (> 0).
        """
    @P_max.setter
    def P_max(self, arg1: float) -> None:
        ...
    @property
    def energy_limit(self) -> bool:
        """
        Check the energy (armed).
        """
    @energy_limit.setter
    def energy_limit(self, arg1: bool) -> None:
        ...
    @property
    def energy_tolerance(self) -> float:
        """
        Relative tolerance on E_max.
        """
    @energy_tolerance.setter
    def energy_tolerance(self, arg1: float) -> None:
        ...
    @property
    def gravity_compensation(self) -> bool:
        """
        The torque sent includes G(q): the monitor subtracts its own.
        """
    @gravity_compensation.setter
    def gravity_compensation(self, arg1: bool) -> None:
        ...
    @property
    def kinetic_energy_includes_armature(self) -> bool:
        """
        The kinetic energy with the model's armature.
        """
    @kinetic_energy_includes_armature.setter
    def kinetic_energy_includes_armature(self, arg1: bool) -> None:
        ...
    @property
    def payload(self) -> Payload:
        """
        A payload at the tip beyond the model's.
        """
    @payload.setter
    def payload(self, arg1: Payload) -> None:
        ...
    @property
    def power_limit(self) -> bool:
        """
        Check the delivered power (armed).
        """
    @power_limit.setter
    def power_limit(self, arg1: bool) -> None:
        ...
    @property
    def power_tolerance(self) -> float:
        """
        Relative tolerance on P_max.
        """
    @power_tolerance.setter
    def power_tolerance(self, arg1: float) -> None:
        ...
    @property
    def tank_budget(self) -> float:
        """
        J (>= 0): the budget a budgeted controller may refill its tanks from.
        """
    @tank_budget.setter
    def tank_budget(self, arg1: float) -> None:
        ...
    @property
    def tank_initial_energy(self) -> numpy.typing.ArrayLike:
        """
        J: one value for every joint, or one per joint.
        """
    @tank_initial_energy.setter
    def tank_initial_energy(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def tank_max_energy(self) -> float | None:
        """
        J, or None.
        """
    @tank_max_energy.setter
    def tank_max_energy(self, arg1: float | None) -> None:
        ...
    @property
    def tank_policy(self) -> TankPolicy:
        """
        As ControllerParams.tank_policy: one ledger per joint, one for the arm (shared), or per joint with the budget over all (budgeted).
        """
    @tank_policy.setter
    def tank_policy(self, arg1: TankPolicy) -> None:
        ...
    @property
    def tank_tolerance(self) -> float:
        """
        J: a ledger below minus this is a violation.
        """
    @tank_tolerance.setter
    def tank_tolerance(self, arg1: float) -> None:
        ...
    @property
    def tanks(self) -> bool:
        """
        Check the tank ledger.
        """
    @tanks.setter
    def tanks(self, arg1: bool) -> None:
        ...
    @property
    def torque_limit(self) -> numpy.typing.ArrayLike | None:
        """
        N m per joint, or None: the gravity compensation subtracted is then the monitor's own G within +-torque_limit (what a drive can send; as ControllerParams.torque_limit).
        """
    @torque_limit.setter
    def torque_limit(self, arg1: numpy.typing.ArrayLike | None) -> None:
        ...
class MonitorConfigSnapshot:
    """
    A read-only snapshot of MonitorConfig (Controller.params): copy() gives an editable MonitorConfig to pass to set_params().
    """
    _field_types: typing.ClassVar[dict] = {'E_max': 'float', 'P_max': 'float', 'energy_limit': 'bool', 'power_limit': 'bool', 'tanks': 'bool', 'gravity_compensation': 'bool', 'kinetic_energy_includes_armature': 'bool', 'tank_initial_energy': 'numpy.typing.ArrayLike', 'tank_max_energy': 'float | None', 'tank_policy': 'TankPolicy', 'torque_limit': 'numpy.typing.ArrayLike | None', 'tank_budget': 'float', 'energy_tolerance': 'float', 'power_tolerance': 'float', 'tank_tolerance': 'float', 'payload': 'Payload'}
    def __getstate__(self) -> dict:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def as_dict(self) -> dict:
        """
        Every field in a dict.
        """
    def copy(self) -> MonitorConfig:
        """
        An editable MonitorConfig.
        """
    @property
    def E_max(self) -> float:
        """
        J (> 0).
        """
    @property
    def P_max(self) -> float:
        """
        W (> 0).
        """
    @property
    def energy_limit(self) -> bool:
        """
        Check the energy (armed).
        """
    @property
    def energy_tolerance(self) -> float:
        """
        Relative tolerance on E_max.
        """
    @property
    def gravity_compensation(self) -> bool:
        """
        The torque sent includes G(q): the monitor subtracts its own.
        """
    @property
    def kinetic_energy_includes_armature(self) -> bool:
        """
        The kinetic energy with the model's armature.
        """
    @property
    def payload(self) -> Payload:
        """
        A payload at the tip beyond the model's.
        """
    @property
    def power_limit(self) -> bool:
        """
        Check the delivered power (armed).
        """
    @property
    def power_tolerance(self) -> float:
        """
        Relative tolerance on P_max.
        """
    @property
    def tank_budget(self) -> float:
        """
        J (>= 0): the budget a budgeted controller may refill its tanks from.
        """
    @property
    def tank_initial_energy(self) -> numpy.typing.ArrayLike:
        """
        J: one value for every joint, or one per joint.
        """
    @property
    def tank_max_energy(self) -> float | None:
        """
        J, or None.
        """
    @property
    def tank_policy(self) -> TankPolicy:
        """
        As ControllerParams.tank_policy: one ledger per joint, one for the arm (shared), or per joint with the budget over all (budgeted).
        """
    @property
    def tank_tolerance(self) -> float:
        """
        J: a ledger below minus this is a violation.
        """
    @property
    def tanks(self) -> bool:
        """
        Check the tank ledger.
        """
    @property
    def torque_limit(self) -> numpy.typing.ArrayLike | None:
        """
        N m per joint, or None: the gravity compensation subtracted is then the monitor's own G within +-torque_limit (what a drive can send; as ControllerParams.torque_limit).
        """
class ViolationRecord:
    """
    One kind of violation over a run.
    """
    @property
    def count(self) -> int:
        """
        samples in violation
        """
    @property
    def first_step(self) -> int:
        """
        sample index of the first (-1: none)
        """
    @property
    def first_time(self) -> float:
        """
        s
        """
    @property
    def worst_excess(self) -> float:
        """
        J or W over the limit
        """
    @property
    def worst_time(self) -> float:
        """
        s
        """
class MonitorReport:
    """
    What the EnergyMonitor saw since reset().
    """
    def as_dict(self) -> dict:
        ...
    @property
    def delivered_energy(self) -> float:
        ...
    @property
    def energy(self) -> ViolationRecord:
        ...
    @property
    def max_delivered_power(self) -> float:
        ...
    @property
    def max_kinetic_energy(self) -> float:
        ...
    @property
    def max_total_energy(self) -> float:
        ...
    @property
    def min_tank_ledger(self) -> float:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def power(self) -> ViolationRecord:
        ...
    @property
    def steps(self) -> int:
        ...
    @property
    def tank(self) -> ViolationRecord:
        ...
class EnergyMonitor:
    """
    An independent energy monitor: from the measured q, qd, the torque actually sent, the model and the limits
    (and the spring energy the controller reports), with its own code path (KDL's solvers), it counts each
    violation with its time: energy above E_max, delivered power above P_max, energy delivered beyond the tanks'
    initial energy plus what was returned to them. See docs/safety.md.
    """
    def __init__(self, model: RobotModel, config: MonitorConfig) -> None:
        ...
    def arm(self, energy_limit: bool, power_limit: bool) -> None:
        ...
    def mark_held(self) -> None:
        """
        The next update()'s torque is the drive's held command (a dropped cycle): its tau_o is the one computed when it was sent.
        """
    def report_dict(self) -> dict:
        ...
    def reset(self, q: numpy.typing.ArrayLike) -> None:
        ...
    def set_payload(self, payload: Payload) -> None:
        """
        A payload at the tip beyond the model's, from now on.
        """
    def update(self, t: float, q: numpy.typing.ArrayLike, qd: numpy.typing.ArrayLike, torque: numpy.typing.ArrayLike, spring_energy: float) -> bool:
        """
        One sample; returns True if it violates nothing (a wrong size counts as a violation).
        """
    @property
    def config(self) -> MonitorConfig:
        ...
    @property
    def delivered_power(self) -> float:
        ...
    @property
    def kinetic_energy(self) -> float:
        ...
    @property
    def report(self) -> MonitorReport:
        ...
    @property
    def tank_ledger(self) -> numpy.ndarray:
        ...
    @property
    def total_energy(self) -> float:
        ...
class EnergyVerdict:
    """
    One sample against the energy limit (check_energy).
    """
    def __repr__(self) -> str:
        ...
    @property
    def below_limit(self) -> bool:
        """
        T + V_b < E_max: E_tot is held to E_max
        """
    @property
    def energy_excess(self) -> float:
        """
        (E_tot - E_max) / E_max, or -inf
        """
    @property
    def injected_power(self) -> float:
        """
        tau_o^T qd at the limit, W, or -inf
        """
    @property
    def ok(self) -> bool:
        ...
class PowerVerdict:
    """
    One sample against the power limit (check_power).
    """
    def __repr__(self) -> str:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def power_excess(self) -> float:
        """
        (P - P_max) / P_max
        """
class FileNotFoundError(Error, builtins.FileNotFoundError):
    """
    A file does not exist, cannot be read, or is not a regular file.
    """
def episode_result_fields() -> list:
    """
    The result row's fields in order (seaic.campaign.COLUMNS without the episode id and the plant's columns).
    """
def episode_spec_fields() -> list:
    """
    The episode spec's fields (the keys of run_episode's spec dict) in order.
    """
def invariants_check_energy(kinetic_energy: typing.SupportsFloat | typing.SupportsIndex, barrier_energy: typing.SupportsFloat | typing.SupportsIndex, total_energy: typing.SupportsFloat | typing.SupportsIndex, delivered_power: typing.SupportsFloat | typing.SupportsIndex, E_max: typing.SupportsFloat | typing.SupportsIndex, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> EnergyVerdict:
    """
    While T + V_b < E_max: E_tot <= E_max (1 + tol); from T + V_b >= E_max on: delivered power <= tol W.
    """
def invariants_check_power(delivered_power: typing.SupportsFloat | typing.SupportsIndex, P_max: typing.SupportsFloat | typing.SupportsIndex, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> PowerVerdict:
    """
    tau_o^T qd <= P_max (1 + tol).
    """
def invariants_exceeds(value: typing.SupportsFloat | typing.SupportsIndex, limit: typing.SupportsFloat | typing.SupportsIndex, relative_tolerance: typing.SupportsFloat | typing.SupportsIndex) -> bool:
    """
    True if value > limit (1 + relative_tolerance); NaN counts as above.
    """
def invariants_tank_balance_error(stored: typing.SupportsFloat | typing.SupportsIndex, initial: typing.SupportsFloat | typing.SupportsIndex, delivered: typing.SupportsFloat | typing.SupportsIndex, discarded: typing.SupportsFloat | typing.SupportsIndex, deficit: typing.SupportsFloat | typing.SupportsIndex, refilled: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    |stored - (initial - delivered - discarded + deficit + refilled)|, J (sums over the tanks).
    """
def invariants_tank_ledger_error(policy: TankPolicy, capped: bool, tank_energy: typing.Any, ledger: typing.Any, refilled: typing.Any, stored_total: typing.SupportsFloat | typing.SupportsIndex, initial_total: typing.SupportsFloat | typing.SupportsIndex, delivered: typing.SupportsFloat | typing.SupportsIndex, discarded_total: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The tanks against the monitor's ledger, J: per_joint and shared entry by entry; budgeted with the refills, or with a cap the totals. @throws InvalidParameter naming an array of the wrong shape.
    """
def iso15066_contact_force(region: BodyRegion, energy: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    sqrt(2 k E), N.
    """
def iso15066_limits_for(region: BodyRegion, robot_effective_mass: float, K_t: numpy.typing.ArrayLike, safety_factor: float = 0.5, contact_area_cm2: float = 0.0) -> Iso15066Limits:
    """
    E_max and P_max for contacts with one body region.
    """
def iso15066_max_relative_speed(region: BodyRegion, robot_effective_mass: float) -> float:
    """
    F_t / sqrt(mu k), m/s.
    """
def iso15066_permissible_force(region: BodyRegion, contact: str = 'transient') -> float:
    """
    N.
    """
def iso15066_reduced_mass(region: BodyRegion, robot_effective_mass: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    (1/m_H + 1/m_R)^-1, kg.
    """
def iso15066_region(name: str, table: collections.abc.Sequence[BodyRegion] | None = None) -> BodyRegion:
    """
    The region of that name (in table, default Annex A's).
    """
def iso15066_table() -> list[BodyRegion]:
    """
    ISO/TS 15066:2016 Annex A's body regions (Tables A.2, A.3).
    """
def iso15066_transferred_energy_limit(region: BodyRegion, contact: str = 'transient') -> float:
    """
    E = F^2 / (2k) at the permissible force, J.
    """
def lwr4_drive_inertia() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The LWR 4+ drives' reflected rotor inertia, joints 1-7, kg m^2 (Jubien, Gautier, Janot 2014).
    """
def lwr4_elbow_low() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    The LWR 4+'s well-conditioned elbow-low solution of reference (30) at y = 0, rad.
    """
def lwr4_paper_reference(t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    H_v^0(t) of the paper's eq. (30), 4x4: p = [-0.6, 0.3 sin(2 pi t / 4), 0.6] m, R = R_y(-90 deg).
    """
def run_episode(model: RobotModel, params: typing.Any, spec: dict, plant: typing.Any = None) -> dict:
    """
    Runs one closed-loop episode in C++ (the plant: `plant`'s dynamics, or the model's own; the controller, the independent monitor) and returns its maxima as a dict (seaic.campaign.run_episode builds the spec).
    """
def run_episode_trace(model: RobotModel, params: typing.Any, spec: dict, plant: typing.Any = None) -> tuple[dict, dict]:
    """
    run_episode, and every period's state as a dict of arrays (time; q, qd, torque, tank_energy (N, n); reference (N, 4, 4); tip_force (N, 3); the telemetry's energies, powers, scales and flags (N,)): (result, trace).
    """
LWR4_BASE_LINK: str = 'lwr_base_link'
LWR4_TIP_LINK: str = 'lwr_7_link'
invariants_tolerance: float = 1e-09
InvalidParameterError = InvalidParameter
