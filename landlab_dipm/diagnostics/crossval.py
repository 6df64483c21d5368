r"""Families of runs, scored with cross-validation over failures.

**A family** is a model with its evaluated parameter sets: the baseline (the
``(n, i_cr)`` points of the calibration) or one candidate, an effect
bound to one covariate (``water_uptake`` on ``landcover`` class 4, ...)
together with its strength and the local ``(n, i_cr)`` it was run at. A
candidate family also holds every baseline run (the effect switched off), so
a candidate can only choose to add something.

**Cross-validation over failures.** One run simulates every failure, so one
parameter set gives the scores of every failure at once: every simulated or
observed cell is given to the failure nearest to it through the zone
(:func:`~.runs.zone_partition`), so the failures' TP, FP and FN add up to the
area's. The failures are split into ``k`` folds; on each
fold, a family is *fitted* by choosing, among its evaluated parameter sets that
came to rest (:meth:`Family.counted`),
the one with the best pooled accuracy ``sum TP / sum (TP + FP + FN)`` over the
training failures, and *scored* by the pooled accuracy of that set on the
held-out failures. The baseline is fitted the same way on the same folds. The
fold gain is the candidate's held-out accuracy minus the baseline's on that
fold, in points; the split is repeated ``repeats`` times with fresh random folds (no
new run is needed), and

- ``cv_gain`` is the mean over repetitions of the cross-validated accuracy
  gain (every held-out failure scored with the set fitted without its fold,
  TP, FP and FN pooled over all failures);
- ``positive_folds`` the share of folds with a gain > 0;
- ``p_value`` a one-sided paired t-test of the fold gains of each repetition
  (their median over repetitions);
- ``significant``: ``cv_gain > min_gain`` (2 points), ``positive_folds >=
  0.8`` and ``p_value < 0.05`` (:data:`SIGNIFICANCE`).
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from ..scoring import accuracy_index
from ..study_search import counted

__all__ = [
    "SIGNIFICANCE",
    "Family",
    "counted_accuracy",
    "failure_units",
    "make_folds",
    "cross_validate",
]

#: When a candidate counts (see the module docstring).
SIGNIFICANCE = {"min_gain": 2.0, "positive_folds": 0.8, "p": 0.05}


def counted_accuracy(result):
    """The accuracy a calibration or a fit counts: minus infinity for a run
    that did not come to rest (still moving at ``max_time``, or a capped
    runaway) or has no score (:func:`~landlab_dipm.study_search.counted`), so
    it never ranks first.

    Examples
    --------
    >>> counted_accuracy({"accuracy_index": 91.0, "at_rest": False})
    -inf
    >>> counted_accuracy({"accuracy_index": 60.0, "at_rest": True})
    60.0
    """
    value = counted(result)
    return -math.inf if math.isnan(value) or result.get("runaway") else value


@dataclass
class Family:
    """Evaluated parameter sets of one model, with their per-failure scores.

    Attributes
    ----------
    name : str
    points : list of dict
        Per parameter set: ``manning_n``, ``critical_angle_deg``, ``effects``
        (specs) and optionally ``strength``.
    results : list of dict
        The runs (:func:`~.runs.run_detailed` results), same order.
    """

    name: str
    points: list = field(default_factory=list)
    results: list = field(default_factory=list)

    def add(self, point, result):
        self.points.append(point)
        self.results.append(result)

    def matrices(self, failure_ids):
        """``(TP, FP, FN)``, each ``runs x failures`` in ``failure_ids`` order.

        From each result's ``partition`` (every zone cell counted once, for
        its nearest failure, :func:`~.runs.add_partition`) when present, else
        from its ``per_failure`` scores.
        """
        index = {k: j for j, k in enumerate(failure_ids)}
        shape = (len(self.results), len(failure_ids))
        out = [np.zeros(shape), np.zeros(shape), np.zeros(shape)]
        for i, res in enumerate(self.results):
            for row in res.get("partition", res["per_failure"]):
                j = index.get(row["failure_id"])
                if j is None:
                    continue
                out[0][i, j] = row["tp"]
                out[1][i, j] = row["fp"]
                out[2][i, j] = row["fn"]
        return tuple(out)

    def counted(self):
        """Per run, whether it counts (came to rest, has a score): a run still
        moving at ``max_time`` is a snapshot of a flow, not a runout, and is
        never the best nor a fold's fit. If no run counts, all do (so that a
        family is never empty; the diagnosis says so)."""
        ok = np.array([np.isfinite(counted_accuracy(r)) for r in self.results])
        return ok if ok.any() else np.ones(len(self.results), dtype=bool)

    def best(self):
        """Index of the best counted run by whole-area accuracy (first of
        ties; :meth:`counted`)."""
        acc = np.array(
            [
                -math.inf if r.get("accuracy_index") is None else r["accuracy_index"]
                for r in self.results
            ],
            dtype=float,
        )
        return int(np.argmax(np.where(self.counted(), acc, -math.inf)))


def failure_units(per_failure):
    """Failures whose observed zones touch, grouped: a list of id lists."""
    ids = [row["failure_id"] for row in per_failure]
    parent = {k: k for k in ids}

    def find(k):
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for row in per_failure:
        for other in row["shares_zone_with"]:
            if other in parent:
                parent[find(row["failure_id"])] = find(other)
    groups = {}
    for k in ids:
        groups.setdefault(find(k), []).append(k)
    return sorted(groups.values())


def make_folds(units, k, *, repeats=20, seed=0):
    """Random ``k``-fold splits of ``units``, ``repeats`` times.

    Returns
    -------
    list of list of list of int
        ``folds[r][f]``: the failure ids held out in fold ``f`` of repetition
        ``r``. ``k`` is cut to the number of units.

    Examples
    --------
    >>> f = make_folds([[1], [2], [3, 4], [5]], 2, repeats=1)
    >>> sorted(sum(f[0], []))
    [1, 2, 3, 4, 5]
    """
    k = min(int(k), len(units))
    if k < 2:
        raise ValueError(
            f"cross-validation over failures needs at least 2 independent "
            f"failures (units), got {len(units)}"
        )
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(int(repeats)):
        order = rng.permutation(len(units))
        folds = [[] for _ in range(k)]
        for i, u in enumerate(order):
            folds[i % k].extend(units[u])
        out.append([sorted(f) for f in folds])
    return out


def _pooled(tp, fp, fn, cols):
    return accuracy_index(
        tp[:, cols].sum(axis=1), fp[:, cols].sum(axis=1), fn[:, cols].sum(axis=1)
    )


def _fit(mats, train, ok):
    """Index of the counted run (``ok``) with the best pooled training
    accuracy (first of ties)."""
    acc = _pooled(*mats, train)
    return int(np.argmax(np.where(ok & ~np.isnan(acc), acc, -np.inf)))


def _counts(mats, i, cols):
    return np.array([m[i, cols].sum() for m in mats])


def _acc_of(counts):
    return accuracy_index(*counts)


def cross_validate(candidate, baseline, failure_ids, folds):
    """Cross-validated gain of ``candidate`` over ``baseline`` (two Families).

    In each repetition every held-out failure is scored with the parameter
    set fitted on the other folds; the repetition's cross-validated accuracy
    pools TP, FP and FN over all held-out failures, and its gain is the
    candidate's minus the baseline's. Fold gains compare the two on each fold
    alone.

    Returns
    -------
    dict
        ``cv_gain`` (mean over repetitions, points), ``cv_accuracy`` and
        ``cv_accuracy_baseline``, ``positive_folds`` (share of folds with a
        gain), ``p_value`` (median over repetitions of a one-sided paired
        t-test of the fold gains), ``folds``, ``repeats``, ``fold_gains`` (of
        the first repetition), ``significant``.
    """
    index = {k: j for j, k in enumerate(failure_ids)}
    m_c = candidate.matrices(failure_ids)
    m_b = baseline.matrices(failure_ids)
    ok_c, ok_b = candidate.counted(), baseline.counted()
    rep_gains, acc_c, acc_b, fold_gains, pvals = [], [], [], [], []
    first = None
    for rep in folds:
        tot_c = np.zeros(3)
        tot_b = np.zeros(3)
        gains = []
        for held in rep:
            test = [index[k] for k in held]
            hold = set(held)
            train = [index[k] for k in failure_ids if k not in hold]
            c = _counts(m_c, _fit(m_c, train, ok_c), test)
            b = _counts(m_b, _fit(m_b, train, ok_b), test)
            tot_c += c
            tot_b += b
            g = _acc_of(c) - _acc_of(b)
            if np.isfinite(g):
                gains.append(g)
        a_c, a_b = _acc_of(tot_c), _acc_of(tot_b)
        acc_c.append(a_c)
        acc_b.append(a_b)
        rep_gains.append(a_c - a_b)
        fold_gains.extend(gains)
        if first is None:
            first = gains
        g = np.asarray(gains)
        if g.size >= 2 and np.std(g) > 1e-12:
            pvals.append(float(stats.ttest_1samp(g, 0.0, alternative="greater").pvalue))
        elif g.size:
            pvals.append(0.0 if g.mean() > 1e-9 else 1.0)
    fold_gains = np.asarray(fold_gains)
    out = {
        "cv_gain": float(np.nanmean(rep_gains)) if rep_gains else math.nan,
        "cv_accuracy": float(np.nanmean(acc_c)) if acc_c else math.nan,
        "cv_accuracy_baseline": float(np.nanmean(acc_b)) if acc_b else math.nan,
        "positive_folds": float(np.mean(fold_gains > 1e-9)) if fold_gains.size else 0.0,
        "p_value": float(np.median(pvals)) if pvals else math.nan,
        "folds": len(folds[0]) if folds else 0,
        "repeats": len(folds),
        "fold_gains": [float(g) for g in (first or [])],
    }
    out["significant"] = bool(
        np.isfinite(out["cv_gain"])
        and out["cv_gain"] > SIGNIFICANCE["min_gain"]
        and out["positive_folds"] >= SIGNIFICANCE["positive_folds"]
        and out["p_value"] < SIGNIFICANCE["p"]
    )
    return out
