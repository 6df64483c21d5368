"""Load a whole study area (``docs/area_format.md``) into a grid and GeoDataFrames."""

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import shapely

from .config import load_config, resolve_area
from .errors import AreaError
from .nodata import check_nodata
from .raster import read_dem, read_raster_on
from .vectors import nodes_under, rasterize_polygons, read_polygons

__all__ = ["Area", "load_area", "default_samples_dir"]

DEPTH_COLUMN = "depth_m"


def default_samples_dir():
    """The shipped sample areas: ``landlab_dipm/data_samples``.

    Package data, so an installed package finds them too; in a checkout
    ``data_samples/`` at the repository root is a link to this folder.

    Examples
    --------
    >>> default_samples_dir().name, default_samples_dir().parent.name
    ('data_samples', 'landlab_dipm')
    """
    return Path(__file__).resolve().parents[1] / "data_samples"


@dataclass
class Area:
    """A loaded study area; everything is in the DEM's CRS, arrays at node.

    Attributes
    ----------
    config : AreaConfig
    grid : RasterModelGrid
        With ``topographic__elevation`` (NaN and closed where no data) and one
        float64 field ``covariate__<name>`` per covariate.
    geo : RasterGeo
    failures : geopandas.GeoDataFrame
        With ``failure_id`` (0..n-1 in file order) and ``depth_m`` (> 0).
    observed : geopandas.GeoDataFrame or None
    observed_mask : ndarray of uint8 or None
        1 where a cell centre lies in the observed area.
    failure_ids_at_node : ndarray of int64
        The failure whose polygon holds the cell centre, -1 elsewhere.
    covariates : dict of str to ndarray
        float64 at node, NaN where the covariate has no data.
    covariate_kinds : dict of str to str
        ``"continuous"`` or ``"categorical"``.
    covariate_units : dict of str to str
        The units ``area.toml`` gives (``units = "m"``), for the covariates
        that have them.
    """

    config: object
    grid: object
    geo: object
    failures: object
    observed: object
    observed_mask: np.ndarray | None
    failure_ids_at_node: np.ndarray
    covariates: dict
    covariate_kinds: dict
    covariate_units: dict = field(default_factory=dict)

    @property
    def name(self):
        """The area's short id."""
        return self.config.name


def _depths(failures, config, label):
    """Failure depths (m): the attribute, or ``default_depth_m`` where allowed.

    A ``depth_attribute`` the layer lacks is refused (a typo would give every
    failure the default); null depths are refused unless area.toml sets
    ``failures.default_depth_m``, and then they take it with a warning. An
    area without ``depth_attribute`` gives every failure the default, with a
    warning unless area.toml sets it.
    """
    attr = config.depth_attribute
    default = config.default_depth_m
    n = len(failures)
    if attr is not None and attr not in failures.columns:
        names = [str(c) for c in failures.columns if c != failures.geometry.name]
        raise AreaError(
            label,
            f"has no attribute '{attr}' (named by failures.depth_attribute in "
            f"area.toml; attributes: {', '.join(names) or 'none'})",
        )
    if attr is None:
        if not config.default_depth_given:
            warnings.warn(
                f"{label}: area.toml names no failures.depth_attribute: all {n} "
                f"failures use default_depth_m {default:g}",
                stacklevel=3,
            )
        depth = pd.Series(default, index=failures.index, dtype=float)
    else:
        try:
            depth = pd.to_numeric(failures[attr], errors="raise").astype(float)
        except (ValueError, TypeError) as exc:
            raise AreaError(
                label, f"attribute '{attr}' is not numeric (failure depths in m)"
            ) from exc
        null = failures["failure_id"][depth.isna()].tolist()
        if null and not config.default_depth_given:
            ids = ", ".join(map(str, null[:10]))
            raise AreaError(
                label,
                f"{len(null)} of {n} failures have no depth in '{attr}' "
                f"(failure {ids}): fill them, or set failures.default_depth_m "
                "in area.toml to give them one",
            )
        if null:
            warnings.warn(
                f"{label}: {len(null)} failures without depth use "
                f"default_depth_m {default:g}",
                stacklevel=3,
            )
        depth = depth.fillna(default)
    bad = failures["failure_id"][~(np.isfinite(depth) & (depth > 0))]
    if len(bad):
        ids = ", ".join(map(str, bad.tolist()[:10]))
        raise AreaError(
            label, f"failure {ids}: depth must be a number > 0 m (from '{attr}')"
        )
    return depth.to_numpy(dtype=float)


def _check_overlaps(failures, geo, label):
    """Refuse failures that overlap by more than half a cell (their volume
    would be released twice: a duplicated feature, or two drawn over one)."""
    geoms = failures.geometry.to_numpy()
    tree = shapely.STRtree(geoms)
    left, right = tree.query(geoms, predicate="intersects")
    keep = left < right
    left, right = left[keep], right[keep]
    if left.size == 0:
        return
    shared = shapely.area(shapely.intersection(geoms[left], geoms[right]))
    big = shared > 0.5 * geo.dx * geo.dx
    if not big.any():
        return
    i, j, a = int(left[big][0]), int(right[big][0]), float(shared[big][0])
    smaller = min(geoms[i].area, geoms[j].area)
    ids = failures["failure_id"].to_numpy()
    pairs = int(big.sum())
    what = "failures" if pairs == 1 else f"{pairs} pairs of failures overlap, first"
    raise AreaError(
        label,
        f"{what} {ids[i]} and {ids[j]} overlap ({a:.0f} m2, {100 * a / smaller:.0f} "
        "% of the smaller): their volume would be released twice; remove the "
        "duplicate or merge them",
    )


