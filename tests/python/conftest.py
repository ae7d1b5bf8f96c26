"""Shared fixtures: the seaic LWR 4+ model and an independent PyBullet copy of the same URDF."""
from __future__ import annotations

import numpy as np
import pytest

import seaic


@pytest.fixture(scope="session")
def model():
    return seaic.lwr4()


@pytest.fixture(scope="session")
def bullet():
    """A PyBullet DIRECT client with the LWR 4+ (fixed base, inertia from the file, gravity -9.81 z)."""
    pb = pytest.importorskip("pybullet")
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(seaic.LWR4_URDF, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE,
                       physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    yield pb, client, body
    pb.disconnect(client)


def random_configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(model.lower_limits, model.upper_limits) for _ in range(count)]
