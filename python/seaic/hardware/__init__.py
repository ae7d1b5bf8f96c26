"""seaic on robots: KUKA FRI 1.0's datagrams (``seaic.hardware.fri``) and a KRC emulator to test a host without
a robot (``seaic.hardware.fri_emulator``; ``seaic fri-emulator``). The host itself is C++ (``seaic-fri-host``,
``seaic::hw``): see docs/hardware.md."""

from __future__ import annotations

from . import fri
from .fri_emulator import EmulatorConfig, EmulatorReport, run_emulator

__all__ = ["fri", "EmulatorConfig", "EmulatorReport", "run_emulator"]
