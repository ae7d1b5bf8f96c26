"""Gymnasium environments on seaic (``gymnasium``): ``seaic/Reach-v0`` (``seaic.gym.reach.ReachEnv``), registered when
this module is imported: ``import seaic.gym; gymnasium.make("seaic/Reach-v0")``. The agent commands the reference;
seaic enforces E_max, P_max and the tanks whatever it does. See docs/gym.md."""

from __future__ import annotations

import gymnasium

from .reach import ReachEnv

if "seaic/Reach-v0" not in gymnasium.registry:
    gymnasium.register(id="seaic/Reach-v0", entry_point="seaic.gym.reach:ReachEnv", max_episode_steps=200)

__all__ = ["ReachEnv"]
