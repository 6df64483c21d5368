r"""Where the model fails, set against every covariate: the covariate signals.

The errors of a calibrated run are read in the **zone**, the cells simulated
or observed, less the source cells (always both): true positives (TP), false
positives (FP: simulated, not observed: the model runs too far) and false
negatives (FN: observed, not simulated: it runs too short). A covariate that
matters shows up as a difference between the cells of the error classes, or
between failures whose paths cross it and the others.

Statistics (every one is a dict of :func:`covariate_signals`):

``smd_fn_vs_tp``, ``smd_fp_vs_tp`` (continuous covariates)
    Standardised mean difference (Cohen's d with the pooled standard
    deviation) of the covariate in FN (FP) cells against TP cells.
``share_fn_vs_tp``, ``share_fp_vs_tp`` (categorical)
    Difference in the share of one class between FN (FP) and TP cells, for the
    class where it is largest; ``cramers_v`` gives Cramér's V of the whole
    class-by-error table beside it.
``spearman_runout``
    Spearman correlation, over failures, of the relative runout error
    (simulated minus observed runout, over the observed runout; > 0: the model
    runs too far) with a trait of the failure: its volume, the share of its
    path (simulated or observed cells) over a class, or over high values (the
    upper quartile in the zone) of a continuous covariate.

**p-values.** Cells of one failure are not independent, failures are: the
cell statistics are tested with a sign-flip permutation test over failures
(each failure's own difference in its share of the zone: every zone cell
belongs to the failure nearest to it through the zone), the correlations
with a permutation test over failures.
Holm's step-down adjustment over every statistic of the diagnosis gives
``p_adjusted``. The statistics themselves are in :mod:`.statistics`.

**The null of a mis-set parameter.** Errors sit at the margins and at the
distal ends of the paths, which are flatter, wetter, nearer the channels than
the rest of the zone, whatever the cause: any error, even one a global change
of ``n`` or ``i_cr`` would remove, correlates with slope. So every statistic
is also computed for *null maps*: runs at neighbouring ``(n, i_cr)`` scored
against the calibrated run itself, and the calibrated run against its own
outline shrunk or grown by a cell or with gaps of two cells between lobes
filled (what a mapper's outline makes: smoothing, generalisation,
misregistration). What such a mismatch produces is
``null_effect_size`` (the largest in magnitude over the null maps); a signal
is ``strong`` only when it is clearly larger (:data:`STRONG`).
"""

import math
from dataclasses import dataclass

import numpy as np

from ..scoring import error_classes, per_failure_scores, runout_length
from .statistics import cramers_v, holm, signflip_p, smd, spearman_permutation_p

__all__ = [
    "STRONG",
    "ErrorMap",
    "error_map",
    "smd",
    "cramers_v",
    "signflip_p",
    "spearman_permutation_p",
    "holm",
    "covariate_signals",
]

#: Criteria of a strong signal: adjusted p below ``p``, effect at least
#: ``min_effect`` of its kind and at least ``null_factor`` times the null's.
STRONG = {
    "p": 0.05,
    "min_effect": {"smd": 0.5, "share": 0.10, "spearman": 0.5},
    "null_factor": 2.0,
}

_MIN_CELLS = 3
_TP, _FP, _FN = 1, 2, 3


