"""The candidates' local search on a known accuracy surface (no simulation).

A runner that looks the accuracy of a water_uptake candidate up in a table
over (strength, i_cr, threshold) indices. The threshold read from the errors
sits high in the covariate's tail (where the baseline's errors are), the
best fit one quantile step lower: the search must step the threshold down.
"""

import numpy as np
import pytest

from landlab_dipm.diagnostics.candidates import ICR_VALUES, N_VALUES, Candidate
from landlab_dipm.diagnostics.local_search import compass as _compass

CUTS = (0.45, 0.5, 0.55, 0.6, 0.7)
READ = 4  # the threshold read from the errors: 0.7
PEAK = (3, 4, 3)  # (strength, i_cr, threshold) indices of the best fit
N_INDEX = 5


def _candidate():
    return Candidate(
        "water_uptake",
        "wetness",
        {"covariate": "wetness", "rate": 0.2},
        variants=tuple({"threshold": t} for t in CUTS),
        variant=READ,
    )


def _surface(peak=PEAK):
    s, j, t = np.meshgrid(
        range(5), range(len(ICR_VALUES)), range(len(CUTS)), indexing="ij"
    )
    return 75.0 - 2.0 * (abs(s - peak[0]) + abs(j - peak[1]) + 3 * abs(t - peak[2]))


class TableRunner:
    """``run(jobs)`` with the accuracy of the candidate's spec from a table."""

    def __init__(self, cand, table):
        self.table = table
        self.where = {
            cand.spec(s, t): (s, t)
            for s in range(len(cand.levels))
            for t in range(len(cand.variants))
        }
        self.asked = []

    def run(self, jobs):
        out = []
        for params, effects in jobs:
            assert params["manning_n"] == N_VALUES[N_INDEX]  # n stays fixed
            s, t = self.where[effects[0]]
            j = ICR_VALUES.index(params["critical_angle_deg"])
            self.asked.append((s, N_INDEX, j, t))
            out.append({"accuracy_index": float(self.table[s, j, t])})
        return out


def test_the_spec_carries_the_variant_and_the_label_the_fitted_threshold():
    cand = _candidate()
    assert "threshold=0.7" in cand.spec(2) and "threshold=0.5," in cand.spec(2, 1)
    assert cand.settings(3, 1)["reduction"] == cand.levels[3]
    assert cand.label == "water_uptake x wetness >= 0.7"
    assert cand.label_of(cand.settings(2, 1)) == "water_uptake x wetness >= 0.5"


def test_the_search_steps_the_threshold_to_the_best_fit():
    cand = _candidate()
    runner = TableRunner(cand, _surface())
    start = (2, N_INDEX, 4, READ)
    seen = _compass(runner, cand, start, budget=40)
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert best == (PEAK[0], N_INDEX, PEAK[1], PEAK[2])
    assert len(runner.asked) == len(set(runner.asked)) <= 40


@pytest.mark.parametrize("budget", [1, 5, 12])
def test_the_budget_holds_and_known_points_are_free(budget):
    cand = _candidate()
    runner = TableRunner(cand, _surface())
    start = (2, N_INDEX, 4, READ)
    known = {start: {"accuracy_index": float(_surface()[2, 4, READ])}}
    seen = _compass(runner, cand, start, budget=budget, known=known)
    assert len(runner.asked) == budget
    assert start not in runner.asked
    assert len(seen) == budget + 1


def test_a_candidate_without_variants_keeps_its_setting():
    cand = Candidate("bed_entrainment", "soil_depth", {"covariate": "soil_depth"})
    where = {cand.spec(s): s for s in range(len(cand.levels))}
    table = _surface()[:, :, 0]
    asked = []

    class Runner:
        def run(self, jobs):
            out = []
            for params, effects in jobs:
                s = where[effects[0]]
                j = ICR_VALUES.index(params["critical_angle_deg"])
                asked.append((s, j))
                out.append({"accuracy_index": float(table[s, j])})
            return out

    seen = _compass(Runner(), cand, (0, N_INDEX, 0, 0), budget=30)
    assert {p[3] for p in seen} == {0}
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert (best[0], best[2]) == (PEAK[0], PEAK[1])


def _per_class_candidate():
    """A factor for each of three classes, as landcover_roughness proposes it."""
    from landlab_dipm.effects import LandcoverRoughness

    levels = LandcoverRoughness.class_levels
    axes = tuple(tuple({"factor_by_class": {c: f}} for f in levels) for c in (1, 2, 3))
    one = levels.index(1.0)
    return Candidate.of(
        LandcoverRoughness,
        "landcover",
        {
            "fixed": {"covariate": "landcover", "classes": ()},
            "levels": (1.0,),
            "axes": axes,
            "start": (one + 1, one, one - 1),
        },
    )


def test_a_factor_for_every_class_is_fitted_axis_by_axis():
    cand = _per_class_candidate()
    grid = cand.variants
    assert cand.axes == 3 and grid.shape == (7, 7, 7)
    assert cand.settings(0)["factor_by_class"] == {1: 1.6, 2: 1.0, 3: 0.63}
    assert cand.label == (
        "landcover_roughness x landcover per class (1 x1.6, 2 x1, 3 x0.63)"
    )
    assert "factor_by_class=1:1.6|2:1.0|3:0.63" in cand.spec(0)
    # the best fit: class 1 at 4.0, class 2 at 0.63, class 3 at 0.25, i_cr 7 deg
    peak = (6, 2, 0)
    j_peak = ICR_VALUES.index(7.0)
    where = {cand.spec(0, t): t for t in range(len(grid))}
    asked = []

    class Runner:
        def run(self, jobs):
            out = []
            for params, effects in jobs:
                assert params["manning_n"] == N_VALUES[N_INDEX]
                t = where[effects[0]]
                j = ICR_VALUES.index(params["critical_angle_deg"])
                asked.append((t, j))
                here = grid.unravel(t)
                miss = sum(abs(a - b) for a, b in zip(here, peak, strict=True))
                out.append({"accuracy_index": 70.0 - 1.5 * miss - 2 * abs(j - j_peak)})
            return out

    start = (0, N_INDEX, ICR_VALUES.index(5.0), cand.variant)
    seen = _compass(Runner(), cand, start, budget=16 * cand.axes)
    best = max(seen, key=lambda p: seen[p]["accuracy_index"])
    assert grid.unravel(best[3]) == peak and best[2] == j_peak
    assert len(asked) == len(set(asked)) <= 48
