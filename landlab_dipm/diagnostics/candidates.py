"""Candidate effects: every effect that describes itself, on every covariate it takes.

A candidate is an effect bound to one covariate with fixed settings, its
strength left to fit (:class:`Candidate`). The effects say how they are
proposed (``landlab_dipm.effects``: ``strength``, ``levels``, ``lengthens``,
``covariate_kinds``, ``screen``, :meth:`~landlab_dipm.effects.Effect.candidate_forms`);
this module reads what the calibrated baseline's errors say of each
covariate (:class:`CovariateEvidence`) and asks every effect class of
:func:`~landlab_dipm.effects.candidate_classes` (the built-ins first, then a
user's, in the order they were defined). The families and their
cross-validation over failures are in :mod:`.crossval`.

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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..effects.base import Effect, candidate_classes
from .crossval import SIGNIFICANCE, Family, cross_validate, failure_units, make_folds

__all__ = [
    "SIGNIFICANCE",
    "LENGTH_UNITS",
    "N_VALUES",
    "ICR_VALUES",
    "SCREEN",
    "SCREEN_OFFSETS",
    "Candidate",
    "CovariateEvidence",
    "VariantGrid",
    "Family",
    "failure_units",
    "make_folds",
    "cross_validate",
    "propose_candidates",
    "wet_cuts",
    "wet_threshold",
]

#: The (n, i_cr) grid every calibration searches (index steps are the local moves).
N_VALUES = (0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12, 0.15, 0.2, 0.25, 0.3)
ICR_VALUES = (2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0)

#: Strength index of the screen of an effect that does not say otherwise
#: (:attr:`Effect.screen <landlab_dipm.effects.Effect.screen>`: the middle of
#: five levels).
SCREEN = Effect.screen
#: Grid steps (n, i_cr) of the screen's points from the baseline's best, in
#: the direction of shorter runout for an effect that lengthens it (longer
#: for one that shortens it): a calibrated baseline has already bent its
#: parameters towards what the missing effect does, i_cr by several degrees
#: where the effect is strong, or n (a baseline that lacks entrained volume
#: calibrates to a low n, 0.04 where the truth has 0.1). Steps of 1, 2 and 4
#: in i_cr, 2 and 4 in n. When time is short the first ones are left out.
SCREEN_OFFSETS = ((0, 1), (2, 0), (0, 2), (4, 0), (0, 4))
#: Zone quantiles tried as the wet threshold of a water_uptake candidate on
#: a continuous covariate (see :func:`wet_threshold`); the strength of the
#: candidate is then its ``reduction``.
WET_QUANTILES = tuple(round(0.3 + 0.05 * k, 2) for k in range(13))
#: The threshold's quantile when no quantile shows the contrast.
WET_QUANTILE = 0.6


def _merged(parts):
    """One dict of settings from several, dict values joined key by key."""
    out = {}
    for part in parts:
        for key, value in part.items():
            if isinstance(value, dict) and isinstance(out.get(key), dict):
                out[key] = {**out[key], **value}
            else:
                out[key] = value
    return out


class VariantGrid(Sequence):
    """The variants of several settings searched together: every combination
    of one entry from each axis, as one sequence (the last axis fastest).

    Each axis is a tuple of dicts overriding a candidate's ``fixed``
    settings; a combination is their union, dict-valued settings joined key
    by key (one factor a class makes one ``factor_by_class``). The local
    search moves one axis by one entry at a time (:meth:`neighbours`).

    Examples
    --------
    >>> grid = VariantGrid(([{"f": {1: 0.5}}, {"f": {1: 2.0}}],
    ...                     [{"f": {2: 0.5}}, {"f": {2: 1.0}}, {"f": {2: 2.0}}]))
    >>> len(grid), grid.shape
    (6, (2, 3))
    >>> grid[grid.index((1, 0))]
    {'f': {1: 2.0, 2: 0.5}}
    >>> [grid.unravel(t) for t in grid.neighbours(grid.index((0, 1)))]
    [(1, 1), (0, 0), (0, 2)]
    """

    def __init__(self, axes):
        self.axes = tuple(tuple(dict(e) for e in axis) for axis in axes)
        if not self.axes or not all(self.axes):
            raise ValueError("a VariantGrid needs at least one non-empty axis")
        self.shape = tuple(len(axis) for axis in self.axes)

    def __len__(self):
        return int(np.prod(self.shape))

    def index(self, multi):
        """The flat index of one entry per axis."""
        return int(np.ravel_multi_index(tuple(multi), self.shape))

    def unravel(self, t):
        """The entry of each axis at flat index ``t``."""
        return tuple(int(k) for k in np.unravel_index(int(t), self.shape))

    def __getitem__(self, t):
        if not -len(self) <= t < len(self):
            raise IndexError(t)
        multi = self.unravel(t % len(self))
        return _merged(axis[k] for axis, k in zip(self.axes, multi, strict=True))

    def neighbours(self, t):
        """Flat indices one entry away along one axis, axis by axis."""
        multi = self.unravel(t)
        out = []
        for d, n in enumerate(self.shape):
            for step in (-1, 1):
                k = multi[d] + step
                if 0 <= k < n:
                    out.append(self.index((*multi[:d], k, *multi[d + 1 :])))
        return out


@dataclass
class Candidate:
    """An effect bound to a covariate, with fixed settings.

    ``fixed`` holds the effect parameters other than the strength; the spec
    of strength level ``i`` is :meth:`spec`. ``effect`` is the effect's
    name; its class (``effect_class``) is the built-in of that name unless
    given. The strength's name, levels, screen and direction default to the
    class's (:class:`~landlab_dipm.effects.Effect`).
    """

    effect: str
    covariate: str
    fixed: dict
    why: str = ""
    levels: tuple = ()
    #: Alternatives of one fixed setting, searched as a third axis by the
    #: local search (the wet threshold of a continuous covariate, ascending):
    #: each a dict overriding ``fixed``; ``variant`` is the one read from the
    #: errors, where the screen runs. A :class:`VariantGrid` searches several
    #: settings together (a factor for every class), one axis at a time.
    variants: Sequence = ({},)
    variant: int = 0
    strength: str = ""
    #: +1 if the effect lengthens the runout (so i_cr must rise to
    #: compensate), -1 if it shortens it; 0: the class's.
    lengthens: int = 0
    effect_class: type = None
    #: Strength index of the screen; None: the class's.
    screen: int = None

    def __post_init__(self):
        if self.effect_class is None:
            from ..effects.registry import BUILTIN_EFFECTS

            self.effect_class = BUILTIN_EFFECTS[self.effect]
        cls = self.effect_class
        self.levels = tuple(self.levels or cls.levels)
        self.strength = self.strength or cls.strength
        self.lengthens = self.lengthens or cls.lengthens
        self.screen = cls.screen if self.screen is None else self.screen
        # a form with its own, fewer levels screens at their middle
        if not 0 <= self.screen < len(self.levels):
            self.screen = len(self.levels) // 2

    @classmethod
    def of(cls, effect_class, covariate, form):
        """The candidate of one of ``effect_class.candidate_forms``: a form
        with ``axes`` (several settings, each a tuple of dicts) and ``start``
        (an entry of each) searches them together (:class:`VariantGrid`)."""
        form = dict(form)
        if "axes" in form:
            variants = VariantGrid(form.pop("axes"))
            form["variant"] = variants.index(form.pop("start"))
        else:
            variants = tuple(form.pop("variants", ({},)))
        return cls(
            effect_class.name,
            covariate,
            dict(form.pop("fixed")),
            why=form.pop("why", ""),
            levels=tuple(form.pop("levels", ())),
            variants=variants,
            variant=int(form.pop("variant", 0)),
            lengthens=int(form.pop("lengthens", 0)),
            effect_class=effect_class,
        )

    @property
    def covariates(self):
        """The covariates the candidate acts through (its own, then the
        holding one of a two-covariate candidate)."""
        hold = self.fixed.get("hold_covariate")
        return (self.covariate,) if hold is None else (self.covariate, hold)

    @property
    def axes(self):
        """How many settings the local search moves besides strength and
        ``i_cr`` (0 or 1, or the axes of a :class:`VariantGrid`)."""
        if isinstance(self.variants, VariantGrid):
            return len(self.variants.shape)
        return int(len(self.variants) > 1)

    def variant_neighbours(self, t):
        """Variant indices one step from ``t`` (one axis at a time)."""
        if isinstance(self.variants, VariantGrid):
            return self.variants.neighbours(t)
        return [u for u in (t - 1, t + 1) if 0 <= u < len(self.variants)]

    @property
    def label(self):
        """Name of the candidate, with the settings read from the errors."""
        return self.label_of({**self.fixed, **self.variants[self.variant]})

    def label_of(self, settings):
        """Name of the candidate with ``settings`` (a fitted threshold)."""
        extra = ""
        if settings.get("factor_by_class"):
            extra = (
                " per class ("
                + ", ".join(
                    f"{c} x{f:g}"
                    for c, f in sorted(settings["factor_by_class"].items())
                )
                + ")"
            )
        elif settings.get("classes"):
            way = "rougher" if self.lengthens < 0 else "smoother"
            extra = f" class {settings['classes'][0]} {way}"
        elif settings.get("wet_classes"):
            extra = f" class {settings['wet_classes'][0]}"
        elif "threshold" in settings:
            extra = f" >= {settings['threshold']:g}"
            if settings.get("ramp"):
                extra += f" ramp {settings['ramp']:g}"
        if settings.get("hold_covariate"):
            shares = settings.get("share_by_class") or {}
            extra += (
                f" held by {settings['hold_covariate']} ("
                + ", ".join(f"{c} x{v:g}" for c, v in sorted(shares.items()))
                + ")"
            )
        return f"{self.effect} x {self.covariate}{extra}"

    @property
    def strength_name(self):
        """The parameter the candidate fits."""
        return self.strength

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
        from ..effects.registry import effect_to_spec

        return effect_to_spec(self.effect_class(**self.settings(level, variant)))


def _class_shares(values, mask):
    v = values[mask]
    v = v[np.isfinite(v)]
    codes = np.rint(v).astype(np.int64)
    if codes.size == 0:
        return {}
    u, c = np.unique(codes, return_counts=True)
    return {int(a): float(b) / codes.size for a, b in zip(u, c, strict=True)}


def _usable(in_zone, min_share=0.02):
    """The classes (codes >= 0) of at least ``min_share`` of the zone."""
    return sorted(c for c, share in in_zone.items() if share >= min_share and c >= 0)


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


class CovariateEvidence:
    """What the calibrated baseline's errors say of one covariate.

    Handed to :meth:`~landlab_dipm.effects.Effect.candidate_forms`.

    Attributes
    ----------
    name : str
    kind : str
        ``"categorical"`` or ``"continuous"``.
    units : str or None
        As ``area.toml`` declares them.
    values : ndarray
        At node.
    """

    def __init__(self, name, values, kind, emap, signals=(), units=None):
        self.name = name
        self.values = np.asarray(values, float)
        self.kind = kind
        self.units = units
        self._emap = emap
        self._signals = signals

    def _shares(self):
        emap, v = self._emap, self.values
        return (
            _class_shares(v, emap.zone),
            {k: _class_shares(v, emap.mask(k)) for k in ("FP", "FN", "TP")},
            _rho_by_class(self._signals, self.name),
        )

    def extreme_classes(self):
        """``(rough, smooth)``: among the classes with at least 2 % of the zone,
        those of the largest and of the smallest Spearman rho of a failure's
        share of path over the class with its runout error (cell shares of FP
        minus FN breaking ties); ``(None, None)`` without such a class."""
        in_zone, err, rho = self._shares()
        usable = _usable(in_zone)
        if not usable:
            return None, None
        fp, fn = err["FP"], err["FN"]
        rough = max(
            usable, key=lambda c: (rho.get(c, 0.0), fp.get(c, 0) - fn.get(c, 0), -c)
        )
        smooth = min(
            usable, key=lambda c: (rho.get(c, 0.0), fp.get(c, 0) - fn.get(c, 0), c)
        )
        return rough, smooth

    def usable_classes(self):
        """The classes with at least 2 % of the zone, ascending."""
        return _usable(_class_shares(self.values, self._emap.zone))

    def wettest_class(self):
        """The class of the smallest rho (cell shares of TP minus FN breaking
        ties) among those in the zone; None without one."""
        in_zone, err, rho = self._shares()
        present = [c for c, s in in_zone.items() if c >= 0]
        if not present:
            return None
        tp, fn = err["TP"], err["FN"]
        return min(
            present, key=lambda c: (rho.get(c, 0.0), tp.get(c, 0) - fn.get(c, 0), c)
        )

    def minimum(self):
        """The covariate's smallest value (NaN ignored)."""
        return float(np.nanmin(self.values))

    def wet_thresholds(self):
        """``(cut, cuts)``: the threshold read from the errors
        (:func:`wet_threshold`) and the thresholds the search may take
        (:func:`wet_cuts`, ``cut`` among them); None when ``cut`` is the zone's
        smallest value."""
        zone = self._emap.zone
        v = self.values[zone]
        v = v[np.isfinite(v)]
        cut = wet_threshold(self.values, self._emap)
        if not cut > np.min(v):
            return None
        cuts = [t for t in wet_cuts(self.values, zone) if t > np.min(v)]
        if cut not in cuts:
            cuts = sorted({*cuts, cut})
        return cut, cuts

    def ramp_widths(self):
        """Ramps a wet candidate may take: 0 (the step), then half, one and
        two interquartile ranges of the covariate over the zone (4
        significant digits, distinct, ascending).

        Examples
        --------
        >>> from types import SimpleNamespace
        >>> v = np.linspace(0.0, 1.0, 101)
        >>> ev = CovariateEvidence("w", v, "continuous",
        ...                        SimpleNamespace(zone=np.ones(101, bool)))
        >>> ev.ramp_widths()
        (0.0, 0.25, 0.5, 1.0)
        """
        v = self.values[self._emap.zone]
        v = v[np.isfinite(v)]
        iqr = float(np.subtract(*np.quantile(v, [0.75, 0.25])))
        widths = {0.0} | {float(f"{k * iqr:.4g}") for k in (0.5, 1.0, 2.0) if iqr > 0}
        return tuple(sorted(widths))

    def is_length(self):
        """Whether the covariate is a length (:data:`LENGTH_UNITS`) or
        declares no units."""
        return self.units is None or self.units.strip().lower() in LENGTH_UNITS

    def has_contrast(self):
        """A continuous covariate: at least 10 values in the zone, not all equal."""
        v = self.values[self._emap.zone]
        v = v[np.isfinite(v)]
        return v.size >= 10 and np.ptp(v) > 0


