"""Probability maps: the fraction of a set of runs that reach each cell.

One run is one answer. A set of runs, each with other parameters, gives at
every cell the fraction of runs that reached it (``reach_probability``) and
the fraction that left a deposit on it (``deposit_probability``): AvaFrame's
probability analysis, r.avaflow's impact indicator index and
MassWastingRunout's probability maps do the same. Two sets are offered:

- the **near-best set** of a sweep or calibration: every run within
  ``margin`` accuracy points of the best (:func:`near_best_indices`, as in
  :func:`~landlab_dipm.study.calibrate`);
- an **ensemble** over parameter ranges the user gives, sampled by a Latin
  hypercube (:class:`EnsembleDesign`, :mod:`scipy.stats.qmc`, fixed seed).

The runs are those of :class:`~landlab_dipm.study.Sweep` (on Dask, cached):
with ``masks=True`` each run also returns its footprint
(:mod:`landlab_dipm.masks`), and :func:`write_probability` counts them.

The maps are float32 Cloud Optimized GeoTIFFs on the DEM grid (0 to 1,
no-data -9999) with a QGIS style of the same name
(:func:`write_probability_qml`: a colour ramp, 0 transparent).
``probability.json`` records the runs and the AUROC of each map against the
observed area (:func:`~landlab_dipm.roc.auroc`).
"""

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "DEFAULT_SEED",
    "MAPS",
    "EnsembleDesign",
    "near_best_indices",
    "parse_ensemble",
    "probability_maps",
    "roc_points",
    "sweep_members",
    "write_probability",
    "write_ensemble",
    "write_probability_qml",
    "write_sweep_probability",
]

#: Seed of the Latin hypercube of an ensemble (the same design every time).
DEFAULT_SEED = 20

#: File stem and description of each map, by the mask it counts.
MAPS = {
    "reached": ("reach_probability", "fraction of runs that reach the cell"),
    "deposit": ("deposit_probability", "fraction of runs that deposit on the cell"),
}

_NODATA = -9999.0


# ------------------------------------------------------------- ensembles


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


# ------------------------------------------------------------------ sets


def near_best_indices(indices, accuracy, margin=2.0):
    """The indices whose accuracy is within ``margin`` points of the best.

    The near-best set of :func:`~landlab_dipm.study.calibrate`.

    Examples
    --------
    >>> near_best_indices([(0,), (1,), (2,)], [60.0, 66.0, 64.5], margin=2)
    [(1,), (2,)]
    """
    acc = np.array([np.nan if a is None else a for a in accuracy], dtype=float)
    if not np.isfinite(acc).any():
        raise ValueError("no run has an accuracy index")
    best = float(np.nanmax(acc))
    return [i for i, a in zip(indices, acc, strict=True) if a >= best - margin]


def probability_maps(masks, nodes):
    """The fraction of runs whose mask holds each node, per mask name.

    Parameters
    ----------
    masks : sequence of dict
        The ``masks`` of each run (:func:`~landlab_dipm.masks.run_masks`).
    nodes : int
        Nodes of the grid.

    Returns
    -------
    dict of str to ndarray
        ``{"reached": fractions, "deposit": fractions}`` (float64, 0 to 1).

    Examples
    --------
    >>> from landlab_dipm.masks import pack_mask
    >>> runs = [{"nodes": 3, "reached": pack_mask([1, 0, 0]),
    ...          "deposit": pack_mask([0, 0, 0])},
    ...         {"nodes": 3, "reached": pack_mask([1, 1, 0]),
    ...          "deposit": pack_mask([0, 1, 0])}]
    >>> probability_maps(runs, 3)["reached"].tolist()
    [1.0, 0.5, 0.0]
    """
    from .masks import MASK_NAMES, unpack_mask

    if not masks:
        raise ValueError("no run to make a probability map of")
    counts = {name: np.zeros(nodes, dtype=np.int64) for name in MASK_NAMES}
    for m in masks:
        if m.get("nodes") != nodes:
            raise ValueError(f"a run's masks hold {m.get('nodes')} nodes, not {nodes}")
        for name in MASK_NAMES:
            counts[name] += unpack_mask(m[name], nodes)
    return {name: c / len(masks) for name, c in counts.items()}


