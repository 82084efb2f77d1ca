"""The soak (issue 13, item 6): random pushes below 70 % of the standing maximum in their
direction, the robot standing through them, the CoM back between pushes, the soles not creeping;
and the log, preallocated or streamed to memory-mapped files."""

import math

import numpy as np
import pytest

from scenarios.run_log import RunLog
from scenarios.soak import STANDING_MAX_N, run_soak, soak_report, soak_scenario, standing_max
from wbc.errors import ParameterError


def test_the_pushes_are_seeded_and_below_the_fraction_of_the_maximum_in_their_direction():
    a, b = soak_scenario(60.0, seed=3), soak_scenario(60.0, seed=3)
    assert a.pushes == b.pushes and a.pushes != soak_scenario(60.0, seed=4).pushes
    assert a.pushes[0].start == 2.0 and a.pushes[-1].start + 2.0 < 60.0 and len(a.pushes) >= 11
    gaps = np.diff([p.start for p in a.pushes])
    assert np.all((gaps >= 3.0) & (gaps <= 5.0))
    for push in a.pushes:
        angle = math.atan2(push.force[1], push.force[0])
        assert 0.3 * standing_max("huron", angle) - 1e-9 <= np.linalg.norm(push.force) <= 0.7 * standing_max("huron", angle)
    table = STANDING_MAX_N["huron"]["momentum-capture"]  # the default controller's
    assert standing_max("huron", math.radians(22.5)) == pytest.approx(0.5 * (table[0] + table[45]))
    assert standing_max("huron", math.radians(-45.0)) == table[315]
    # the soaked controller's own maxima scale its pushes: the thesis's approach 2 stands less forward
    # and more backward than the default
    own = soak_scenario(60.0, seed=3, maxima="approach2")
    assert own.pushes != a.pushes and "approach2's standing maximum" in own.description
    for push in own.pushes:
        angle = math.atan2(push.force[1], push.force[0])
        assert np.linalg.norm(push.force) <= 0.7 * standing_max("huron", angle, "approach2") + 1e-9
    with pytest.raises(ParameterError, match="no standing maxima measured for 'quiet' on huron"):
        standing_max("huron", 0.0, "quiet")
    with pytest.raises(ParameterError, match="no standing maxima measured for 'huron_bent'"):
        soak_scenario(60.0, robot="huron_bent")
    with pytest.raises(ParameterError, match="fraction"):
        soak_scenario(60.0, fraction=1.5)


def test_a_short_soak_stands_recovers_between_pushes_and_the_soles_stay(tmp_path):
    scenario = soak_scenario(12.0, seed=1)
    result, memory = run_soak(scenario, str(tmp_path / "log"), sample_every=2.0)
    report = soak_report(result, memory)
    assert not report["fell"]
    assert report["pushes"] == len(scenario.pushes) == report["recovered"]
    assert report["com_error_before_next_mm_max"] < 2.0
    # a push may slide and turn a sole a little (0.78 mm, 0.63 deg with this seed); at rest it does not
    # creep (test_readme_figures)
    assert max(report["sole_creep_mm"]) < 2.0 and max(abs(y) for y in report["sole_yaw_deg"]) < 2.0
    assert len(report["own_memory_mb"]) == 6  # sampled every 2 simulated seconds
    streamed = np.load(tmp_path / "log" / "com.npy")  # the log is on disk, and is the log
    np.testing.assert_array_equal(streamed, result.log["com"])


@pytest.mark.parametrize("folder", [False, True], ids=["memory", "files"])
def test_the_run_log_allocates_each_column_once(tmp_path, folder):
    log = RunLog(("t", "q"), capacity=4, folder=str(tmp_path) if folder else None)
    for k in range(4):
        log["t"].append(0.001 * k)
        log["q"].append(np.full(3, k))
        if k == 0:
            buffer = log["q"].data
        assert log["q"].data is buffer  # filled in place, never grown
    arrays = log.arrays()
    np.testing.assert_array_equal(arrays["q"], np.repeat(np.arange(4.0)[:, None], 3, axis=1))
    assert arrays["t"].shape == (4,) and log.nbytes == 4 * 8 * 4
    short = RunLog(("t",), capacity=10, folder=str(tmp_path / "short") if folder else None)
    short["t"].append(1.0)
    assert short.arrays()["t"].shape == (1,)  # a run that ended early: its rows only...
    if folder:
        assert np.load(tmp_path / "short" / "t.npy").shape == (1,)  # ...in its file too
