"""The spread start of a candidate's search (no simulation).

The points must cover the candidate's space (strength, i_cr against the
effect, its settings) and the search that starts from them must find a fit
far from the calibrated baseline that a climb from the screen misses: a
surface with a small hill next to the baseline and the true peak 5 steps of
i_cr and 2 of strength away, across a valley.
"""

import numpy as np

from landlab_dipm.diagnostics.candidates import ICR_VALUES, Candidate, VariantGrid
from landlab_dipm.diagnostics.local_search import (
    SPREAD_ICR_STEPS,
    compass,
    spread,
    spread_points,
)
from tests.diagnostics.test_compass import CUTS, N_INDEX, TableRunner, _candidate

BASE = (N_INDEX, 1)  # the calibrated baseline's (n, i_cr) index: 3 degrees


def test_points_cover_strength_icr_and_the_setting():
    cand = _candidate()
    pts = spread_points(cand, BASE, 8)
    assert len(pts) == len(set(pts)) == 8
    s, i, j, t = (np.array(v) for v in zip(*pts, strict=True))
    assert set(i) == {N_INDEX}
    # i_cr from the baseline's upwards (water_uptake lengthens the runout)
    assert j.min() >= BASE[1] and j.max() <= BASE[1] + SPREAD_ICR_STEPS
    # 8 points of a Sobol sequence fall in 8 different eighths of each axis:
    # at least 4 of 5 strengths, 5 of 7 i_cr steps, 4 of 5 thresholds
    assert len(set(s)) >= 4 and len(set(j)) >= 5 and len(set(t)) >= 4


def test_points_go_down_in_icr_for_an_effect_that_shortens():
    cand = Candidate(
        "landcover_roughness",
        "landcover",
        {"covariate": "landcover", "classes": (1,)},
        lengthens=-1,
    )
    pts = spread_points(cand, (N_INDEX, 8), 6)
    assert all(2 <= p[2] <= 8 for p in pts) and min(p[2] for p in pts) <= 4
    assert {p[3] for p in pts} == {0}  # no settings to spread


def test_points_index_every_axis_of_a_variant_grid():
    grid = VariantGrid(
        [tuple({"f": {c: v}} for v in (0.5, 1.0, 2.0)) for c in (1, 2, 3)]
    )
    cand = Candidate(
        "landcover_roughness",
        "landcover",
        {"covariate": "landcover", "classes": ()},
        variants=grid,
        variant=grid.index((1, 1, 1)),
    )
    pts = spread_points(cand, BASE, 16)
    multis = [grid.unravel(p[3]) for p in pts]
    for axis in range(3):
        assert {m[axis] for m in multis} == {0, 1, 2}


def test_the_same_seed_gives_the_same_points():
    cand = _candidate()
    assert spread_points(cand, BASE, 8, seed=3) == spread_points(cand, BASE, 8, seed=3)
    assert spread_points(cand, BASE, 8, seed=3) != spread_points(cand, BASE, 8, seed=4)


def _two_hills():
    """A hill of 60 at the screen's point (strength 2, i_cr 3 degrees,
    threshold 0.7), the peak of 70 at (strength 4, i_cr 8 degrees, threshold
    0.55), a valley of 50 between."""
    s, j, t = np.meshgrid(
        range(5), range(len(ICR_VALUES)), range(len(CUTS)), indexing="ij"
    )
    near = 60.0 - 3.0 * (abs(s - 2) + abs(j - 1) + abs(t - 4))
    far = 70.0 - 3.0 * (abs(s - 4) + abs(j - 6) + abs(t - 2))
    return np.maximum(np.maximum(near, far), 50.0)


def test_a_climb_from_the_screen_stays_on_the_near_hill():
    cand = _candidate()
    runner = TableRunner(cand, _two_hills())
    seen = compass(runner, cand, (2, N_INDEX, 1, 4), budget=16)
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert seen[best]["accuracy_index"] == 60.0


def test_the_spread_start_finds_the_far_peak():
    cand = _candidate()
    runner = TableRunner(cand, _two_hills())
    screened = {(2, N_INDEX, 1, 4): {"accuracy_index": 60.0}}  # the screen
    found = spread(runner, cand, BASE, 8, screened)
    assert len(found) == len(runner.asked) <= 8
    seen = {**screened, **found}
    top = max(seen, key=lambda p: seen[p]["accuracy_index"])
    # the rest of a 16-run search climbs the far hill, past the near one
    seen.update(compass(runner, cand, top, 8, seen))
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert seen[best]["accuracy_index"] > 60.0 and best[2] >= 5
    # and with more runs reaches its top
    seen.update(compass(runner, cand, best, 16, seen))
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert best == (4, N_INDEX, 6, 2) and seen[best]["accuracy_index"] == 70.0
    assert len(runner.asked) == len(set(runner.asked)) <= 32
