"""The accuracy index and the plain-value helpers of the reports."""

import math
from collections.abc import Mapping

import numpy as np

__all__ = ["accuracy_index"]


def accuracy_index(tp, fp, fn):
    """Eq. (5) of the paper, ``100 * (TP / (TP + FP + FN))`` (%).

    The one accuracy index of the package (whole areas, failures, pooled
    folds). Scalars give a float, NaN when ``TP + FP + FN == 0`` (nothing
    simulated nor observed); arrays give an array, NaN where it is 0.

    Examples
    --------
    >>> accuracy_index(3, 1, 0)
    75.0
    >>> import numpy as np
    >>> accuracy_index(np.array([1, 0]), np.array([1, 0]), np.array([0, 0])).tolist()
    [50.0, nan]
    """
    den = tp + fp + fn
    if np.ndim(den) == 0:
        return 100.0 * _ratio(tp, den)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, 100.0 * (tp / den), np.nan)


def _ratio(num, den):
    return num / den if den else math.nan


def _none_if_nan(value):
    return None if isinstance(value, float) and math.isnan(value) else value


def jsonable(value):
    """Plain Python copy of ``value`` (numpy scalars unwrapped, NaN -> None)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _masks(simulated, observed, valid):
    simulated = np.asarray(simulated)
    observed = np.asarray(observed)
    valid = np.ones(simulated.shape, bool) if valid is None else np.asarray(valid)
    for name, arr in (("observed", observed), ("valid", valid)):
        if arr.shape != simulated.shape:
            raise ValueError(
                f"{name} has shape {arr.shape} but simulated has shape "
                f"{simulated.shape}"
            )
    valid = valid.astype(bool)
    return simulated.astype(bool) & valid, observed.astype(bool) & valid, valid
