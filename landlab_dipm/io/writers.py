"""Atomic, QGIS-ready outputs: GeoTIFF, GeoPackage, output folder.

Nothing here leaves a half-written file under its final name: a file is written
to a hidden temporary file in the same folder and moved into place with
``os.replace``; an output folder is filled as a hidden sibling folder and swapped
in at the end, the previous one being removed only once the new one is in place.
The QGIS styles (.qml) beside the rasters are written by :mod:`.styles`.
"""

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import rasterio
import shapely
from rasterio.enums import Resampling

from .atomic import _token, atomic_path, parse_color
from .styles import write_qml

__all__ = [
    "atomic_path",
    "write_geotiff",
    "write_qml",
    "write_geopackage",
    "OutputFolder",
    "parse_color",
]

_BLOCK = 256
_OVERVIEWS = (2, 4, 8)


def _default_nodata(dtype):
    if np.issubdtype(dtype, np.floating):
        return np.nan
    info = np.iinfo(dtype)
    return info.max if info.min == 0 else info.min


def _to_dtype(band, dtype, nodata):
    """Cast ``band`` to ``dtype``, NaN becoming ``nodata``; refuse overflow."""
    band = np.asarray(band)
    if np.issubdtype(dtype, np.floating):
        out = band.astype(dtype)
        if nodata is not None and not np.isnan(nodata):
            out[np.isnan(out)] = nodata
        return out
    valid = np.ones(band.shape, dtype=bool)
    if np.issubdtype(band.dtype, np.floating):
        valid = np.isfinite(band)
        band = np.where(valid, np.rint(band), 0)
    info = np.iinfo(dtype)
    if valid.any() and (band[valid].min() < info.min or band[valid].max() > info.max):
        raise ValueError(f"values do not fit in {np.dtype(dtype).name}")
    out = band.astype(dtype)
    if not valid.all():
        if nodata is None:
            raise ValueError(f"NaN values but no nodata for {np.dtype(dtype).name}")
        out[~valid] = nodata
    return out


def _block(n):
    return min(_BLOCK, 16 * math.ceil(n / 16))


