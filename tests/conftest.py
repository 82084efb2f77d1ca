import numpy as np
import pinocchio as pin
import pytest

import robots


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
    """A random configuration within joint limits and a random velocity."""
    model = robot.model
    lo = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -1.0)
    hi = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, 1.0)
    q = pin.randomConfiguration(model, np.maximum(lo, -2.0), np.minimum(hi, 2.0))
    v = v_scale * rng.standard_normal(model.nv)
    return q, v
