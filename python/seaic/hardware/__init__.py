"""seaic on robots. KUKA LWR 4+: FRI 1.0's datagrams (``seaic.hardware.fri``) and a KRC emulator to test a host
without a robot (``seaic.hardware.fri_emulator``; ``seaic fri-emulator``); the host itself is C++
(``seaic-fri-host``, ``seaic::hw``). Franka Panda: the loop on pylibfranka (``seaic.hardware.franka``;
``seaic franka``) and a simulated stand-in with pylibfranka's interface (``seaic.hardware.franka_standin``). See
docs/hardware.md."""

from __future__ import annotations

from . import franka, fri
from .franka import FrankaConfig, FrankaReport, run_franka
from .fri_emulator import EmulatorConfig, EmulatorReport, run_emulator

__all__ = [
    "franka",
    "fri",
    "EmulatorConfig",
    "EmulatorReport",
    "FrankaConfig",
    "FrankaReport",
    "run_emulator",
    "run_franka",
]