def _check_coverage(values, z, label, name):
    """Warn when a covariate has no data on part of the DEM's elevation cells."""
    valid = np.isfinite(z)
    missing = int(np.count_nonzero(valid & ~np.isfinite(values)))
    if missing:
        share = 100.0 * missing / max(1, int(valid.sum()))
        warnings.warn(
            f"{label}: no data on {missing} of the DEM's {int(valid.sum())} cells "
            f"({share:.0f} %): error patches there get no '{name}' value",
            stacklevel=3,
        )


def _with_depth(failures, depth, attribute):
    """Store ``depth`` as ``depth_m``, keeping another ``depth_m`` under a new name."""
    if DEPTH_COLUMN in failures.columns and attribute != DEPTH_COLUMN:
        failures = failures.rename(columns={DEPTH_COLUMN: f"{DEPTH_COLUMN}_in_file"})
    failures[DEPTH_COLUMN] = depth
    return failures


def _check_elevation_under(failures, grid, geo, label):
    """No NaN elevation under any failure (cell-centre rule, or touched cells
    for a failure smaller than a cell)."""
    z = grid.at_node["topographic__elevation"]
    for fid, geom in zip(failures["failure_id"], failures.geometry, strict=True):
        nodes = nodes_under(geom, geo)
        if nodes.size == 0:
            nodes = nodes_under(geom, geo, all_touched=True)
        holes = int(np.isnan(z[nodes]).sum())
        if holes:
            raise AreaError(label, f"no elevation under failure {fid} ({holes} cells)")


def load_area(
    name_or_path,
    *,
    samples_dir=None,
    allow_outside=False,
    reproject_geographic=False,
):
    """Load a study area folder, or a shipped one by name, checking everything.

    Parameters
    ----------
    name_or_path : str or path-like
        A folder in the area format, or the name of a folder of ``samples_dir``.
    samples_dir : path-like, optional
        The shipped areas; default :func:`default_samples_dir`.
    allow_outside : bool, optional
        Accept paths in area.toml that lead out of the area folder.
    reproject_geographic : bool, optional
        Warp a DEM in degrees to UTM instead of refusing it.

    Returns
    -------
    Area

    Raises
    ------
    AreaError
        Any bad input, naming the file (relative to the area folder) and the
        problem: see :func:`~landlab_dipm.io.config.load_config`,
        :func:`~landlab_dipm.io.raster.read_dem`,
        :func:`~landlab_dipm.io.vectors.read_polygons`,
        :func:`~landlab_dipm.io.raster.read_raster_on`; plus bad failure depths
        and no-data elevation under a failure.
    """
    samples_dir = default_samples_dir() if samples_dir is None else samples_dir
    folder = resolve_area(name_or_path, samples_dir)
    config = load_config(folder, allow_outside=allow_outside)
    name = config.relative

    grid, geo = read_dem(
        config.dem,
        reproject_geographic=reproject_geographic,
        label=name(config.dem),
        nodata_value=config.nodata_value,
    )
    flabel = name(config.failures)
    failures = read_polygons(
        config.failures,
        geo,
        layer=config.failures_layer,
        what="failures",
        label=flabel,
        layer_key='e.g. inputs.failures_layer = "{name}" in area.toml',
    )
    failures = _with_depth(
        failures, _depths(failures, config, flabel), config.depth_attribute
    )
    _check_overlaps(failures, geo, flabel)
    _check_elevation_under(failures, grid, geo, name(config.dem))
    failure_ids = rasterize_polygons(failures, geo, values="failure_id")
    check_nodata(
        grid.at_node["topographic__elevation"],
        geo,
        failure_ids,
        config.nodata,
        name(config.dem),
    )

    observed = observed_mask = None
    if config.observed is not None:
        observed = read_polygons(
            config.observed,
            geo,
            layer=config.observed_layer,
            what="observed",
            label=name(config.observed),
            layer_key='e.g. inputs.observed_layer = "{name}" in area.toml',
        )
        observed_mask = rasterize_polygons(observed, geo)

    covariates, kinds, units = {}, {}, {}
    for cname, spec in config.covariates.items():
        values = read_raster_on(spec.path, geo, kind=spec.kind, label=name(spec.path))
        _check_coverage(
            values, grid.at_node["topographic__elevation"], name(spec.path), cname
        )
        grid.add_field(f"covariate__{cname}", values, at="node")
        covariates[cname] = grid.at_node[f"covariate__{cname}"]
        kinds[cname] = spec.kind
        if spec.units is not None:
            units[cname] = spec.units

    return Area(
        config=config,
        grid=grid,
        geo=geo,
        failures=failures,
        observed=observed,
        observed_mask=observed_mask,
        failure_ids_at_node=failure_ids,
        covariates=covariates,
        covariate_kinds=kinds,
        covariate_units=units,
    )
