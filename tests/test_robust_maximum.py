"""The robust maximum (issue 11, item 1) on synthetic survival functions: a non-monotonic one, where
a bisection is misled, and the edge cases; each trial's outcome kept."""

import numpy as np
import pytest

from scenarios.maxpush import FELL, FLAT, ROCKED, STEPPED, outcome_of, robust_maximum
from scenarios.metrics import sole_tilt
from wbc.errors import ParameterError


def _huron_like(force: float) -> str:
    """Survival as the thesis's controller shows it on HURON: recovers to 112 N, falls 113-125 N,
    recovers 126-170 N by rocking on its toes, falls above."""
    if force <= 112.0:
        return FLAT
    if force <= 125.0:
        return FELL
    return ROCKED if force <= 170.0 else FELL


def _bisection(outcome, low, high, tolerance=2.0):
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if outcome(middle) == FELL else (middle, high)
    return low


def test_the_robust_maximum_is_the_edge_below_the_first_fall_whatever_the_bracket():
    for high in (200.0, 260.0):
        result = robust_maximum(_huron_like, 40.0, high)
        assert result.maximum == 112.0 and result.first_fall == 114.0 and result.flat_maximum == 112.0
        assert result.islands == [130.0, 140.0, 150.0, 160.0, 170.0]  # the map shows the island
        assert all(t.outcome == _huron_like(t.force_n) for t in result.trials)
    # a bisection answers what its bracket leads it to: from 40-260 N it lands on the island
    assert _bisection(_huron_like, 40.0, 260.0) > 150.0 and _bisection(_huron_like, 40.0, 200.0) < 113.0


def test_every_force_up_to_the_maximum_on_the_grid_survived():
    rng = np.random.default_rng(5)
    for _ in range(20):
        edge = rng.uniform(45.0, 190.0)
        result = robust_maximum(lambda f: FLAT if f <= edge else FELL, 40.0, 200.0)
        assert result.first_fall - result.maximum <= 2.0 + 1e-9 and result.maximum <= edge < result.first_fall
        assert all(t.survived for t in result.trials if t.force_n <= result.maximum)


def test_the_ends_and_the_arguments():
    assert robust_maximum(lambda f: FELL, 40.0, 200.0).maximum is None
    rocking = robust_maximum(lambda f: FLAT if f < 95.0 else (ROCKED if f < 150.0 else FELL), 40.0, 200.0)
    assert rocking.flat_maximum == 90.0 and rocking.maximum == 148.0
    always = robust_maximum(lambda f: FLAT, 40.0, 200.0)
    assert always.maximum == 200.0 and always.first_fall is None and always.islands == []
    with pytest.raises(ParameterError, match="fine <= min"):
        robust_maximum(lambda f: FLAT, 40.0, 200.0, fine=5.0)


def test_a_tilted_sole_is_a_rock_even_with_the_contact_cop_off_the_edge():
    """``sole_tilt_m``: the height spread of a grounded sole's corners; above 1 mm the run rocked
    (a far foot rolling on its side edge, or a heel lifting on a rounded sole, with the contact CoP
    short of the front and back edges)."""
    t = np.arange(0.0, 1.0, 0.001)
    corners = np.zeros((t.size, 2, 4, 3))
    corners[600:700, 0, 2:, 2] = 0.004  # the left heel corners 4 mm up for 0.1 s
    corners[800:, 1, :2, 2] = 0.05  # the right toes 5 cm up while that foot is off the ground
    on_ground = np.ones((t.size, 2))
    on_ground[800:, 1] = 0.0
    assert sole_tilt({"sole_corners": corners, "foot_on_ground": on_ground}) == pytest.approx(0.004)
    assert sole_tilt({"sole_corners": corners[:0], "foot_on_ground": on_ground[:0]}) is None
    flat = {"fell": False, "cop_at_edge_s": 0.0, "sole_tilt_m": 0.0005}
    assert outcome_of(flat) == FLAT
    assert outcome_of({**flat, "sole_tilt_m": 0.004}) == ROCKED
    assert outcome_of({**flat, "cop_at_edge_s": 0.01}) == ROCKED
    assert outcome_of({**flat, "steps_taken": 1, "sole_tilt_m": 0.004}) == STEPPED
