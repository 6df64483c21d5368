"""Accuracy of a simulated affected area against an observed one.

The paper scores a run on the *affected area* (collapsed plus inundated
cells): every valid cell falls in one of four classes (Table 1),

================  ==================  ==================
simulated \\ real  affected            not affected
================  ==================  ==================
affected          TP                  FP
not affected      FN                  TN
================  ==================  ==================

and the accuracy index is eq. (5), ``TP / (TP + FP + FN) * 100``. The same
ratio is known as the critical success index (CSI) or threat score; it ignores
TN, so the score does not grow with the size of the unaffected surroundings.

All masks are node arrays in Landlab order (row 0 at the bottom, see
``DEVELOPERS.md``); ``valid`` restricts the count to the nodes that carry an
elevation. Results meant for reports are plain Python values with NaN written
as ``None``, so ``json.dumps(..., allow_nan=False)`` accepts them.

:mod:`.table` holds the confusion table, its scores and the report of a run,
:mod:`.failures` the scores of every failure on its own and the runout
lengths, :mod:`.values` the accuracy index and the plain-value helpers.
"""

from .failures import per_failure_scores, runout_length
from .table import (
    ERROR_CLASSES,
    NODATA_CLASS,
    PEER_SCORES,
    Confusion,
    confusion,
    error_classes,
    score_summary,
)
from .values import accuracy_index, jsonable

__all__ = [
    "ERROR_CLASSES",
    "NODATA_CLASS",
    "PEER_SCORES",
    "Confusion",
    "accuracy_index",
    "jsonable",
    "confusion",
    "error_classes",
    "runout_length",
    "per_failure_scores",
    "score_summary",
]
