import numpy as np
import pinocchio as pin
import pytest

import robots
from wbc.testing import random_states


@pytest.fixture(scope="session")
def huron():
    return robots.load("huron")


@pytest.fixture(scope="session")
def huron_bent():
    """HURON in the team's bent-knee stance: away from the straight-leg singularity,
    where no joint acceleration moves the CoM vertically."""
    return robots.load("huron", bent_knees=True)


@pytest.fixture(scope="session")
def talos():
    return robots.load("talos_legs")


@pytest.fixture
def rng():
    return np.random.default_rng(7)


def random_state(robot, rng, v_scale=0.5):
    """A random configuration within joint limits and a random velocity (the kit's
    :func:`wbc.testing.random_states`, seeded from ``rng``)."""
    return random_states(robot, 1, seed=int(rng.integers(2**31)), v_scale=v_scale)[0]