def write_geotiff(
    path,
    values_at_node,
    geo,
    *,
    dtype="float32",
    nodata=None,
    colormap=None,
    description=None,
    units=None,
    cog=False,
):
    """Write values at node as a GeoTIFF on the DEM grid, atomically.

    Deflate-compressed, tiled (256 x 256, smaller multiples of 16 for small
    rasters), internal overviews (2, 4, 8 as far as the size allows; nearest for
    integer rasters, average for floats), the DEM's CRS and transform.

    With ``cog=True`` the file is a Cloud Optimized GeoTIFF written by GDAL's
    COG driver: square tiles (256, or one tile of a multiple of 16 for a
    small raster), the overviews GDAL chooses (halving until the raster fits
    a tile; nearest or average as above), the image data after the headers,
    as ``rio_cogeo.cogeo.cog_validate`` and GDAL's
    ``validate_cloud_optimized_geotiff.py`` require.

    Parameters
    ----------
    path : path-like
    values_at_node : array-like
        ``nrows * ncols`` values in node order (lower-left first); NaN is
        written as ``nodata``.
    geo : RasterGeo
        The DEM's georeferencing.
    dtype : str or dtype, optional
    nodata : number, optional
        Default NaN for floats, the largest value for unsigned integers, the
        smallest for signed integers.
    colormap : dict, optional
        ``{value: "#rrggbb" or (r, g, b[, a])}`` embedded as the colour table
        (uint8 or uint16 only). GeoTIFF stores no alpha in colour tables (it
        reads back as 255): give transparency in a .qml (:func:`write_qml`).
    description : str, optional
        Band description.
    units : str, optional
        Band units (GDAL's unit type, e.g. ``"m"``, ``"m/s"``), shown by QGIS
        and ``gdalinfo``.
    cog : bool, optional
        Write a Cloud Optimized GeoTIFF (GDAL's COG driver).

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> import tempfile, pathlib, numpy as np, rasterio
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 20), (2, 3), 10)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_geotiff(pathlib.Path(tmp) / "h.tif", np.arange(6.0), geo)
    ...     with rasterio.open(out) as src:
    ...         print(src.read(1).tolist(), src.crs.to_epsg(), src.compression.value)
    [[3.0, 4.0, 5.0], [0.0, 1.0, 2.0]] 32654 DEFLATE
    """
    dtype = np.dtype(dtype)
    values = np.asarray(values_at_node)
    if values.size != geo.nrows * geo.ncols:
        raise ValueError(
            f"{path}: {values.size} values for a grid of {geo.nrows} x {geo.ncols}"
        )
    if nodata is None:
        nodata = _default_nodata(dtype)
    band = _to_dtype(geo.to_band(values), dtype, nodata)
    integer = not np.issubdtype(dtype, np.floating)
    cmap = None
    if colormap is not None:
        if dtype not in (np.uint8, np.uint16):
            raise ValueError(
                f"{path}: a colour table needs uint8 or uint16, not {dtype}"
            )
        cmap = {int(k): parse_color(v) for k, v in colormap.items()}
    profile = {
        "driver": "GTiff",
        "height": geo.nrows,
        "width": geo.ncols,
        "count": 1,
        "dtype": dtype.name,
        "crs": geo.crs,
        "transform": geo.transform,
        "nodata": nodata,
        "compress": "deflate",
        "predictor": 2 if integer else 3,
        "tiled": True,
        "blockxsize": _block(geo.ncols),
        "blockysize": _block(geo.nrows),
    }
    factors = [f for f in _OVERVIEWS if f <= min(geo.nrows, geo.ncols)]
    resampling = Resampling.nearest if integer else Resampling.average
    if cog:
        for key in ("tiled", "blockxsize", "blockysize"):
            del profile[key]
        profile.update(
            driver="COG",
            blocksize=_block(max(geo.nrows, geo.ncols)),
            overview_resampling=resampling.name,
        )
        factors = []  # the COG driver makes its own
    with atomic_path(path) as tmp:
        with rasterio.open(tmp, "w", **profile) as dst:
            dst.write(band, 1)
            if cmap:
                dst.write_colormap(1, cmap)
            if description:
                dst.set_band_description(1, description)
            if units:
                dst.units = (str(units),)
            if factors:
                dst.build_overviews(factors, resampling)
                dst.update_tags(ns="rio_overview", resampling=resampling.name)
    return Path(path)


def write_geopackage(path, layers):
    """Write GeoDataFrames as the layers of one GeoPackage, atomically.

    Parameters
    ----------
    path : path-like
    layers : dict of str to geopandas.GeoDataFrame

    Returns
    -------
    pathlib.Path
    """
    if not layers:
        raise ValueError(f"{path}: no layers to write")
    with atomic_path(path) as tmp:
        for name, gdf in layers.items():
            if _is_measured(gdf):
                _write_measured_layer(tmp, name, gdf)
            else:
                gdf.to_file(tmp, layer=name, driver="GPKG", engine="pyogrio")
    return Path(path)


def _is_measured(gdf):
    """Whether a layer holds measured geometries (``LINESTRING M`` ...)."""
    geoms = getattr(gdf, "geometry", None)
    if geoms is None or not len(geoms):
        return False
    return bool(shapely.has_m(np.asarray(geoms.values)).any())


def _write_measured_layer(path, name, gdf):
    """A layer of measured geometries (``LINESTRING M`` ...): geopandas hands
    pyogrio extended WKB, which GDAL refuses for M; ISO WKB it accepts."""
    from pyogrio.raw import write

    geoms = gdf.geometry.values
    kind = shapely.get_type_id(geoms)
    if np.unique(kind).size != 1:
        raise ValueError(f"{path}: layer {name} mixes geometry types")
    types = {1: "Measured LineString", 0: "PointM", 4: "Measured MultiPoint"}
    columns = [c for c in gdf.columns if c != gdf.geometry.name]
    write(
        path,
        shapely.to_wkb(np.asarray(geoms), flavor="iso"),
        [gdf[c].to_numpy() for c in columns],
        fields=columns,
        layer=name,
        driver="GPKG",
        geometry_type=types[int(kind[0])],
        crs=gdf.crs.to_wkt(),
    )