@dataclass
class ErrorMap:
    """The errors of one run, cell by cell and failure by failure.

    Every simulated or observed cell belongs to one failure, the nearest by a
    path through the zone (:func:`~.runs.zone_partition`): the failures are
    the units of the tests, their shares of the zone their paths.

    Attributes
    ----------
    classes : ndarray of uint8
        :func:`~landlab_dipm.scoring.error_classes` at node.
    sources : ndarray of bool
        Source (collapsed) cells.
    label : ndarray of int
        Failure each zone cell belongs to (-1 outside the zone).
    per_failure : list of dict
        :func:`~landlab_dipm.scoring.per_failure_scores` (for the reports).
    shape : tuple of int
    failure_ids : ndarray of int
        Failure id at node (-1 outside the sources).
    elevation : ndarray of float
    dx : float
    """

    classes: np.ndarray
    sources: np.ndarray
    label: np.ndarray
    per_failure: list
    shape: tuple
    failure_ids: np.ndarray
    elevation: np.ndarray
    dx: float

    @property
    def zone(self):
        """Simulated or observed cells, sources excluded."""
        return np.isin(self.classes, (_TP, _FP, _FN)) & ~self.sources

    def mask(self, label):
        """Cells of class ``"TP"``, ``"FP"`` or ``"FN"`` in the zone."""
        code = {"TP": _TP, "FP": _FP, "FN": _FN}[label]
        return (self.classes == code) & ~self.sources

    @property
    def failures(self):
        """Failure ids, sorted."""
        return sorted(
            int(k) for k in np.unique(self.failure_ids[self.failure_ids >= 0])
        )

    def paths(self):
        """Per failure: its share of the zone, sources excluded (node ids)."""
        zone = self.zone
        order = np.argsort(self.label, kind="stable")
        sorted_labels = self.label[order]
        out = []
        for k in self.failures:
            lo, hi = np.searchsorted(sorted_labels, [k, k + 1])
            nodes = np.sort(order[lo:hi])
            out.append(nodes[zone[nodes]])
        return out

    def runout_errors(self):
        """Relative runout error of every failure, ``(simulated - observed) /
        observed``, NaN where undefined.

        The runout is measured from the failure's highest source cell to the
        farthest simulated (observed) cell of its share of the zone
        (:func:`~landlab_dipm.scoring.runout_length`).
        """
        geometry = (0.0, 0.0, self.dx, self.shape[0], self.shape[1])
        sim = np.isin(self.classes, (_TP, _FP)) | self.sources
        obs = np.isin(self.classes, (_TP, _FN)) | self.sources
        out = []
        for k, path in zip(self.failures, self.paths(), strict=True):
            src = np.flatnonzero(self.failure_ids == k)
            nodes = np.union1d(path, src)
            rs = runout_length(nodes[sim[nodes]], src, self.elevation, geometry)
            ro = runout_length(nodes[obs[nodes]], src, self.elevation, geometry)
            out.append((rs - ro) / ro if ro > 0 else math.nan)
        return np.asarray(out, float)


def error_map(
    simulated, observed, failure_ids, footprints, shape, *, dx, elevation, valid
):
    """The :class:`ErrorMap` of a simulated mask against an observed one.

    ``footprints`` is ``{failure id: node ids}`` (for the per-failure scores
    of the reports); ``observed`` may itself be a simulated mask (a null map).
    """
    from .runs import zone_partition

    shape = (int(shape[0]), int(shape[1]))
    ids = np.asarray(failure_ids)
    sources = (ids >= 0) & valid
    sim = np.asarray(simulated, bool) | sources
    obs = np.asarray(observed, bool) | sources
    classes = error_classes(sim, obs, valid=valid)
    foot = {int(k): v for k, v in footprints.items()}
    per = per_failure_scores(
        sim, obs, ids, foot, shape, dx=dx, elevation=elevation, valid=valid
    )
    label = zone_partition(sim & valid, obs & valid, ids, shape, valid=valid)
    return ErrorMap(
        classes,
        sources,
        label,
        per,
        shape,
        ids,
        np.asarray(elevation, float),
        float(dx),
    )


# --------------------------------------------------------------- signals


def _label(covariate, code, labels):
    name = (labels or {}).get(covariate, {}).get(int(code))
    return f"{covariate}={int(code)}" + (f" ({name})" if name else "")


def _per_failure_diffs(emap, values, a_label, b_label, fn):
    """``fn(values in A_k, values in B_k)`` per failure (its share of the zone)."""
    a_mask, b_mask = emap.mask(a_label), emap.mask(b_label)
    diffs = []
    for nodes in emap.paths():
        va = values[nodes[a_mask[nodes]]]
        vb = values[nodes[b_mask[nodes]]]
        va, vb = va[np.isfinite(va)], vb[np.isfinite(vb)]
        if va.size >= _MIN_CELLS and vb.size >= _MIN_CELLS:
            diffs.append(fn(va, vb))
    return np.asarray(diffs, float)


