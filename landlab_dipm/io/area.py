"""Load a whole study area (``docs/area_format.md``) into a grid and GeoDataFrames."""

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .config import load_config, resolve_area
from .errors import AreaError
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
    """Failure depths (m): the attribute where given and not null, else default.

    A ``depth_attribute`` the layer lacks (absent) means the default for every
    failure, with a warning.
    """
    attr = config.depth_attribute
    default = config.default_depth_m
    if attr is not None and attr not in failures.columns:
        names = [str(c) for c in failures.columns if c != failures.geometry.name]
        warnings.warn(
            f"{label}: has no attribute '{attr}' (failures.depth_attribute; "
            f"attributes: {', '.join(names) or 'none'}): every failure gets "
            f"default_depth_m = {default:g}",
            stacklevel=3,
        )
        attr = None
    if attr is None:
        depth = pd.Series(default, index=failures.index, dtype=float)
    else:
        try:
            depth = pd.to_numeric(failures[attr], errors="raise").astype(float)
        except (ValueError, TypeError) as exc:
            raise AreaError(
                label, f"attribute '{attr}' is not numeric (failure depths in m)"
            ) from exc
        depth = depth.fillna(default)
    bad = failures["failure_id"][~(np.isfinite(depth) & (depth > 0))]
    if len(bad):
        ids = ", ".join(map(str, bad.tolist()[:10]))
        raise AreaError(
            label, f"failure {ids}: depth must be a number > 0 m (from '{attr}')"
        )
    return depth.to_numpy(dtype=float)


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
        config.dem, reproject_geographic=reproject_geographic, label=name(config.dem)
    )
    flabel = name(config.failures)
    failures = read_polygons(config.failures, geo, what="failures", label=flabel)
    failures = _with_depth(
        failures, _depths(failures, config, flabel), config.depth_attribute
    )
    _check_elevation_under(failures, grid, geo, name(config.dem))
    failure_ids = rasterize_polygons(failures, geo, values="failure_id")

    observed = observed_mask = None
    if config.observed is not None:
        observed = read_polygons(
            config.observed, geo, what="observed", label=name(config.observed)
        )
        observed_mask = rasterize_polygons(observed, geo)

    covariates, kinds, units = {}, {}, {}
    for cname, spec in config.covariates.items():
        values = read_raster_on(spec.path, geo, kind=spec.kind, label=name(spec.path))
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
