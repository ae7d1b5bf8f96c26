"""seaic: a Safety- and Energy-Aware Impedance Controller for collaborative robots.

Implements Raiola et al., "Development of a Safety- and Energy-Aware Impedance Controller for
Collaborative Robots", IEEE RA-L 3(2), 2018, with the corrections of docs/controller.md.
The computations are the C++ library's (``seaic._core``); this package adds the robot files and the
PyBullet experiments.
"""

from __future__ import annotations

from importlib import metadata as _metadata

from . import _lwr4
from ._core import (  # noqa: F401
    BodyRegion,
    ContactParams,
    ContactParamsSnapshot,
    ContactReaction,
    Controller,
    ControllerParams,
    ControllerParamsSnapshot,
    EnergyMonitor,
    Error,
    Fault,
    FileNotFoundError,
    InvalidParameter,
    InvalidParameterError,
    ModelError,
    MonitorConfig,
    MonitorConfigSnapshot,
    MonitorReport,
    OneDofController,
    OneDofParams,
    OneDofParamsSnapshot,
    OneDofTelemetry,
    Payload,
    RobotModel,
    SpatialSpring,
    StepStatus,
    TankPolicy,
    Telemetry,
    ViolationRecord,
    Zone,
)

__all__ = [
    "BodyRegion",
    "ContactParams",
    "ContactParamsSnapshot",
    "ContactReaction",
    "Controller",
    "ControllerParams",
    "ControllerParamsSnapshot",
    "EnergyMonitor",
    "Error",
    "Fault",
    "FileNotFoundError",
    "InvalidParameter",
    "InvalidParameterError",
    "ModelError",
    "MonitorConfig",
    "MonitorConfigSnapshot",
    "MonitorReport",
    "OneDofController",
    "OneDofParams",
    "OneDofParamsSnapshot",
    "OneDofTelemetry",
    "Payload",
    "RobotModel",
    "SpatialSpring",
    "StepStatus",
    "TankPolicy",
    "Telemetry",
    "ViolationRecord",
    "Zone",
    "LWR4_URDF",
    "lwr4",
    "robots",
    "invariants",
    "iso15066",
    "tanks",
]
try:
    __version__ = _metadata.version("seaic")  # one source: the project() line of CMakeLists.txt
except _metadata.PackageNotFoundError:  # not installed (a source tree on sys.path)
    __version__ = "0.0.0"

#: Path of the KUKA LWR 4+ URDF shipped with the package (links only, no drive inertia).
LWR4_URDF: str = _lwr4.LWR4_URDF


def lwr4(gravity=(0.0, 0.0, -9.81)) -> RobotModel:
    """The KUKA LWR 4+ model from ``lwr_base_link`` to ``lwr_7_link`` (the flange)."""
    return RobotModel.from_urdf_file(LWR4_URDF, "lwr_base_link", "lwr_7_link", gravity)


from . import invariants, iso15066, robots, tanks  # noqa: E402  (seaic.iso15066.limits_for(...); seaic.robots.get("panda"))
