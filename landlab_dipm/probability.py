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
  hypercube (:class:`EnsembleDesign`, :mod:`scipy.stats.qmc`, fixed seed;
  :mod:`landlab_dipm.ensemble`).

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
from pathlib import Path

import numpy as np

from .ensemble import DEFAULT_SEED, EnsembleDesign, parse_ensemble
from .scoring import jsonable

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

#: File stem and description of each map, by the mask it counts.
MAPS = {
    "reached": ("reach_probability", "fraction of runs that reach the cell"),
    "deposit": ("deposit_probability", "fraction of runs that deposit on the cell"),
}

_NODATA = -9999.0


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
            scores[name] = jsonable(float(auroc(maps[name], observed, valid=valid)))
    reach = maps["reached"]
    roc = None
    if observed is not None:
        roc = [[jsonable(v) for v in r] for r in roc_points(reach, observed, valid)]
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