def roc_points(score, observed, valid):
    """ROC curve of thresholding ``score`` at each value it takes.

    Returns
    -------
    list of [threshold, true positive rate, false positive rate]
        From the highest threshold down; a cell is called affected when its
        score is at least the threshold.

    Examples
    --------
    >>> roc_points([1.0, 0.5, 0.5, 0.0], [1, 1, 0, 0], [1, 1, 1, 1])
    [[1.0, 0.5, 0.0], [0.5, 1.0, 0.5], [0.0, 1.0, 1.0]]
    """
    s = np.asarray(score, float)[np.asarray(valid, bool)]
    obs = np.asarray(observed, bool)[np.asarray(valid, bool)]
    n_obs, n_un = int(obs.sum()), int((~obs).sum())
    out = []
    for t in np.unique(s)[::-1]:
        hit = s >= t
        tpr = float((hit & obs).sum() / n_obs) if n_obs else math.nan
        fpr = float((hit & ~obs).sum() / n_un) if n_un else math.nan
        out.append([float(t), tpr, fpr])
    return out


# --------------------------------------------------------------- writing


def write_probability_qml(path):
    """A QGIS style for a probability raster: a YlOrRd ramp from 0 to 1, 0
    transparent (:func:`~landlab_dipm.io.styles.write_ramp_qml`), so the map
    can lie over a hillshade.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     text = write_probability_qml(pathlib.Path(tmp) / "p.qml").read_text()
    ...     print("singlebandpseudocolor" in text, 'percentTransparent="100"' in text)
    True True
    """
    from .io.styles import write_ramp_qml

    return write_ramp_qml(path, maximum=1.0, units="", cmap="YlOrRd", steps=5)


def _jsonable(value):
    return None if isinstance(value, float) and not math.isfinite(value) else value


def write_probability(folder, area, members, *, design=None):
    """Count the runs' masks and write the maps, styles and ``probability.json``.

    Parameters
    ----------
    folder : path-like
        Created if needed; every file is written atomically, and no other
        file in it is touched.
    area : Area
        The loaded area (:func:`~landlab_dipm.io.load_area`): its grid,
        georeferencing and observed area.
    members : sequence of dict
        One per run: ``{"parameters": {...}, "effects": [...], "key": str,
        "result": dict}`` with the run's ``result`` holding ``masks``.
    design : dict, optional
        How the set was chosen, stored as ``set`` in ``probability.json``.

    Returns
    -------
    dict
        The content of ``probability.json``: ``runs``, ``set``,
        ``auroc`` (``reached``, ``deposit``: against the observed area;
        ``None`` without one), ``roc`` (of the reach map), ``cells`` (reached
        by any run, by every run), ``deposit_min_m``, ``files`` and
        ``members`` (parameters, effects, accuracy index, cache key).
    """
    from .io import write_geotiff
    from .io.writers import atomic_path
    from .masks import DEPOSIT_MIN_M
    from .roc import auroc

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    geo = area.geo
    valid = np.isfinite(area.grid.at_node["topographic__elevation"])
    nodes = valid.size
    missing = [m["key"] for m in members if "masks" not in m["result"]]
    if missing:
        raise ValueError(f"{len(missing)} runs have no masks (first: {missing[0]})")
    maps = probability_maps([m["result"]["masks"] for m in members], nodes)
    observed = None if area.observed_mask is None else area.observed_mask.astype(bool)
    files, scores = [], {}
    for name, (stem, desc) in MAPS.items():
        values = np.where(valid, maps[name], _NODATA)
        write_geotiff(
            folder / f"{stem}.tif",
            values,
            geo,
            dtype="float32",
            nodata=_NODATA,
            description=f"{desc} ({len(members)} runs)",
            units="1",
            cog=True,
        )
        write_probability_qml(folder / f"{stem}.qml")
        files += [f"{stem}.tif", f"{stem}.qml"]
        if observed is not None:
            scores[name] = _jsonable(float(auroc(maps[name], observed, valid=valid)))
    reach = maps["reached"]
    roc = None
    if observed is not None:
        roc = [[_jsonable(v) for v in r] for r in roc_points(reach, observed, valid)]
    summary = {
        "area": area.name,
        "runs": len(members),
        "set": design or {},
        "auroc": scores or None,
        "roc": roc,
        "cells": {
            "valid": int(valid.sum()),
            "reached_by_any": int(((reach > 0) & valid).sum()),
            "reached_by_all": int(((reach >= 1) & valid).sum()),
            "observed": None if observed is None else int((observed & valid).sum()),
        },
        "deposit_min_m": DEPOSIT_MIN_M,
        "files": files + ["probability.json"],
        "members": [
            {
                "parameters": m["parameters"],
                "effects": list(m["effects"]),
                "accuracy_index": m["result"].get("accuracy_index"),
                "key": m["key"],
            }
            for m in members
        ],
    }
    with atomic_path(folder / "probability.json") as tmp:
        Path(tmp).write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
    return summary


