r"""Candidate effects, calibrated and scored with cross-validation over failures.

**A family** is a model with its evaluated parameter sets: the baseline (the
``(n, i_cr)`` points of the calibration) or one candidate, a built-in effect
bound to one covariate (``water_uptake`` on ``landcover`` class 4, ...)
together with its strength and the local ``(n, i_cr)`` it was run at. A
candidate family also holds every baseline run (the effect switched off), so
a candidate can only choose to add something.

**Cross-validation over failures.** One run simulates every failure, so one
parameter set gives the scores of every failure at once: every simulated or
observed cell is given to the failure nearest to it through the zone
(:func:`~.runs.zone_partition`), so the failures' TP, FP and FN add up to the
area's. The failures are split into ``k`` folds; on each
fold, a family is *fitted* by choosing, among its evaluated parameter sets,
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

The class a candidate acts on (roughness, wet class) and the first threshold
of a continuous wet covariate are read from the baseline's errors on all
failures, before the folds: a small optimism the thresholds above are meant
to absorb (a decoy and a control area are in the tests). The wet threshold
read so is only where the search starts: the baseline's errors lie at the
distal ends, on the wettest ground, above where the water is taken up, so the
error contrast keeps rising into the covariate's upper tail. The local search
moves the threshold by zone-quantile steps (:func:`wet_cuts`) like the
strength, and the folds fit it with the other parameters.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

__all__ = [
    "SIGNIFICANCE",
    "LENGTH_UNITS",
    "N_VALUES",
    "ICR_VALUES",
    "STRENGTHS",
    "Candidate",
    "Family",
    "failure_units",
    "make_folds",
    "cross_validate",
    "propose_candidates",
    "wet_cuts",
    "wet_threshold",
]

#: When a candidate counts (see the module docstring).
SIGNIFICANCE = {"min_gain": 2.0, "positive_folds": 0.8, "p": 0.05}

#: The (n, i_cr) grid every calibration searches (index steps are the local moves).
N_VALUES = (0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12, 0.15, 0.2, 0.25, 0.3)
ICR_VALUES = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0)

#: Strength levels of each built-in effect (the parameter a candidate fits).
STRENGTHS = {
    "landcover_roughness": ("factor", (1.5, 2.0, 3.0, 4.5, 7.0)),
    "landcover_smoothness": ("factor", (0.67, 0.5, 0.33, 0.22, 0.15)),
    "water_uptake": ("reduction", (0.2, 0.35, 0.5, 0.65, 0.8)),
    "bed_entrainment": ("E", (0.003, 0.006, 0.012, 0.025, 0.05)),
}
#: Strength index of the screen (the middle of five levels).
SCREEN = 2
#: Grid steps (n, i_cr) of the screen's points from the baseline's best, in
#: the direction of shorter runout for an effect that lengthens it (longer
#: for one that shortens it): a calibrated baseline has already bent its
#: parameters towards what the missing effect does, i_cr by several degrees
#: where the effect is strong, or n (a baseline that lacks entrained volume
#: calibrates to a low n, 0.04 where the truth has 0.1). Steps of 1, 2 and 4
#: in i_cr, 2 and 4 in n. When time is short the first ones are left out.
SCREEN_OFFSETS = ((0, 1), (2, 0), (0, 2), (4, 0), (0, 4))
#: Uptake rate (1/s) of the water_uptake candidates: fast, so that "wet" acts at once.
WATER_RATE = 0.2
#: Zone quantiles tried as the wet threshold of a water_uptake candidate on
#: a continuous covariate (see :func:`wet_threshold`); the strength of the
#: candidate is then its ``reduction``.
WET_QUANTILES = tuple(round(0.3 + 0.05 * k, 2) for k in range(13))
#: The threshold's quantile when no quantile shows the contrast.
WET_QUANTILE = 0.6


@dataclass
class Candidate:
    """A built-in effect bound to a covariate, with fixed settings.

    ``fixed`` holds the effect parameters other than the strength; the spec
    of strength level ``i`` is :meth:`spec`.
    """

    effect: str
    covariate: str
    fixed: dict
    why: str = ""
    levels: tuple = ()
    #: Alternatives of one fixed setting, searched as a third axis by the
    #: local search (the wet threshold of a continuous covariate, ascending):
    #: each a dict overriding ``fixed``; ``variant`` is the one read from the
    #: errors, where the screen runs.
    variants: tuple = ({},)
    variant: int = 0

    def __post_init__(self):
        if not self.levels:
            self.levels = STRENGTHS[self.effect][1]

    @property
    def lengthens(self):
        """+1 if the effect lengthens the runout (so i_cr must rise to
        compensate), -1 if it shortens it."""
        if self.effect == "landcover_roughness":
            return -1 if self.levels[0] >= 1.0 else 1
        return 1

    @property
    def label(self):
        """Name of the candidate, with the settings read from the errors."""
        return self.label_of({**self.fixed, **self.variants[self.variant]})

    def label_of(self, settings):
        """Name of the candidate with ``settings`` (a fitted threshold)."""
        extra = ""
        if "classes" in settings:
            way = "rougher" if self.lengthens < 0 else "smoother"
            extra = f" class {settings['classes'][0]} {way}"
        elif settings.get("wet_classes"):
            extra = f" class {settings['wet_classes'][0]}"
        elif "threshold" in settings:
            extra = f" >= {settings['threshold']:g}"
        return f"{self.effect} x {self.covariate}{extra}"

    strength: str = ""

    @property
    def strength_name(self):
        return self.strength or STRENGTHS[self.effect][0]

    def settings(self, level, variant=None):
        """Effect parameters at strength index ``level`` and variant index
        ``variant`` (default: the one read from the errors)."""
        v = self.variant if variant is None else variant
        return {
            **self.fixed,
            **self.variants[v],
            self.strength_name: self.levels[level],
        }

    def spec(self, level, variant=None):
        """Effect spec at strength index ``level`` (and ``variant``)."""
        from ..effects.registry import BUILTIN_EFFECTS, effect_to_spec

        cls = BUILTIN_EFFECTS[self.effect]
        return effect_to_spec(cls(**self.settings(level, variant)))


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

    def best(self):
        """Index of the best run by whole-area accuracy (first of ties)."""
        acc = [
            r["accuracy_index"] if r["accuracy_index"] is not None else -1
            for r in self.results
        ]
        return int(np.argmax(acc))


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
    t = tp[:, cols].sum(axis=1)
    d = t + fp[:, cols].sum(axis=1) + fn[:, cols].sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(d > 0, 100.0 * t / d, np.nan)


def _fit(mats, train):
    """Index of the run with the best pooled training accuracy (first of ties)."""
    acc = _pooled(*mats, train)
    return int(np.argmax(np.where(np.isnan(acc), -1.0, acc)))


def _counts(mats, i, cols):
    return np.array([m[i, cols].sum() for m in mats])


def _acc_of(counts):
    tp, fp, fn = counts
    d = tp + fp + fn
    return 100.0 * tp / d if d > 0 else math.nan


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
            c = _counts(m_c, _fit(m_c, train), test)
            b = _counts(m_b, _fit(m_b, train), test)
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


# ------------------------------------------------------------ candidates


def _class_shares(values, mask):
    v = values[mask]
    v = v[np.isfinite(v)]
    codes = np.rint(v).astype(np.int64)
    if codes.size == 0:
        return {}
    u, c = np.unique(codes, return_counts=True)
    return {int(a): float(b) / codes.size for a, b in zip(u, c, strict=True)}


def wet_cuts(values, zone, quantiles=WET_QUANTILES, min_share=0.05):
    """Thresholds a wet candidate may take: the zone quantiles ``quantiles``
    of a continuous covariate that leave at least ``min_share`` of the zone
    on each side, rounded to 4 significant digits, distinct and ascending.

    Examples
    --------
    >>> v = np.linspace(0.0, 1.0, 101)
    >>> [float(t) for t in wet_cuts(v, np.ones(101, bool), quantiles=(0.5, 0.9, 0.99))]
    [0.5, 0.9]
    """
    v = np.asarray(values, float)
    vz = v[zone & np.isfinite(v)]
    return sorted({float(f"{t:.4g}") for t in _quantile_cuts(vz, quantiles, min_share)})


def _quantile_cuts(vz, quantiles, min_share):
    """The quantiles ``quantiles`` of ``vz`` with at least ``min_share`` of
    the values on each side (unrounded, in the order of ``quantiles``)."""
    for q in quantiles:
        t = float(np.quantile(vz, q))
        share = (vz >= t).mean()
        if min_share <= share <= 1.0 - min_share:
            yield t


def wet_threshold(values, emap, quantiles=WET_QUANTILES, min_share=0.05):
    """Wet threshold of a continuous covariate, read from the baseline's errors.

    Wet ground makes the flows run farther than the calibrated baseline, so
    its cells carry the baseline's FN (observed, not reached) and the dry
    ones its FP. Of the zone quantiles ``quantiles`` of the covariate (each
    side keeping at least ``min_share`` of the zone), the threshold is the one
    with the largest contrast of the mean error code (FN +1, FP -1, TP 0)
    at or above it minus below it; the zone quantile :data:`WET_QUANTILE`
    when none has a positive contrast.

    Returns
    -------
    float
        Rounded to 4 significant digits.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> v = np.linspace(0.0, 1.0, 101)
    >>> fn = v >= 0.7                        # the model runs too short there
    >>> emap = SimpleNamespace(zone=np.ones(101, bool),
    ...                        mask=lambda k: fn if k == "FN" else ~fn & (v < 0.2))
    >>> float(wet_threshold(v, emap))
    0.7
    """
    zone = emap.zone
    v = np.asarray(values, float)
    code = np.zeros(v.size)
    code[emap.mask("FN")] = 1.0
    code[emap.mask("FP")] = -1.0
    ok = zone & np.isfinite(v)
    vz, cz = v[ok], code[ok]
    best, cut = 0.0, None
    for t in _quantile_cuts(vz, quantiles, min_share):
        above = vz >= t
        contrast = cz[above].mean() - cz[~above].mean()
        if contrast > best + 1e-12:
            best, cut = contrast, t
    if cut is None:
        cut = float(np.quantile(vz, WET_QUANTILE))
    return float(f"{cut:.4g}")


def _rho_by_class(signals, covariate):
    """``{class: Spearman rho of path share with the runout error}``."""
    return {
        sig["class"]: sig["effect_size"]
        for sig in signals or ()
        if sig["covariate"] == covariate
        and sig["statistic"] == "spearman_runout"
        and "class" in sig
    }


#: Units (``units`` in ``area.toml``) that make a covariate an erodible depth.
LENGTH_UNITS = frozenset({"m", "metre", "metres", "meter", "meters"})


def propose_candidates(emap, covariates, kinds, signals=(), *, labels=None, units=None):
    """Every built-in effect on every compatible covariate, settings from the data.

    Parameters
    ----------
    emap : ErrorMap
        Errors of the calibrated baseline.
    covariates, kinds : dict
        Covariate values at node and kinds (the area's and DEM-derived ones
        meant for candidates).
    signals : list of dict
        :func:`~.signals.covariate_signals` of the baseline (the per-failure
        correlations pick the classes).
    units : dict of str to str, optional
        Units of the covariates that declare them (``area.toml``).

    Returns
    -------
    list of Candidate

    Notes
    -----
    Among the classes with at least 2 % of the zone, using the Spearman rho
    of a failure's share of path over the class with its runout error (rho
    > 0: the model runs too far on failures that cross more of it), cell
    shares breaking ties:

    - ``landcover_roughness`` x categorical, twice: *rougher* (``factor`` >
      1) on the class of the largest rho, and *smoother* (``factor`` < 1) on
      the class of the smallest;
    - ``water_uptake`` x categorical: wet is the class of the smallest rho
      (strength: ``reduction``);
    - ``water_uptake`` x continuous: wet at or above :func:`wet_threshold`
      (strength: ``reduction``), with the other thresholds of
      :func:`wet_cuts` as its ``variants`` for the local search;
    - ``bed_entrainment`` x continuous (non-negative) that is a length
      (:data:`LENGTH_UNITS`) or declares no units: the covariate is the
      erodible depth (m), strength ``E``.
    """
    units = units or {}
    zone = emap.zone
    out = []
    for name, values in covariates.items():
        values = np.asarray(values, float)
        kind = kinds.get(name, "continuous")
        if kind == "categorical":
            in_zone = _class_shares(values, zone)
            fp = _class_shares(values, emap.mask("FP"))
            fn = _class_shares(values, emap.mask("FN"))
            tp = _class_shares(values, emap.mask("TP"))
            usable = [c for c, s in in_zone.items() if s >= 0.02 and c >= 0]
            rho = _rho_by_class(signals, name)
            if usable:
                rough = max(
                    usable,
                    key=lambda c: (rho.get(c, 0.0), fp.get(c, 0) - fn.get(c, 0), -c),
                )
                smooth = min(
                    usable,
                    key=lambda c: (rho.get(c, 0.0), fp.get(c, 0) - fn.get(c, 0), c),
                )
                out.append(
                    Candidate(
                        "landcover_roughness",
                        name,
                        {"covariate": name, "classes": (rough,)},
                        why="paths over it go with running too far",
                    )
                )
                out.append(
                    Candidate(
                        "landcover_roughness",
                        name,
                        {"covariate": name, "classes": (smooth,)},
                        why="paths over it go with running too short",
                        levels=STRENGTHS["landcover_smoothness"][1],
                    )
                )
            present = [c for c, s in in_zone.items() if c >= 0]
            if present:
                wet = min(
                    present,
                    key=lambda c: (rho.get(c, 0.0), tp.get(c, 0) - fn.get(c, 0), c),
                )
                out.append(
                    Candidate(
                        "water_uptake",
                        name,
                        {"covariate": name, "wet_classes": (wet,), "rate": WATER_RATE},
                        why="paths over it go with running too short",
                    )
                )
        else:
            v = values[zone]
            v = v[np.isfinite(v)]
            if v.size < 10 or np.ptp(v) == 0:
                continue
            cut = wet_threshold(values, emap)
            if cut > np.min(v):
                cuts = [t for t in wet_cuts(values, zone) if t > np.min(v)]
                if cut not in cuts:
                    cuts = sorted({*cuts, cut})
                out.append(
                    Candidate(
                        "water_uptake",
                        name,
                        {"covariate": name, "rate": WATER_RATE},
                        why=f"wet at or above a threshold (the baseline runs "
                        f"too short above {cut:g}; fitted from there)",
                        variants=tuple({"threshold": t} for t in cuts),
                        variant=cuts.index(cut),
                    )
                )
            unit = units.get(name)
            is_depth = unit is None or unit.strip().lower() in LENGTH_UNITS
            if is_depth and np.nanmin(values) >= 0:
                out.append(
                    Candidate(
                        "bed_entrainment",
                        name,
                        {"covariate": name},
                        why="the covariate as erodible depth (m)",
                    )
                )
    return out