def _cell_signal(emap, values, kind, covariate, contrast, labels, null_maps, rng):
    a_label, b_label = contrast, "TP"
    a = values[emap.mask(a_label)]
    b = values[emap.mask(b_label)]
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    too = "too short" if a_label == "FN" else "too far"
    record = {
        "covariate": covariate,
        "kind": kind,
        "cells": {a_label: int(a.size), b_label: int(b.size)},
    }
    if kind == "continuous":
        effect = smd(a, b)
        scale = (
            math.sqrt(0.5 * (a.var(ddof=1) + b.var(ddof=1)))
            if min(a.size, b.size) > 1
            else 0
        )
        diffs = _per_failure_diffs(
            emap,
            values,
            a_label,
            b_label,
            lambda va, vb: (va.mean() - vb.mean()) / scale if scale > 0 else np.nan,
        )
        null = [
            smd(values[m.mask(a_label)], values[m.mask(b_label)]) for m in null_maps
        ]
        where = "high" if effect > 0 else "low"
        record.update(
            statistic=f"smd_{a_label.lower()}_vs_tp",
            effect_size=effect,
            direction=f"model runs {too} where {covariate} is {where}",
            effect_kind="smd",
        )
    else:
        ca = np.rint(a).astype(np.int64)
        cb = np.rint(b).astype(np.int64)
        classes = np.union1d(ca, cb)
        if ca.size == 0 or cb.size == 0 or classes.size == 0:
            return None
        diff = {int(c): float(np.mean(ca == c) - np.mean(cb == c)) for c in classes}
        code = max(diff, key=lambda c: (abs(diff[c]), -c))
        effect = diff[code]
        diffs = _per_failure_diffs(
            emap,
            values,
            a_label,
            b_label,
            lambda va, vb: float(
                np.mean(np.rint(va) == code) - np.mean(np.rint(vb) == code)
            ),
        )
        null = []
        for m in null_maps:
            na, nb = values[m.mask(a_label)], values[m.mask(b_label)]
            na, nb = na[np.isfinite(na)], nb[np.isfinite(nb)]
            if na.size and nb.size:
                null.append(
                    float(np.mean(np.rint(na) == code) - np.mean(np.rint(nb) == code))
                )
        lab = _label(covariate, code, labels)
        record.update(
            statistic=f"share_{a_label.lower()}_vs_tp",
            effect_size=effect,
            direction=(
                f"model runs {too} over {lab}"
                if effect > 0
                else f"model runs {too} away from {lab}"
            ),
            effect_kind="share",
            **{"class": int(code), "cramers_v": cramers_v(ca, cb)},
        )
    record["p_value"] = signflip_p(diffs, rng=rng)
    record["p_method"] = "sign-flip permutation over failures"
    record["units"] = int(np.isfinite(diffs).sum())
    null = [v for v in null if np.isfinite(v)]
    record["null_effect_size"] = max(null, key=abs) if null else None
    return record


def _traits(emap, covariates, kinds, labels, volumes, high_quantile=0.75):
    """Per-failure traits: ``[(name, covariate, kind, values, class)]``."""
    paths = emap.paths()
    out = []
    if volumes:
        vol = [volumes.get(k, math.nan) for k in emap.failures]
        out.append(("volume", "volume", "failure", np.asarray(vol, float), None))
    zone = emap.zone

    def share(selector):
        return np.asarray(
            [float(np.mean(selector[p])) if p.size else math.nan for p in paths]
        )

    for name, values in covariates.items():
        kind = kinds.get(name, "continuous")
        if kind == "categorical":
            codes = np.where(np.isfinite(values), np.rint(values), -1).astype(np.int64)
            present = np.unique(codes[zone & (codes >= 0)])
            for code in present.tolist():
                lab = _label(name, code, labels)
                out.append(
                    (
                        f"share of path over {lab}",
                        name,
                        kind,
                        share(codes == code),
                        code,
                    )
                )
        else:
            v = values[zone]
            v = v[np.isfinite(v)]
            if v.size < 10 or np.ptp(v) == 0:
                continue
            cut = float(np.quantile(v, high_quantile))
            with np.errstate(invalid="ignore"):
                sel = values >= cut
            out.append(
                (
                    f"share of path where {name} >= {cut:.3g} (upper quartile)",
                    name,
                    kind,
                    share(sel),
                    None,
                )
            )
    return out


