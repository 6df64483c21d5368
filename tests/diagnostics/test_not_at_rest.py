"""A run that did not come to rest is never the calibrated one."""

import math

import pytest

from landlab_dipm.diagnostics.calibration import counted_accuracy as _acc


def test_a_run_still_moving_counts_as_the_worst():
    assert _acc({"accuracy_index": 91.0, "at_rest": False}) == -math.inf
    assert _acc({"accuracy_index": 60.0, "at_rest": True}) == 60.0
    assert _acc({"accuracy_index": 60.0}) == 60.0  # results without the flag
    assert _acc({"accuracy_index": 91.0, "at_rest": True, "runaway": True}) == -math.inf


@pytest.mark.xfail(
    strict=True,
    reason="known defect: Family.best (diagnostics/crossval.py) ranks by the raw "
    "accuracy_index, so a run still moving at max_time can be the calibrated "
    "baseline (horonai, docs/discovery.md); counted_accuracy is not used there",
)
def test_the_family_best_is_never_a_run_still_moving():
    from landlab_dipm.diagnostics.crossval import Family

    fam = Family("baseline")
    fam.add({"index": (0, 0)}, {"accuracy_index": 70.0, "at_rest": False})
    fam.add({"index": (0, 1)}, {"accuracy_index": 60.0, "at_rest": True})
    assert fam.best() == 1
