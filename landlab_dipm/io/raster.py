"""Read a DEM into a Landlab grid and resample other rasters onto it.

Rasters are read with rasterio (any GDAL format: GeoTIFF, ESRI ASCII grid with
its ``.prj``, ...). rasterio rows run top-down, Landlab nodes start at the lower
left: values are flipped with ``np.flipud`` on the way in and out, and node
``k = (nrows - 1 - r) * ncols + c`` holds pixel ``(r, c)`` (row ``r`` from the
top). Nodes sit at pixel centres and carry map coordinates of the DEM's CRS.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import rasterio
import rasterio.warp
from affine import Affine
from landlab import RasterModelGrid
from rasterio.crs import CRS
from rasterio.enums import Resampling
from rasterio.errors import CRSError, RasterioError

from .errors import AreaError

__all__ = [
    "RasterGeo",
    "read_dem",
    "read_raster_on",
    "utm_crs_for",
    "reproject_to_metric",
]

_RESAMPLING = {"continuous": Resampling.bilinear, "categorical": Resampling.nearest}


@dataclass(frozen=True)
class RasterGeo:
    """Georeferencing of a north-up raster of square cells (the DEM).

    Attributes
    ----------
    crs : rasterio.crs.CRS
    transform : affine.Affine
        Pixel-corner transform, north-up (``transform.e == -dx``).
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Cell size (m).

    Examples
    --------
    >>> from affine import Affine
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 1000, 0, -10, 2040), (4, 3), 10)
    >>> geo.x0, geo.y0
    (1005.0, 2005.0)
    >>> geo.bounds
    (1000.0, 2000.0, 1030.0, 2040.0)
    >>> geo.grid_geometry
    (1005.0, 2005.0, 10.0, 4, 3)
    >>> str(geo.crs)
    'EPSG:32654'
    """

    crs: CRS
    transform: Affine
    shape: tuple
    dx: float

    def __post_init__(self):
        if not isinstance(self.crs, CRS):
            object.__setattr__(self, "crs", CRS.from_user_input(self.crs))
        object.__setattr__(self, "shape", (int(self.shape[0]), int(self.shape[1])))
        object.__setattr__(self, "dx", float(self.dx))

    @property
    def nrows(self):
        """Number of rows."""
        return self.shape[0]

    @property
    def ncols(self):
        """Number of columns."""
        return self.shape[1]

    @property
    def bounds(self):
        """``(left, bottom, right, top)`` of the pixel edges."""
        left = float(self.transform.c)
        top = float(self.transform.f)
        return (left, top - self.nrows * self.dx, left + self.ncols * self.dx, top)

    @property
    def x0(self):
        """x of node 0: the centre of the lower-left pixel."""
        return self.bounds[0] + 0.5 * self.dx

    @property
    def y0(self):
        """y of node 0: the centre of the lower-left pixel."""
        return self.bounds[1] + 0.5 * self.dx

    @property
    def grid_geometry(self):
        """``(x0, y0, dx, nrows, ncols)`` as the kernels take it."""
        return (self.x0, self.y0, self.dx, self.nrows, self.ncols)

    def to_node_order(self, band):
        """A top-down 2-D array as a flat array at node (lower-left first)."""
        return np.flipud(np.asarray(band).reshape(self.shape)).ravel()

    def to_band(self, values_at_node):
        """A flat array at node as a top-down 2-D array (for writing)."""
        return np.flipud(np.asarray(values_at_node).reshape(self.shape))


def utm_crs_for(lon, lat, *, datum="WGS84"):
    """The UTM zone CRS holding the point ``(lon, lat)``.

    Parameters
    ----------
    lon, lat : float
        Degrees.
    datum : {"WGS84", "JGD2011"}
        ``"JGD2011"`` gives JGD2011 / UTM zone 51N..55N (EPSG:6688..6692), the
        zones of Japan that EPSG defines for JGD2011; other points (zone 56N
        included, which EPSG has no JGD2011 code for) fall back to WGS 84.

    Returns
    -------
    rasterio.crs.CRS

    Examples
    --------
    >>> utm_crs_for(140.1, 35.7).to_epsg(), utm_crs_for(-122.2, -46.2).to_epsg()
    (32654, 32710)
    >>> utm_crs_for(140.1, 35.7, datum="JGD2011").to_epsg()
    6691
    """
    zone = min(max(int(math.floor((lon + 180.0) / 6.0)) + 1, 1), 60)
    if datum == "JGD2011" and lat >= 0 and 51 <= zone <= 55:
        return CRS.from_epsg(6688 + zone - 51)
    return CRS.from_epsg((32600 if lat >= 0 else 32700) + zone)


def _open(path, label):
    path = Path(path)
    if not path.exists():
        raise AreaError(label, "file not found")
    try:
        return rasterio.open(path)
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc


def _check_crs(crs, label, what):
    if crs is None:
        raise AreaError(
            label,
            f"has no CRS: assign the {what}'s CRS "
            "(e.g. gdal_edit.py -a_srs EPSG:... FILE, or add a .prj)",
        )
    return crs


def _north_up(band, transform, label):
    """Turn a south-up raster north-up; refuse rotation and non-square cells."""
    if transform.b != 0 or transform.d != 0:
        raise AreaError(
            label, "has a rotated (or sheared) transform: warp it north-up first"
        )
    if transform.e > 0:
        band = band[::-1]
        transform = Affine(
            transform.a, 0, transform.c, 0, -transform.e,
            transform.f + transform.e * band.shape[0],
        )  # fmt: skip
    if transform.a <= 0:
        raise AreaError(label, "has columns running east to west: warp it first")
    dx, dy = transform.a, -transform.e
    if not math.isclose(dx, dy, rel_tol=1e-6):
        raise AreaError(
            label,
            f"has non-square cells ({dx:g} x {dy:g}): resample to square cells "
            f"(e.g. gdalwarp -tr {dx:g} {dx:g})",
        )
    return band, transform, float(dx)


def reproject_to_metric(band, transform, src_crs, dst_crs, *, resolution=None):
    """Warp a top-down band (NaN no-data) to ``dst_crs`` with square cells.

    Parameters
    ----------
    band : ndarray (nrows, ncols)
        Values, NaN where missing.
    transform : affine.Affine
    src_crs, dst_crs : CRS or str
    resolution : float, optional
        Cell size in ``dst_crs`` units; default the one GDAL suggests. With a
        resolution the grid is snapped to multiples of it.

    Returns
    -------
    band : ndarray of float64, transform : affine.Affine

    Examples
    --------
    >>> import numpy as np
    >>> from affine import Affine
    >>> band = np.ones((3, 4))
    >>> t = Affine(0.001, 0, 140.0, 0, -0.001, 36.0)
    >>> out, t2 = reproject_to_metric(band, t, "EPSG:4326", "EPSG:32654", resolution=50)
    >>> float(t2.a), float(-t2.e), float(np.nanmax(out))
    (50.0, 50.0, 1.0)
    """
    nrows, ncols = band.shape
    src_bounds = rasterio.transform.array_bounds(nrows, ncols, transform)
    if resolution is None:
        dst_t, width, height = rasterio.warp.calculate_default_transform(
            src_crs, dst_crs, ncols, nrows, *src_bounds
        )
        res = float(dst_t.a)
        left, top = dst_t.c, dst_t.f
    else:
        res = float(resolution)
        west, south, east, north = rasterio.warp.transform_bounds(
            src_crs, dst_crs, *src_bounds, densify_pts=21
        )
        left, top = math.floor(west / res) * res, math.ceil(north / res) * res
        width = max(1, math.ceil((east - left) / res))
        height = max(1, math.ceil((top - south) / res))
    dst_transform = Affine(res, 0, left, 0, -res, top)
    out = np.full((height, width), np.nan)
    rasterio.warp.reproject(
        np.ascontiguousarray(band, dtype=np.float64),
        out,
        src_transform=transform,
        src_crs=src_crs,
        src_nodata=np.nan,
        dst_transform=dst_transform,
        dst_crs=dst_crs,
        dst_nodata=np.nan,
        resampling=Resampling.bilinear,
    )
    return out, dst_transform


def _read_band(src, label):
    try:
        band = src.read(1, masked=True).astype(np.float64).filled(np.nan)
    except RasterioError as exc:
        raise AreaError(label, f"cannot be read as a raster ({exc})") from exc
    band[~np.isfinite(band)] = np.nan
    if np.isnan(band).all():
        raise AreaError(label, "band 1 holds only no-data")
    return band


#: Elevations no land has (m): a DEM value outside is a no-data fill.
PLAUSIBLE_ELEVATION_M = (-1000.0, 9000.0)


def _untagged_fill(band, nodata_value, label):
    """Turn ``nodata_value`` into NaN; refuse other implausible values."""
    if nodata_value is not None:
        band = np.where(np.isclose(band, nodata_value), np.nan, band)
    lo, hi = PLAUSIBLE_ELEVATION_M
    odd = np.isfinite(band) & ((band < lo) | (band > hi))
    if odd.any():
        values, counts = np.unique(band[odd], return_counts=True)
        v = float(values[np.argmax(counts)])
        raise AreaError(
            label,
            f"{int(odd.sum())} cells hold elevations outside {lo:g}..{hi:g} m "
            f"(most often {v:g}) and the file has no nodata tag: a no-data fill? "
            f"Tag it (gdal_edit.py -a_nodata {v:g} FILE) or set [dem] "
            f"nodata_value = {v:g} in area.toml",
        )
    return band


def read_dem(
    path,
    *,
    reproject_geographic=False,
    assume_crs=None,
    label=None,
    nodata_value=None,
):
    """Read a DEM into a ``RasterModelGrid`` with ``topographic__elevation``.

    Parameters
    ----------
    path : path-like
        Any GDAL raster (band 1 is used): elevation in metres, projected CRS in
        metres, square cells.
    reproject_geographic : bool, optional
        A DEM in degrees is refused unless this is true; then it is warped to
        the UTM zone of its centre (square cells, bilinear).
    assume_crs : CRS or str, optional
        The CRS of a raster that carries none (e.g. an ``.asc`` without
        ``.prj``). Ignored when the file has a CRS.
    label : str, optional
        The file's name in messages (default: ``path`` as given).
    nodata_value : float, optional
        The no-data fill of a DEM without a nodata tag. Without it, a DEM
        without a tag holding elevations no land has (below -1000 m or above
        9000 m, e.g. -9999) is refused.

    Returns
    -------
    grid : RasterModelGrid
        Nodes at pixel centres in map coordinates, no-data nodes NaN and closed.
    geo : RasterGeo

    Raises
    ------
    AreaError
        Missing or unreadable file, no CRS, geographic CRS, units other than
        metres, rotated transform, non-square cells, only no-data.
    """
    label = str(path) if label is None else label
    with _open(path, label) as src:
        crs = src.crs if src.crs is not None else assume_crs
        crs = CRS.from_user_input(_check_crs(crs, label, "DEM"))
        band = _read_band(src, label)
        if src.nodata is None:
            band = _untagged_fill(band, nodata_value, label)
        transform = src.transform
    band, transform, dx = _north_up(band, transform, label)
    if crs.is_geographic:
        if not reproject_geographic:
            raise AreaError(
                label,
                "is in a geographic CRS (degrees): reproject it to a projected "
                "CRS in metres (e.g. gdalwarp -t_srs EPSG:...)",
            )
        lon, lat = _centre_lonlat(band, transform, crs)
        datum = "JGD2011" if crs.to_epsg() == 6668 else "WGS84"
        dst_crs = utm_crs_for(lon, lat, datum=datum)
        band, transform = reproject_to_metric(band, transform, crs, dst_crs)
        crs, dx = dst_crs, float(transform.a)
    else:
        units, factor = crs.linear_units_factor
        if not math.isclose(factor, 1.0):
            raise AreaError(
                label,
                f"is in a projected CRS in {units}: reproject it to a CRS in metres",
            )
    geo = RasterGeo(crs, transform, band.shape, dx)
    grid = RasterModelGrid(
        geo.shape, xy_spacing=geo.dx, xy_of_lower_left=(geo.x0, geo.y0)
    )
    z = geo.to_node_order(band).astype(np.float64)
    grid.add_field("topographic__elevation", z, at="node")
    grid.status_at_node[np.isnan(z)] = grid.BC_NODE_IS_CLOSED
    return grid, geo


def _centre_lonlat(band, transform, crs):
    left, bottom, right, top = rasterio.transform.array_bounds(
        band.shape[0], band.shape[1], transform
    )
    xs, ys = rasterio.warp.transform(
        crs, "EPSG:4326", [0.5 * (left + right)], [0.5 * (bottom + top)]
    )
    return xs[0], ys[0]


def _overlaps(a, b):
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def read_raster_on(path, geo, *, kind="continuous", label=None):
    """Resample band 1 of any raster onto the DEM grid, values at node.

    Parameters
    ----------
    path : path-like
        Any GDAL raster, any grid, any CRS (it must have one).
    geo : RasterGeo
        The DEM grid.
    kind : {"continuous", "categorical"}
        Bilinear resampling for continuous values, nearest for classes.
    label : str, optional
        The file's name in messages (default: ``path`` as given).

    Returns
    -------
    ndarray of float64
        At node (lower-left first), NaN where the raster has no data or does
        not reach.

    Raises
    ------
    AreaError
        Missing or unreadable file, no CRS, no overlap with the DEM.
    """
    label = str(path) if label is None else label
    if kind not in _RESAMPLING:
        raise ValueError(f"kind must be 'continuous' or 'categorical', got {kind!r}")
    with _open(path, label) as src:
        src_crs = _check_crs(src.crs, label, "raster")
        try:
            src_bounds = rasterio.warp.transform_bounds(
                src_crs, geo.crs, *src.bounds, densify_pts=21
            )
        except (CRSError, RasterioError) as exc:
            raise AreaError(label, f"cannot be placed on the DEM ({exc})") from exc
        if not all(map(math.isfinite, src_bounds)) or not _overlaps(
            src_bounds, geo.bounds
        ):
            raise AreaError(label, "does not overlap the DEM")
        out = np.full(geo.shape, np.nan)
        try:
            rasterio.warp.reproject(
                rasterio.band(src, 1),
                out,
                dst_transform=geo.transform,
                dst_crs=geo.crs,
                dst_nodata=np.nan,
                resampling=_RESAMPLING[kind],
            )
        except RasterioError as exc:
            raise AreaError(label, f"cannot be resampled onto the DEM ({exc})") from exc
    out[~np.isfinite(out)] = np.nan
    if np.isnan(out).all():
        raise AreaError(label, "has no data over the DEM")
    return geo.to_node_order(out)