# ---------------------------------------------------------------- sweeps


def sweep_members(sweep, name, indices):
    """The runs of ``sweep`` on area ``name`` at ``indices``, as
    :func:`write_probability` takes them."""
    return [
        {
            "parameters": sweep.grid.point(i),
            "effects": list(sweep.grid.run_inputs(i)[1]),
            "key": sweep.keys[name][i],
            "result": sweep.results[name][i],
        }
        for i in indices
    ]


def write_sweep_probability(sweep, margin=2.0, *, near_best=True, folder=None):
    """Probability maps of every area of a finished sweep (or ensemble).

    Parameters
    ----------
    sweep : Sweep
        Run with ``masks=True``.
    margin : float
        With ``near_best``, the runs within ``margin`` accuracy points of the
        area's best make the set (the near-best set of its calibration).
    near_best : bool
        False: every run of the sweep (an ensemble).
    folder : callable, optional
        ``folder(area_name) -> path``; default ``sweep.folder(name) /
        "probability"``.

    Returns
    -------
    dict of str to dict
        :func:`write_probability`'s summary per area.
    """
    from .io import load_area

    if not sweep.masks:
        raise ValueError("the sweep kept no masks: make it with masks=True")
    out = {}
    for area in sweep.areas:
        done = sweep.results[area.name]
        indices = [i for i in sweep.grid.indices() if i in done]
        if not indices:
            raise ValueError(f"{area.name}: no run to make a probability map of")
        if near_best:
            acc = [done[i].get("accuracy_index") for i in indices]
            indices = near_best_indices(indices, acc, margin)
            design = {"method": "near_best", "margin": float(margin)}
            design["grid"] = {n: list(v) for n, v in sweep.grid.dims}
        else:
            describe = getattr(sweep.grid, "describe", None)
            design = describe() if describe else {"method": "all_runs"}
        loaded = load_area(area.path, allow_outside=area.allow_outside)
        target = (
            sweep.folder(area.name) / "probability"
            if folder is None
            else Path(folder(area.name))
        )
        out[area.name] = write_probability(
            target, loaded, sweep_members(sweep, area.name, indices), design=design
        )
    return out


def write_ensemble(sweep):
    """Outputs of a finished ensemble: per area ``ensemble.csv`` (one row per
    run, the columns of ``sweep.csv``) in the area's folder and the
    probability maps of all its runs in ``probability/``.

    Returns
    -------
    dict of str to dict
        :func:`write_probability`'s summary per area.
    """
    from .io import atomic_path

    out = write_sweep_probability(sweep, near_best=False)
    for area in sweep.areas:
        with atomic_path(sweep.folder(area.name) / "ensemble.csv") as tmp:
            Path(tmp).write_text(sweep.csv_text(area.name))
    return out
