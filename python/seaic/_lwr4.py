"""The KUKA LWR 4+ as shipped with seaic: its URDF, tip link and drives (the figures are the C++ library's,
``cpp/include/seaic/model/lwr4.hpp``, with their sources). A leaf module: the package, the presets and the
simulators' defaults all read these."""

from __future__ import annotations

import os

from . import _core

#: Path of the KUKA LWR 4+ URDF shipped with the package (links only, no drive inertia).
LWR4_URDF: str = os.path.join(os.path.dirname(__file__), "urdf", "kuka_lwr4plus.urdf")
#: The LWR's flange link (the controller's tip by default).
LWR4_TIP: str = _core.LWR4_TIP_LINK
#: The LWR's reflected rotor inertia per joint, kg m² (``docs/robots.md``).
LWR4_DRIVE_INERTIA: tuple[float, ...] = tuple(float(v) for v in _core.lwr4_drive_inertia())