def _trait_signal(trait, emap, null_errors, rng):
    name, covariate, kind, values, code = trait
    err = emap.runout_errors()
    rho, p = spearman_permutation_p(values, err, rng=rng)
    if not np.isfinite(rho):
        return None
    null = []
    for e in null_errors:
        r, _ = spearman_permutation_p(values, e, n_perm=1)
        if np.isfinite(r):
            null.append(r)
    more = (
        "a larger volume"
        if name == "volume"
        else "more " + name.removeprefix("share of ")
    )
    record = {
        "covariate": covariate,
        "kind": kind,
        "statistic": "spearman_runout",
        "trait": name,
        "effect_size": rho,
        "effect_kind": "spearman",
        "direction": f"model runs too {'far' if rho > 0 else 'short'} on failures with {more}",  # noqa: E501
        "p_value": p,
        "p_method": "permutation over failures",
        "units": int(np.sum(np.isfinite(values) & np.isfinite(err))),
        "null_effect_size": max(null, key=abs) if null else None,
    }
    if code is not None:
        record["class"] = int(code)
    return record


def covariate_signals(
    emap,
    covariates,
    kinds,
    *,
    sources=None,
    labels=None,
    volumes=None,
    null_maps=(),
    seed=0,
):
    """Every covariate signal of an error map, strongest first.

    Parameters
    ----------
    emap : ErrorMap
        Errors of the calibrated baseline.
    covariates : dict of str to ndarray
        Values at node (NaN: no data): the area's and the DEM-derived ones.
    kinds : dict of str to str
        ``"continuous"`` or ``"categorical"`` per covariate.
    sources : dict of str to str, optional
        ``"area"`` or ``"dem"`` per covariate, copied into the records.
    labels : dict of str to dict, optional
        Class labels of the categorical covariates.
    volumes : dict of int to float, optional
        Failure volumes (m3), for the volume trait.
    null_maps : sequence of ErrorMap
        Maps of runs at neighbouring parameters against the calibrated run.
    seed : int
        Seed of the permutation tests.

    Returns
    -------
    list of dict
        ``covariate, kind, statistic, effect_size, direction, p_value,
        p_adjusted, null_effect_size, strong`` and details (``class``,
        ``cramers_v``, ``trait``, ``units``, ``cells``, ``source``).
    """
    rng = np.random.default_rng(seed)
    records = []
    for name, values in covariates.items():
        kind = kinds.get(name, "continuous")
        values = np.asarray(values, float)
        for contrast in ("FN", "FP"):
            rec = _cell_signal(
                emap, values, kind, name, contrast, labels, null_maps, rng
            )
            if rec is not None and rec["effect_size"] is not None:
                if np.isfinite(rec["effect_size"]):
                    records.append(rec)
    null_errors = [m.runout_errors() for m in null_maps]
    for trait in _traits(emap, covariates, kinds, labels, volumes):
        rec = _trait_signal(trait, emap, null_errors, rng)
        if rec is not None:
            records.append(rec)
    adjusted = holm([r["p_value"] for r in records])
    for rec, padj in zip(records, adjusted, strict=True):
        rec["p_adjusted"] = padj if np.isfinite(padj) else None
        if rec["p_value"] is not None and not np.isfinite(rec["p_value"]):
            rec["p_value"] = None
        rec["source"] = (sources or {}).get(rec["covariate"], "failure")
        rec["strength"] = _strength(rec)
        rec["strong"] = _is_strong(rec)
    records.sort(key=lambda r: (not r["strong"], -r["strength"]))
    return records


def _strength(rec):
    """Effect over its strong-signal threshold, and over the null's size."""
    minimum = STRONG["min_effect"][rec["effect_kind"]]
    size = abs(rec["effect_size"])
    null = rec["null_effect_size"]
    excess = size / minimum
    if null is not None:
        excess = min(excess, size / max(STRONG["null_factor"] * abs(null), 1e-9))
    return float(excess)


def _is_strong(rec):
    p = rec["p_adjusted"]
    return bool(p is not None and p < STRONG["p"] and rec["strength"] >= 1.0)