class OutputFolder:
    """Fill an output folder as a hidden sibling; swap it in on success.

    The folder is checked first (:func:`~.outdir.check_output_dir`): a
    folder holding files this tool did not write is refused unless
    ``force``, an area folder always. On success the sub-folders of the
    previous output (``sweep/``, ``cache/``, ...) that the new one does not
    write are moved into it, the previous folder is renamed to a backup, the
    new one renamed into place and the backup (files this tool wrote) deleted;
    on failure the new folder is deleted and the previous one stays as it was.
    A folder without a ``manifest.json`` of its own gets one marking it as
    this tool's output (``{"tool": "landlab-dipm", "kind": ..., "files": ...}``).

    Parameters
    ----------
    final_dir : path-like
    force : bool, optional
        Replace a non-empty folder that is not a previous output.
    areas : sequence of path-like, optional
        Area folders the output must neither be nor hold.
    content : {"output", "area"}, optional
        ``"area"`` for area folders (no marker; an area folder may be replaced).
    kind : str, optional
        What the folder holds, for the marker (default ``"output"``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     final = pathlib.Path(tmp) / "outputs"
    ...     with OutputFolder(final) as work:
    ...         _ = (work / "a.txt").write_text("1")
    ...     inside = sorted(p.name for p in final.iterdir())
    ...     print(inside, len(list(final.parent.iterdir())))
    ['a.txt', 'manifest.json'] 1
    """

    def __init__(
        self, final_dir, *, force=False, areas=(), content="output", kind=None
    ):
        self.final = Path(final_dir)
        self.force = force
        self.areas = tuple(areas)
        self.content = content
        self.kind = kind or "output"
        self.tmp = None

    def __enter__(self):
        from .outdir import check_output_dir

        self.final = check_output_dir(
            self.final, force=self.force, areas=self.areas, content=self.content
        )
        self.final.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = self.final.with_name(f".{self.final.name}.{_token()}.tmp")
        self.tmp.mkdir()
        return self.tmp

    def _mark(self):
        from .outdir import MANIFEST, marker

        if self.content != "output" or (self.tmp / MANIFEST).exists():
            return
        files = [p.name for p in self.tmp.iterdir() if p.is_file()]
        text = json.dumps(marker(self.kind, files), indent=2) + "\n"
        with atomic_path(self.tmp / MANIFEST) as part:
            part.write_text(text)

    def _carry_over(self):
        """Move the previous output's sub-folders the new one lacks into it."""
        moved = []
        if self.content != "output" or not self.final.is_dir():
            return moved
        for entry in sorted(self.final.iterdir()):
            if entry.is_dir() and not (self.tmp / entry.name).exists():
                os.replace(entry, self.tmp / entry.name)
                moved.append(entry.name)
        return moved

    def _carry_back(self, moved):
        for name in moved:
            if (self.tmp / name).exists() and self.final.is_dir():
                os.replace(self.tmp / name, self.final / name)

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            return False
        backup = None
        moved = []
        try:
            self._mark()
            moved = self._carry_over()
            if self.final.exists():
                backup = self.final.with_name(f".{self.final.name}.{_token()}.old")
                os.replace(self.final, backup)
            os.replace(self.tmp, self.final)
        except BaseException:
            if backup is not None and not self.final.exists():
                os.replace(backup, self.final)
            self._carry_back(moved)
            shutil.rmtree(self.tmp, ignore_errors=True)
            raise
        if backup is not None:
            shutil.rmtree(backup, ignore_errors=True)
        return False
