"""A run that did not come to rest is never the calibrated one.

Truth: a run that ends at ``max_time`` still moving is a snapshot of a
flow, not a runout; the tests below build families by hand in which such a
run has the highest accuracy and check that neither the whole-area best nor
a fold's fit picks it.
"""

import math

import numpy as np

from landlab_dipm.diagnostics.crossval import Family, cross_validate
from landlab_dipm.diagnostics.crossval import counted_accuracy as _acc


def test_a_run_still_moving_counts_as_the_worst():
    assert _acc({"accuracy_index": 91.0, "at_rest": False}) == -math.inf
    assert _acc({"accuracy_index": 60.0, "at_rest": True}) == 60.0
    assert _acc({"accuracy_index": 60.0}) == 60.0  # results without the flag
    assert _acc({"accuracy_index": 91.0, "at_rest": True, "runaway": True}) == -math.inf


def test_the_family_best_is_never_a_run_still_moving():
    fam = Family("baseline")
    fam.add({"index": (0, 0)}, {"accuracy_index": 70.0, "at_rest": False})
    fam.add({"index": (0, 1)}, {"accuracy_index": 60.0, "at_rest": True})
    assert fam.best() == 1


def test_a_family_of_moving_runs_still_has_a_best():
    fam = Family("baseline")
    fam.add({"index": (0, 0)}, {"accuracy_index": 50.0, "at_rest": False})
    fam.add({"index": (0, 1)}, {"accuracy_index": 70.0, "at_rest": False})
    assert fam.best() == 1


def _run(tp, fp, fn, rest=True):
    rows = [
        {"failure_id": k, "tp": a, "fp": b, "fn": c}
        for k, (a, b, c) in enumerate(zip(tp, fp, fn, strict=True))
    ]
    acc = 100.0 * sum(tp) / (sum(tp) + sum(fp) + sum(fn))
    return {"accuracy_index": acc, "at_rest": rest, "per_failure": rows}


def test_a_fold_never_fits_a_run_still_moving():
    """Four failures, two folds of two. The baseline has one run, scoring
    10/(10+10) = 50 % on every failure. The candidate adds a moving run that
    scores 10/(10+0) = 100 % on every failure: were it fitted, every fold
    would gain 50 points. Counted runs only, the candidate's fit is the
    baseline's run and every gain is exactly 0."""
    ids = [0, 1, 2, 3]
    base = _run([10] * 4, [10] * 4, [0] * 4)
    moving = _run([10] * 4, [0] * 4, [0] * 4, rest=False)
    baseline = Family("baseline")
    baseline.add({"index": (0, 0)}, base)
    candidate = Family("candidate", list(baseline.points), list(baseline.results))
    candidate.add({"index": (0, 1)}, moving)
    out = cross_validate(candidate, baseline, ids, [[[0, 1], [2, 3]]])
    assert out["cv_gain"] == 0.0
    np.testing.assert_array_equal(out["fold_gains"], [0.0, 0.0])
    # the same run at rest is fitted and gains 50 points on each fold
    candidate.results[1] = _run([10] * 4, [0] * 4, [0] * 4, rest=True)
    out = cross_validate(candidate, baseline, ids, [[[0, 1], [2, 3]]])
    assert out["cv_gain"] == 50.0
