"""Area under the ROC curve of a probability map against the observed area.

r.avaflow scores an ensemble of runs by the ROC curve of its impact
probability against the observed area (Mergili et al. 2017, 2018): every
threshold of the probability gives one (false positive rate, true positive
rate) point, and the area under the curve (AUROC) is 1 for a map that ranks
every observed cell above every unobserved one, 0.5 for one no better than
chance. The area equals the probability that a random observed cell has a
higher probability than a random unobserved one, ties counting one half
(the Mann-Whitney U statistic over ``n_obs * n_unobs``), which is how it is
computed here: exactly, for every threshold at once, from the ranks.
"""

import math

import numpy as np
from scipy.stats import rankdata

__all__ = ["auroc"]


def auroc(probability, observed, *, valid=None):
    """AUROC of a probability raster against the observed affected mask.

    Parameters
    ----------
    probability : array_like of float
        Probability (or any score: only its order matters) per node, e.g. the
        share of an ensemble's runs that reached the cell. NaN cells are left
        out.
    observed : array_like of bool or uint8
        Observed affected cells, same shape.
    valid : array_like of bool, optional
        Cells to count (those with an elevation); all by default.

    Returns
    -------
    float
        0..1; NaN when no counted cell is observed or none is unobserved.

    Raises
    ------
    ValueError
        If the shapes differ.

    Examples
    --------
    Observed cells at 0.9, 0.8, 0.6, 0.3; unobserved at 0.7, 0.5, 0.4, 0.2:
    12 of the 16 (observed, unobserved) pairs are ordered right.

    >>> p = [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2]
    >>> float(auroc(p, [1, 1, 0, 1, 0, 0, 1, 0]))
    0.75
    """
    p = np.asarray(probability, dtype=float)
    obs = np.asarray(observed).astype(bool)
    keep = np.ones(p.shape, bool) if valid is None else np.asarray(valid, bool)
    for name, arr in (("observed", obs), ("valid", keep)):
        if arr.shape != p.shape:
            raise ValueError(
                f"{name} has shape {arr.shape} but probability has shape {p.shape}"
            )
    keep = keep & np.isfinite(p)
    p, obs = p[keep], obs[keep]
    n_pos = int(obs.sum())
    n_neg = int(obs.size - n_pos)
    if n_pos == 0 or n_neg == 0:
        return math.nan
    ranks = rankdata(p)  # ties get their mean rank: a tie counts one half
    u = float(ranks[obs].sum()) - n_pos * (n_pos + 1) / 2.0
    return u / (n_pos * n_neg)
