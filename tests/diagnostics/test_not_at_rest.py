"""A run that did not come to rest is never the calibrated one."""

import math

from landlab_dipm.diagnostics.calibration import counted_accuracy as _acc


def test_a_run_still_moving_counts_as_the_worst():
    assert _acc({"accuracy_index": 91.0, "at_rest": False}) == -math.inf
    assert _acc({"accuracy_index": 60.0, "at_rest": True}) == 60.0
    assert _acc({"accuracy_index": 60.0}) == 60.0  # results without the flag
    assert _acc({"accuracy_index": 91.0, "at_rest": True, "runaway": True}) == -math.inf
