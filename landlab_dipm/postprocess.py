"""From a finished run to GIS layers: polygons of masks, tracks as lines."""

import geopandas as gpd
import numpy as np
from scipy import ndimage
from shapely.geometry import LineString

from .io.polygonize import label_polygons, mask_to_polygons

__all__ = [
    "MAX_GUESSED_CLASSES",
    "covariate_is_categorical",
    "majority_class",
    "mask_polygons",
    "patch_table",
    "track_lines",
]


def mask_polygons(mask, geo, *, attributes=None):
    """Polygons of the cells where ``mask`` is set (node order in).

    Parameters
    ----------
    mask : ndarray
        Boolean or 0/1 values at node.
    geo : RasterGeo
        The DEM grid.
    attributes : dict, optional
        Constant attributes for every polygon.

    Returns
    -------
    geopandas.GeoDataFrame
        One row per 4-connected patch
        (:func:`~landlab_dipm.io.polygonize.mask_to_polygons`), with
        ``area_m2`` (of the outline), in the DEM's CRS.
    """
    patches = mask_to_polygons(np.asarray(mask).astype(np.uint8) == 1, geo)
    gdf = gpd.GeoDataFrame(
        {"geometry": patches.geometry.values}, geometry="geometry", crs=geo.crs
    )
    gdf["area_m2"] = gdf.geometry.area
    for key, value in (attributes or {}).items():
        gdf[key] = value
    return gdf


#: A covariate without a kind in area.toml is read as categorical by
#: :func:`covariate_is_categorical` when it holds only integers and at most
#: this many distinct values.
MAX_GUESSED_CLASSES = 20


def covariate_is_categorical(values, kind=None):
    """Whether a covariate is shown by class (majority) rather than by mean.

    Parameters
    ----------
    values : ndarray
        The covariate at node (NaN no data).
    kind : {"categorical", "continuous", None}
        As area.toml gives it (``[covariates.NAME] kind``); ``None`` when it
        gives none. Then the covariate counts as categorical when all its
        values are integers and there are at most
        :data:`MAX_GUESSED_CLASSES` of them (a class raster), continuous
        otherwise.

    Examples
    --------
    >>> import numpy as np
    >>> covariate_is_categorical(np.array([1.0, 2.0, 2.0, np.nan]))
    True
    >>> covariate_is_categorical(np.array([0.5, 2.0])), covariate_is_categorical(
    ...     np.array([1.0, 2.0]), "continuous")
    (False, False)
    """
    if kind is not None:
        return kind == "categorical"
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0 or not np.all(v == np.round(v)):
        return False
    return np.unique(v).size <= MAX_GUESSED_CLASSES


