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
    body = pb.loadURDF(seaic.LWR4_URDF, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    yield pb, client, body
    pb.disconnect(client)


def random_configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    return [rng.uniform(model.lower_limits, model.upper_limits) for _ in range(count)]


def pytest_addoption(parser):
    parser.addoption(
        "--episodes", type=int, default=60, help="episodes of the PyBullet invariant suite (seeds 1..N; default 60)"
    )
    parser.addoption("--seed", type=int, default=None, help="run the one PyBullet episode with this seed")


@pytest.fixture(scope="session")
def episode_seeds(request):
    seed = request.config.getoption("--seed")
    if seed is not None:
        return [seed]
    return list(range(1, request.config.getoption("--episodes") + 1))
