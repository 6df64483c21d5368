"""The statistics of the covariate signals (:mod:`.signals`).

Effect sizes (:func:`smd`, :func:`cramers_v`), permutation p-values over
failures (:func:`signflip_p`, :func:`spearman_permutation_p`) and Holm's
adjustment (:func:`holm`).
"""

import math

import numpy as np
from scipy import stats
from scipy.stats.contingency import association

__all__ = ["smd", "cramers_v", "signflip_p", "spearman_permutation_p", "holm"]


def smd(a, b):
    """Standardised mean difference ``(mean a - mean b) / s_pooled``.

    ``s_pooled = sqrt((var a + var b) / 2)``; NaN with fewer than two values
    on a side or no spread.

    Examples
    --------
    >>> round(smd([1.0, 2.0, 3.0], [0.0, 1.0, 2.0]), 3)
    1.0
    """
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 2 or b.size < 2:
        return math.nan
    s = math.sqrt(0.5 * (a.var(ddof=1) + b.var(ddof=1)))
    return float((a.mean() - b.mean()) / s) if s > 0 else math.nan


def cramers_v(codes_a, codes_b):
    """Cramér's V of the table (group A or B) x class.

    :func:`scipy.stats.contingency.association` (no continuity correction),
    rounded to 12 digits.

    Examples
    --------
    >>> cramers_v([1, 1, 1, 2], [2, 2, 2, 1])
    0.5
    """
    a = np.asarray(codes_a)
    b = np.asarray(codes_b)
    classes = np.union1d(a, b)
    if a.size == 0 or b.size == 0 or classes.size < 2:
        return math.nan
    table = np.array(
        [[np.sum(a == c) for c in classes], [np.sum(b == c) for c in classes]]
    )
    return round(float(association(table, method="cramer")), 12)


def signflip_p(d, *, n_perm=4000, rng=None):
    """Two-sided sign-flip permutation p-value of ``mean(d) != 0``.

    Exact (every sign pattern) for up to 12 values; ``n_perm`` random flips
    beyond. NaN for fewer than 3 values.

    Not :func:`scipy.stats.permutation_test`: beyond 12 values that one draws
    its signs differently and counts the observed pattern apart, so the
    seed-fixed p-values of the diagnoses would change (by up to 0.011, 0.003
    on average, over 20 random sets of 20 values; the exact enumeration
    agrees to the bit).

    Examples
    --------
    >>> signflip_p([1.0, 2.0, 1.5, 0.5, 1.2])  # all five positive: 2 / 2**5
    0.0625
    """
    d = np.asarray(d, float)
    d = d[np.isfinite(d)]
    if d.size < 3:
        return math.nan
    observed = abs(d.mean())
    if d.size <= 12:
        signs = 1 - 2 * ((np.arange(2**d.size)[:, None] >> np.arange(d.size)) & 1)
    else:
        rng = np.random.default_rng(0) if rng is None else rng
        signs = rng.choice([-1, 1], size=(n_perm, d.size))
        signs[0] = 1
    means = np.abs((signs * d).mean(axis=1))
    return float(np.mean(means >= observed - 1e-12))


def spearman_permutation_p(x, y, *, n_perm=4000, rng=None):
    """Spearman's rho of ``x`` and ``y`` and its two-sided permutation p-value.

    Returns ``(nan, nan)`` for fewer than 5 pairs or a constant variable.

    Not :func:`scipy.stats.permutation_test`: it draws its permutations
    differently from ``rng.permutation`` row by row, so the seed-fixed
    p-values of the diagnoses would change (by up to 0.03, 0.008 on average,
    over 20 random sets of 15 pairs).

    Examples
    --------
    >>> rho, p = spearman_permutation_p([1, 2, 3, 4, 5, 6], [2, 1, 4, 3, 6, 5])
    >>> round(rho, 3), p < 0.2
    (0.829, True)
    """
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 5 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan, math.nan
    rx, ry = stats.rankdata(x), stats.rankdata(y)
    rx = (rx - rx.mean()) / np.linalg.norm(rx - rx.mean())
    ry = (ry - ry.mean()) / np.linalg.norm(ry - ry.mean())
    rho = float(rx @ ry)
    rng = np.random.default_rng(0) if rng is None else rng
    perms = np.array([rng.permutation(ry) for _ in range(n_perm)])
    null = np.abs(perms @ rx)
    p = (1 + np.sum(null >= abs(rho) - 1e-12)) / (n_perm + 1)
    return rho, float(p)


def holm(pvalues):
    """Holm's step-down adjusted p-values (NaN stays NaN).

    Examples
    --------
    >>> [round(p, 3) for p in holm([0.01, 0.04, 0.03, float("nan")])]
    [0.03, 0.06, 0.06, nan]
    """
    p = np.asarray(pvalues, float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    if ok.size == 0:
        return out.tolist()
    order = ok[np.argsort(p[ok], kind="stable")]
    m = order.size
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[i]))
        out[i] = running
    return out.tolist()