def propose_candidates(emap, covariates, kinds, signals=(), *, labels=None, units=None):
    """Every effect that describes itself on every covariate it takes.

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
        Covariate by covariate; on each, the built-ins in the order of
        :data:`~landlab_dipm.effects.BUILTIN_EFFECTS`, then the other classes
        of :func:`~landlab_dipm.effects.candidate_classes`.

    Notes
    -----
    A continuous covariate with fewer than 10 values in the zone, or all
    equal, takes no candidate. The built-ins (their
    :meth:`~landlab_dipm.effects.Effect.candidate_forms`):

    - ``landcover_roughness`` x categorical, twice: *rougher* (``factor`` >
      1) on the class of the largest rho, and *smoother* (``factor`` < 1) on
      the class of the smallest (:meth:`CovariateEvidence.extreme_classes`);
    - ``water_uptake`` x categorical: wet is the class of the smallest rho
      (strength: ``reduction``);
    - ``water_uptake`` x continuous: wet at or above :func:`wet_threshold`
      (strength: ``reduction``), with the other thresholds of
      :func:`wet_cuts` and the ramps of :meth:`CovariateEvidence.ramp_widths`
      as its two axes for the local search (a :class:`VariantGrid`);
    - ``bed_entrainment`` x continuous (non-negative) that is a length
      (:data:`LENGTH_UNITS`) or declares no units: the covariate is the
      erodible depth (m), strength ``E``;
    - ``landcover_roughness`` x categorical with at least three classes: a
      factor for every class, fitted class by class (a :class:`VariantGrid`);
    - two covariates together, the continuous and the categorical one whose
      signals come first of their kind
      (:meth:`~landlab_dipm.effects.Effect.pair_forms`): ``water_uptake``
      wet at or above a threshold of the first, each class of the second
      holding its own share of the softening.
    """
    from ..effects.registry import BUILTIN_EFFECTS

    units = units or {}
    builtin = list(BUILTIN_EFFECTS.values())
    classes = builtin + [c for c in candidate_classes() if c not in builtin]
    out = []
    evidences = {}
    for name, values in covariates.items():
        kind = "categorical" if kinds.get(name) == "categorical" else "continuous"
        evidence = CovariateEvidence(
            name, values, kind, emap, signals, units=units.get(name)
        )
        if kind != "categorical" and not evidence.has_contrast():
            continue
        evidences[name] = evidence
        for cls in classes:
            if kind not in cls.covariate_kinds:
                continue
            out.extend(
                Candidate.of(cls, name, form) for form in cls.candidate_forms(evidence)
            )
    pair = _signal_pair(signals, evidences)
    if pair is not None:
        for cls in classes:
            out.extend(
                Candidate.of(cls, pair[0].name, form) for form in cls.pair_forms(*pair)
            )
    return out


def _signal_pair(signals, evidences):
    """``(continuous, categorical)`` evidence: the covariate of each kind
    whose signal comes first (signals are strongest first); None without
    both."""
    first = {}
    for sig in signals or ():
        ev = evidences.get(sig["covariate"])
        if ev is not None:
            first.setdefault(ev.kind, ev)
    if "continuous" in first and "categorical" in first:
        return first["continuous"], first["categorical"]
    return None
