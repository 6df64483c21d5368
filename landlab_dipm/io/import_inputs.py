"""What the importer reads: named inputs, the DEM's CRS, grids on the DEM's grid.

The checks of :mod:`landlab_dipm.io.importer` on its inputs, before anything
is written: a grid "on the DEM's grid" must have the DEM's shape and
transform (and its CRS or none), anything else is an :class:`AreaError`
naming the file.
"""

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
import rasterio
from rasterio.crs import CRS
from rasterio.errors import CRSError, RasterioError

from .config import COVARIATE_KINDS
from .errors import AreaError
from .raster import _north_up

__all__ = ["CovariateInput", "parse_covariate", "parse_named_path", "read_aligned"]

_KEY = re.compile(r"[A-Za-z0-9_-]+")


@dataclass(frozen=True)
class CovariateInput:
    """A covariate to copy into the area: ``covariates/<name>.tif``.

    Attributes
    ----------
    name : str
        TOML bare key: letters, digits, ``_``, ``-``.
    path : pathlib.Path
    kind : str
        ``"continuous"`` or ``"categorical"``.
    """

    name: str
    path: Path
    kind: str = "continuous"


def parse_named_path(spec, what="value"):
    """Split ``"NAME=PATH"``; NAME must be a TOML bare key.

    Examples
    --------
    >>> parse_named_path("dod=grids/DoD.asc")
    ('dod', PosixPath('grids/DoD.asc'))
    >>> parse_named_path("no name")
    Traceback (most recent call last):
    ...
    ValueError: value 'no name' must be NAME=PATH
    """
    name, sep, path = str(spec).partition("=")
    name = name.strip()
    if not sep or not name or not path:
        raise ValueError(f"{what} {spec!r} must be NAME=PATH")
    if not _KEY.fullmatch(name):
        raise ValueError(
            f"{what} {spec!r}: NAME must be letters, digits, '_' or '-' only"
        )
    return name, Path(path)


def parse_covariate(spec):
    """A :class:`CovariateInput` from ``"name=path[:categorical|:continuous]"``.

    Examples
    --------
    >>> parse_covariate("landcover=lc.tif:categorical")
    CovariateInput(name='landcover', path=PosixPath('lc.tif'), kind='categorical')
    >>> parse_covariate("wetness=twi.tif").kind
    'continuous'
    """
    name, path = parse_named_path(spec, "covariate")
    kind = "continuous"
    head, sep, tail = str(path).rpartition(":")
    if sep and tail in COVARIATE_KINDS:
        path, kind = Path(head), tail
    return CovariateInput(name, path, kind)


def _need(path, label=None):
    path = Path(path)
    if not path.is_file():
        raise AreaError(label or path, "file not found")
    return path


def _crs_name(crs):
    epsg = crs.to_epsg()
    return f"EPSG:{epsg}" if epsg else crs.to_string()


def _read_crs(path, label):
    try:
        with rasterio.open(path) as src:
            return src.crs
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc


def _describe(shape, transform):
    return (
        f"{shape[0]} x {shape[1]} cells of {transform.a:g} m, "
        f"top-left corner ({transform.c:.6f}, {transform.f:.6f})"
    )


def read_aligned(path, geo, *, label=None):
    """Band 1 of a grid that must lie on the DEM's grid, values at node.

    Parameters
    ----------
    path : path-like
        Any GDAL raster with the DEM's shape and transform (south-up is turned
        north-up first), in the DEM's CRS or with none.
    geo : RasterGeo
        The DEM grid.
    label : str, optional
        The file's name in messages.

    Returns
    -------
    ndarray of float64
        At node (lower-left first), NaN where the grid has no data.

    Raises
    ------
    AreaError
        Missing or unreadable file, another CRS, another shape or transform.
    """
    label = str(path) if label is None else label
    _need(path, label)
    try:
        with rasterio.open(path) as src:
            crs, transform = src.crs, src.transform
            band = src.read(1, masked=True).astype(np.float64).filled(np.nan)
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc
    if crs is not None and CRS.from_user_input(crs) != geo.crs:
        raise AreaError(
            label,
            f"is in {_crs_name(crs)}, the DEM in {_crs_name(geo.crs)}: "
            "warp it onto the DEM's grid first (gdalwarp -t_srs -te -tr)",
        )
    band, transform, _ = _north_up(band, transform, label)
    tol = 1e-6 * geo.dx
    same = band.shape == geo.shape and all(
        math.isclose(a, b, abs_tol=tol)
        for a, b in zip(transform[:6], geo.transform[:6], strict=True)
    )
    if not same:
        raise AreaError(
            label,
            f"is not aligned with the DEM: {_describe(band.shape, transform)}, "
            f"the DEM {_describe(geo.shape, geo.transform)}",
        )
    band[~np.isfinite(band)] = np.nan
    return geo.to_node_order(band)


def _set_cells(values, threshold=0.0):
    """Cells with data and |value| > threshold."""
    with np.errstate(invalid="ignore"):
        return np.isfinite(values) & (np.abs(values) > threshold)


def _dem_crs(dem, crs):
    """The DEM's CRS: its own, or ``crs`` when it has none (then assumed)."""
    file_crs = _read_crs(dem, str(dem))
    if crs is not None:
        try:
            crs = CRS.from_user_input(crs)
        except CRSError as exc:
            raise ValueError(f"crs {crs!r} is not a CRS ({exc})") from exc
    if file_crs is None and crs is None:
        raise AreaError(dem, "has no CRS: give its CRS (--crs EPSG:...) or add a .prj")
    if file_crs is not None and crs is not None and file_crs != crs:
        raise AreaError(
            dem,
            f"is in {_crs_name(file_crs)}, not {_crs_name(crs)} as given: "
            "drop --crs, or reproject the DEM (gdalwarp -t_srs)",
        )
    return crs, file_crs is None


def _crs_texts(geo, dem, assumed):
    """The README's CRS paragraph and, for an assumed CRS, a short note."""
    full = f"{_crs_name(geo.crs)} ({pyproj.CRS.from_user_input(geo.crs).name})"
    if not assumed:
        return f"{full}, as read from `{dem.name}`.", None
    line = (
        f"{full} was **assumed**: the DEM file `{dem.name}` carries no CRS and this "
        "one was assigned with `--crs`. It is not stated by the data."
    )
    return line, f"CRS {_crs_name(geo.crs)} assumed: the DEM file {dem.name} has none."
