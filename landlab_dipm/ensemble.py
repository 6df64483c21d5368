"""Ensembles over parameter ranges: a Latin hypercube with a fixed seed.

:class:`EnsembleDesign` (:mod:`scipy.stats.qmc`) gives the runs whose
footprints :mod:`landlab_dipm.probability` counts; its names are importable
from there too.
"""

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DEFAULT_SEED", "EnsembleDesign", "parse_ensemble"]

#: Seed of the Latin hypercube of an ensemble (the same design every time).
DEFAULT_SEED = 20


def parse_ensemble(text):
    """Ranges of an ensemble from ``name=lo:hi,name=lo:hi``.

    Names are model parameters (``manning_n``) or effect parameters
    (``water_uptake.reduction``).

    Returns
    -------
    dict of str to (float, float)

    Raises
    ------
    ValueError
        A malformed item, a non-number, ``lo >= hi``, a name given twice.

    Examples
    --------
    >>> parse_ensemble("manning_n=0.05:0.2, critical_angle_deg=4:10")
    {'manning_n': (0.05, 0.2), 'critical_angle_deg': (4.0, 10.0)}
    >>> parse_ensemble("manning_n=0.2:0.05")
    Traceback (most recent call last):
    ...
    ValueError: --ensemble: manning_n=0.2:0.05 runs backwards (lo 0.2 >= hi 0.05)
    """
    out = {}
    items = [t.strip() for t in str(text).split(",") if t.strip()]
    if not items:
        raise ValueError("--ensemble: no range given (name=lo:hi,...)")
    for item in items:
        name, eq, rng = item.partition("=")
        parts = rng.split(":")
        if not eq or not name.strip() or len(parts) != 2:
            raise ValueError(f"--ensemble: {item!r} is not name=lo:hi")
        try:
            lo, hi = (float(p) for p in parts)
        except ValueError:
            raise ValueError(
                f"--ensemble: {item!r}: lo and hi must be numbers"
            ) from None
        name = name.strip()
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"--ensemble: {item!r}: lo and hi must be finite")
        if lo >= hi:
            raise ValueError(
                f"--ensemble: {item} runs backwards (lo {lo:g} >= hi {hi:g})"
            )
        if name in out:
            raise ValueError(f"--ensemble: {name} is given twice")
        out[name] = (lo, hi)
    return out


def _latin_hypercube(d, runs, seed):
    from scipy.stats import qmc

    try:
        sampler = qmc.LatinHypercube(d=d, rng=seed)
    except TypeError:  # scipy < 1.15 names it seed
        sampler = qmc.LatinHypercube(d=d, seed=seed)
    return sampler.random(runs)


@dataclass(frozen=True)
class EnsembleDesign:
    """Runs sampled over parameter ranges by a Latin hypercube.

    It serves :class:`~landlab_dipm.study.Sweep` as a grid does: run ``i``
    has index ``(i,)``. Build it with :meth:`from_ranges`.

    Attributes
    ----------
    ranges : tuple of (str, float, float)
        Name, low and high end of each sampled parameter.
    samples : tuple of tuple of float
        One row of values per run, in the order of ``ranges``.
    effects : tuple of str
        Effect specs of every run (before the sampled effect parameters).
    seed : int
    """

    ranges: tuple
    samples: tuple
    effects: tuple = ()
    seed: int = DEFAULT_SEED

    @classmethod
    def from_ranges(cls, ranges, runs, *, seed=DEFAULT_SEED, effects=()):
        """Check the ranges and draw ``runs`` points.

        Each range is cut into ``runs`` equal strata and every stratum holds
        one run (:class:`scipy.stats.qmc.LatinHypercube`, scrambled, seeded).

        Parameters
        ----------
        ranges : dict of str to (float, float) or str
            ``{name: (lo, hi)}``, or the text of :func:`parse_ensemble`.
        runs : int
            Number of runs, at least 1.
        seed : int
        effects : sequence of str
            Effect specs for every run; an effect named by a sampled
            ``NAME.PARAM`` but not here is added with its defaults.

        Raises
        ------
        ValueError
            Unknown parameters, a range outside a parameter's bounds
            (``manning_n <= 0``...), ``runs < 1``.

        Examples
        --------
        >>> d = EnsembleDesign.from_ranges(
        ...     {"manning_n": (0.05, 0.2), "critical_angle_deg": (4, 10)}, 4)
        >>> d.size, d.names
        (4, ('manning_n', 'critical_angle_deg'))
        >>> sorted(int((p["manning_n"] - 0.05) // 0.0375)
        ...        for p in map(d.point, d.indices()))
        [0, 1, 2, 3]
        """
        from .study import ParameterGrid

        if isinstance(ranges, str):
            ranges = parse_ensemble(ranges)
        if not ranges:
            raise ValueError("an ensemble needs at least one range")
        if isinstance(runs, bool) or not isinstance(runs, int | np.integer):
            raise ValueError(f"--runs must be a whole number, got {runs!r}")
        if runs < 1:
            raise ValueError(f"--runs must be at least 1, got {runs}")
        model, effect = {}, {}
        for name, (lo, hi) in ranges.items():
            if not float(lo) < float(hi):
                raise ValueError(f"{name}: range {lo:g}:{hi:g} runs backwards")
            table = effect if "." in name else model
            table[name] = f"{float(lo)!r}:{float(hi)!r}:2"
        # the grid of the two ends checks names and bounds, and adds effects
        check = ParameterGrid.from_ranges(model, effects, effect_params=effect)
        names = check.names
        lo = np.array([check.dims[i][1][0] for i in range(len(names))])
        hi = np.array([check.dims[i][1][1] for i in range(len(names))])
        unit = _latin_hypercube(len(names), int(runs), int(seed))
        values = lo + unit * (hi - lo)
        samples = tuple(
            tuple(float(f"{v:.12g}") for v in row) for row in values.tolist()
        )
        bounds = tuple(
            (n, float(a), float(b)) for n, a, b in zip(names, lo, hi, strict=True)
        )
        return cls(bounds, samples, tuple(check.effects), int(seed))

    @property
    def names(self):
        """Names of the sampled parameters."""
        return tuple(name for name, _, _ in self.ranges)

    @property
    def dims(self):
        """``(name, values of every run)`` of each parameter."""
        return tuple(
            (name, tuple(row[i] for row in self.samples))
            for i, name in enumerate(self.names)
        )

    @property
    def shape(self):
        """``(runs,)``."""
        return (len(self.samples),)

    @property
    def size(self):
        """Number of runs."""
        return len(self.samples)

    def indices(self):
        """``[(0,), (1,), ...]``."""
        return [(i,) for i in range(self.size)]

    def point(self, index):
        """``{parameter: value}`` of run ``index``."""
        (i,) = index
        return dict(zip(self.names, self.samples[i], strict=True))

    def run_inputs(self, index):
        """``(params, effect_specs)`` of run ``index``."""
        from .study import point_inputs

        return point_inputs(self.point(index), self.effects)

    def describe(self):
        """The design as JSON-able data (for ``probability.json``)."""
        return {
            "method": "latin_hypercube",
            "runs": self.size,
            "seed": self.seed,
            "ranges": {n: [a, b] for n, a, b in self.ranges},
            "effects": list(self.effects),
        }