def majority_class(values):
    """The most frequent class of ``values`` (NaN ignored) and its share.

    Ties go to the smaller class value. Returns ``(None, None)`` when no
    value is finite.

    Examples
    --------
    >>> import numpy as np
    >>> majority_class(np.array([3.0, 1.0, 3.0, np.nan]))
    (3, 0.6666666666666666)
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None, None
    classes, counts = np.unique(v, return_counts=True)
    best = int(np.argmax(counts))
    return int(classes[best]), float(counts[best] / v.size)


def patch_table(mask, geo, covariates, *, kinds=None, classes=None):
    """FP or FN patches with their area and the covariates under them.

    Parameters
    ----------
    mask : ndarray of bool
        Cells of one error class, at node.
    geo : RasterGeo
    covariates : dict of str to ndarray
        Values at node (NaN ignored).
    kinds : dict of str to str or None, optional
        ``"categorical"``, ``"continuous"`` or ``None`` (not given: guessed by
        :func:`covariate_is_categorical`) per covariate; default all guessed.
    classes : dict of str to dict, optional
        Class labels per categorical covariate (``{1: "forest", ...}``, from
        area.toml).

    Returns
    -------
    geopandas.GeoDataFrame
        One row per 8-connected patch: ``patch``, ``cells``, ``area_m2``;
        ``<covariate>_mean`` for a continuous covariate; for a categorical one
        ``<covariate>_majority`` (the most frequent class), its label
        ``<covariate>_majority_label`` (empty without labels) and
        ``<covariate>_majority_share`` (0..1); and the patch outline.

    Examples
    --------
    >>> import numpy as np
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:6680", Affine(10, 0, 0, 0, -10, 10), (1, 4), 10.0)
    >>> lc = np.array([1.0, 2.0, 2.0, 1.0])
    >>> t = patch_table(np.array([0, 1, 1, 1], bool), geo, {"lc": lc},
    ...                 classes={"lc": {2: "grass"}})
    >>> row = t.iloc[0]
    >>> int(row["lc_majority"]), row["lc_majority_label"]
    (2, 'grass')
    >>> round(float(row["lc_majority_share"]), 3)
    0.667
    """
    kinds = dict(kinds or {})
    classes = dict(classes or {})
    categorical = {
        name: covariate_is_categorical(values, kinds.get(name))
        for name, values in covariates.items()
    }
    img = np.asarray(mask, bool).reshape(geo.shape[0], geo.shape[1])
    labels, n = ndimage.label(img, structure=np.ones((3, 3), int))
    rows = []
    flat = labels.ravel()
    geoms = label_polygons(flat, n, geo)
    for k in range(1, n + 1):
        sel = flat == k
        row = {
            "patch": k,
            "cells": int(sel.sum()),
            "area_m2": float(sel.sum() * geo.dx**2),
        }
        for name, values in covariates.items():
            if categorical[name]:
                value, share = majority_class(values[sel])
                row[f"{name}_majority"] = value
                row[f"{name}_majority_label"] = classes.get(name, {}).get(value, "")
                row[f"{name}_majority_share"] = share
                continue
            v = values[sel]
            v = v[np.isfinite(v)]
            row[f"{name}_mean"] = float(v.mean()) if v.size else np.nan
        rows.append(row)
    gdf = gpd.GeoDataFrame(rows, geometry=geoms, crs=geo.crs)
    if not len(gdf):
        cols = ["patch", "cells", "area_m2"]
        for name in covariates:
            if categorical[name]:
                cols += [f"{name}_majority{s}" for s in ("", "_label", "_share")]
            else:
                cols.append(f"{name}_mean")
        gdf = gpd.GeoDataFrame({c: [] for c in cols}, geometry=[], crs=geo.crs)
    return gdf


def track_lines(tracks, crs, *, source_of_pid=None, max_lines=2000):
    """Particle tracks as LineStrings, at most ``max_lines`` of them.

    Parameters
    ----------
    tracks : ndarray of TRACK_DTYPE
        Records sorted by particle then time
        (:meth:`~landlab_dipm.tracks.TrackRecorder.tracks`).
    crs : CRS
    source_of_pid : ndarray of int, optional
        Failure id of every particle id.
    max_lines : int
        Subsample evenly to at most this many tracks.

    Returns
    -------
    geopandas.GeoDataFrame
        ``pid``, ``source``, ``max_speed`` (m/s), ``length_m`` per track.
    """
    if tracks.size == 0:
        return gpd.GeoDataFrame(
            {"pid": [], "source": [], "max_speed": [], "length_m": []},
            geometry=[],
            crs=crs,
        )
    pids, start = np.unique(tracks["pid"], return_index=True)
    stops = np.append(start[1:], tracks.size)
    pick = np.unique(
        np.linspace(0, pids.size - 1, min(max_lines, pids.size)).astype(int)
    )
    rows, geoms = [], []
    for k in pick:
        seg = tracks[start[k] : stops[k]]
        if seg.size < 2:
            continue
        line = LineString(np.column_stack([seg["x"], seg["y"]]))
        pid = int(pids[k])
        rows.append(
            {
                "pid": pid,
                "source": int(source_of_pid[pid]) if source_of_pid is not None else -1,
                "max_speed": float(seg["speed"].max()),
                "length_m": float(line.length),
            }
        )
        geoms.append(line)
    return gpd.GeoDataFrame(rows, geometry=geoms, crs=crs)
