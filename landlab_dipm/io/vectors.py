"""Read polygon layers (failures, observed area) onto the DEM, and rasterise them.

Any format OGR reads (GeoPackage, GeoJSON, Shapefile, ...). Layers are checked
(CRS, empty or non-polygon geometries, extent against the DEM), repaired where
``shapely.make_valid`` can, and reprojected to the DEM's CRS. Nothing is clipped:
a feature reaching outside the DEM is an error.
"""

import warnings
from pathlib import Path

import geopandas as gpd
import numpy as np
import pyogrio
import rasterio.features
import shapely
from affine import Affine
from pyogrio.errors import DataLayerError, DataSourceError

from .errors import AreaError

__all__ = ["read_polygons", "rasterize_polygons", "nodes_under", "id_column"]

_POLYGONAL = ("Polygon", "MultiPolygon")
_MAX_LISTED = 10


def id_column(what):
    """Name of the stable id column: ``failure_id`` for failures, else ``feature_id``.

    Examples
    --------
    >>> id_column("failures"), id_column("observed")
    ('failure_id', 'feature_id')
    """
    return "failure_id" if what == "failures" else "feature_id"


def _ids(index):
    """A short list of feature ids for a message."""
    index = [int(i) for i in index]
    text = ", ".join(map(str, index[:_MAX_LISTED]))
    return text + (f" ... ({len(index)} in all)" if len(index) > _MAX_LISTED else "")


def _which(index, singular, plural):
    """``"feature 3 is ..."`` or ``"features 1, 4 are ..."`` for a message."""
    index = list(index)
    if len(index) == 1:
        return f"feature {_ids(index)} {singular}"
    return f"features {_ids(index)} {plural}"


def _crs_name(crs):
    epsg = crs.to_epsg()
    return f"EPSG:{epsg}" if epsg else crs.to_string()


def _spatial_layer(path, layer, label, layer_key):
    try:
        layers = pyogrio.list_layers(path)
    except (DataSourceError, DataLayerError, OSError) as exc:
        raise AreaError(label, f"cannot be read as a vector layer ({exc})") from exc
    names = [str(name) for name, geom_type in layers if geom_type is not None]
    if layer is not None:
        if str(layer) not in [str(name) for name, _ in layers]:
            raise AreaError(
                label, f"has no layer '{layer}' (layers: {', '.join(names) or 'none'})"
            )
        return layer
    if not names:
        raise AreaError(label, "has no layer with geometries")
    if len(names) > 1:
        raise AreaError(
            label,
            f"has {len(names)} layers ({', '.join(names)}): name the one to read, "
            + layer_key.format(name=names[0]),
        )
    return names[0]


def _polygonal_part(geom):
    """The polygonal parts of a geometry as one (Multi)Polygon, or None."""
    parts = [
        p
        for p in shapely.get_parts(geom)
        if p.geom_type in _POLYGONAL and not p.is_empty
    ]
    if not parts:
        return None
    merged = shapely.unary_union(parts)
    return merged if merged.geom_type in _POLYGONAL and not merged.is_empty else None


def _repair(gdf, label):
    """make_valid the invalid geometries, keeping their polygonal parts."""
    invalid = np.flatnonzero(~gdf.geometry.is_valid.to_numpy())
    if invalid.size == 0:
        return gdf
    geoms = gdf.geometry.to_numpy().copy()
    broken = []
    for i in invalid:
        fixed = _polygonal_part(shapely.make_valid(geoms[i]))
        if fixed is None:
            broken.append(i)
        geoms[i] = fixed
    if broken:
        raise AreaError(
            label,
            _which(
                broken,
                "has an invalid geometry that make_valid cannot repair",
                "have invalid geometries that make_valid cannot repair",
            ),
        )
    warnings.warn(
        f"{label}: repaired {invalid.size} invalid "
        f"{'geometry' if invalid.size == 1 else 'geometries'} "
        f"({_which(invalid, '', '').strip()}) with make_valid",
        stacklevel=3,
    )
    return gdf.set_geometry(geoms, crs=gdf.crs)


def _check_extent(gdf, geo, label):
    dem = shapely.box(*geo.bounds).buffer(1e-6 * geo.dx, join_style="mitre")
    geoms = gdf.geometry.to_numpy()
    outside = np.flatnonzero(~shapely.intersects(geoms, dem))
    bounds = ", ".join(f"{b:.6g}" for b in geo.bounds)
    where = f"the DEM ({_crs_name(geo.crs)} bounds {bounds})"
    if outside.size:
        raise AreaError(
            label, f"{outside.size} of {len(gdf)} features lie outside {where}"
        )
    partly = np.flatnonzero(~shapely.within(geoms, dem))
    if partly.size:
        raise AreaError(
            label,
            _which(partly, "lies", "lie") + f" partly outside {where}: "
            "sources are not clipped, clip or fix them",
        )


def read_polygons(
    path,
    geo,
    *,
    layer=None,
    what="failures",
    label=None,
    layer_key='e.g. layer="{name}"',
):
    """Read a polygon layer, checked, repaired and in the DEM's CRS.

    Parameters
    ----------
    path : path-like
        Any OGR vector source.
    geo : RasterGeo
        The DEM; features must lie within it.
    layer : str, optional
        Layer name; default the only layer with geometries (a file with
        several is refused, naming them).
    layer_key : str, optional
        How the user names the layer, for that message, with ``{name}`` for
        the first layer's name (e.g. ``'inputs.failures_layer = "{name}" in
        area.toml'``).
    what : str, optional
        What the layer holds, for messages ("failures", "observed"). The id
        column is ``failure_id`` for failures, ``feature_id`` otherwise.
    label : str, optional
        The file's name in messages (default: ``path`` as given).

    Returns
    -------
    geopandas.GeoDataFrame
        All original attributes, geometries 2-D (Multi)Polygons in the DEM's CRS,
        plus the id column 0..n-1 in file order.

    Raises
    ------
    AreaError
        Missing or unreadable file, no CRS, no features, empty or non-polygon
        geometries, invalid geometries that cannot be repaired, features
        entirely or partly outside the DEM.

    Warns
    -----
    UserWarning
        When invalid geometries were repaired.
    """
    label = str(path) if label is None else label
    if not Path(path).exists():
        raise AreaError(label, "file not found")
    layer = _spatial_layer(path, layer, label, layer_key)
    try:
        gdf = gpd.read_file(path, layer=layer, engine="pyogrio")
    except (DataSourceError, DataLayerError, OSError, ValueError) as exc:
        raise AreaError(label, f"cannot be read as a vector layer ({exc})") from exc
    if len(gdf) == 0:
        raise AreaError(label, f"has no features: the {what} layer needs polygons")
    if gdf.crs is None:
        raise AreaError(
            label,
            f"the layer has no CRS and the DEM is in {_crs_name(geo.crs)}: "
            "assign one (e.g. ogr2ogr -a_srs EPSG:... OUT IN)",
        )
    gdf = gdf.reset_index(drop=True)
    geoms = gdf.geometry.to_numpy()
    empty = np.flatnonzero(shapely.is_missing(geoms) | shapely.is_empty(geoms))
    if empty.size:
        raise AreaError(label, _which(empty, "has no geometry", "have no geometry"))
    types = shapely.get_type_id(geoms)
    bad = np.flatnonzero(~np.isin(types, (3, 6)))  # Polygon, MultiPolygon
    if bad.size:
        kinds = sorted({geoms[i].geom_type for i in bad})
        raise AreaError(
            label,
            _which(bad, "is not a polygon", "are not polygons")
            + f" ({', '.join(kinds)}): {what} must be Polygon or MultiPolygon",
        )
    gdf = gdf.set_geometry(shapely.force_2d(geoms), crs=gdf.crs)
    gdf = _repair(gdf, label)
    if not gdf.crs.equals(geo.crs):
        gdf = gdf.to_crs(geo.crs)
        if not np.isfinite(gdf.total_bounds).all():
            raise AreaError(label, f"cannot be reprojected to {_crs_name(geo.crs)}")
    _check_extent(gdf, geo, label)
    column = id_column(what)
    ids = np.arange(len(gdf), dtype=np.int64)
    if column in gdf.columns:
        if not np.array_equal(gdf[column].to_numpy(), ids):
            warnings.warn(
                f"{label}: its '{column}' attribute is kept as '{column}_in_file'; "
                f"'{column}' is renumbered 0..{len(gdf) - 1} in file order",
                stacklevel=2,
            )
            gdf = gdf.rename(columns={column: f"{column}_in_file"})
        else:
            gdf = gdf.drop(columns=column)
    gdf.insert(0, column, ids)
    return gdf


def rasterize_polygons(gdf, geo, *, values=None, all_touched=False, fill=None):
    """Burn polygons onto the DEM grid; values at node (lower-left first).

    A cell is inside a polygon when its centre is (``all_touched=False``) or
    when the polygon touches it. Where polygons overlap the later one wins.

    Parameters
    ----------
    gdf : geopandas.GeoDataFrame
        In the DEM's CRS.
    geo : RasterGeo
    values : str or array-like, optional
        A column name or one value per feature; default 1 (a uint8 mask).
    all_touched : bool, optional
    fill : number, optional
        Value outside the polygons: 0 for the mask, -1 for integer values,
        NaN for float values.

    Returns
    -------
    ndarray
        uint8 (mask), int64 or float64, at node.

    Examples
    --------
    >>> import geopandas as gpd, shapely
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 30), (3, 4), 10)
    >>> gdf = gpd.GeoDataFrame(geometry=[shapely.box(0, 0, 20, 10)], crs=32654)
    >>> rasterize_polygons(gdf, geo).tolist()
    [1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    >>> rasterize_polygons(gdf, geo, values=[7])[:3].tolist()
    [7, 7, -1]
    """
    geoms = list(gdf.geometry)
    if values is None:
        burn, dtype, default = np.ones(len(geoms)), np.uint8, 0
    else:
        burn = np.asarray(gdf[values] if isinstance(values, str) else values)
        if burn.shape != (len(geoms),):
            raise ValueError(f"{len(burn)} values for {len(geoms)} polygons")
        if np.issubdtype(burn.dtype, np.integer):
            dtype, default = np.int64, -1
        else:
            dtype, default = np.float64, np.nan
    fill = default if fill is None else fill
    shape = geo.nrows, geo.ncols
    if not geoms:
        return np.full(geo.nrows * geo.ncols, fill, dtype=dtype)
    # GDAL burns int32/float64; int64 ids are far below 2**31.
    work = np.int32 if dtype == np.int64 else dtype
    band = rasterio.features.rasterize(
        zip(geoms, burn.astype(work).tolist(), strict=True),
        out_shape=shape,
        transform=geo.transform,
        fill=fill,
        all_touched=all_touched,
        dtype=work,
    )
    return geo.to_node_order(band).astype(dtype)


def nodes_under(geom, geo, *, all_touched=False):
    """Node ids of the cells under one polygon (cheap: works on its window).

    Parameters
    ----------
    geom : shapely geometry
        In the DEM's CRS.
    geo : RasterGeo
    all_touched : bool, optional
        Every cell the polygon touches, not only those whose centre it holds.

    Returns
    -------
    ndarray of int64
        Sorted node ids.

    Examples
    --------
    >>> import shapely
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 30), (3, 4), 10)
    >>> nodes_under(shapely.box(10, 20, 30, 30), geo).tolist()
    [9, 10]
    >>> nodes_under(shapely.box(12, 22, 13, 23), geo).tolist()
    []
    >>> nodes_under(shapely.box(12, 22, 13, 23), geo, all_touched=True).tolist()
    [9]
    """
    left, bottom, right, top = geom.bounds
    x_left, _, _, y_top = geo.bounds
    c0 = max(int(np.floor((left - x_left) / geo.dx)), 0)
    r0 = max(int(np.floor((y_top - top) / geo.dx)), 0)
    c1 = min(int(np.ceil((right - x_left) / geo.dx)), geo.ncols)
    r1 = min(int(np.ceil((y_top - bottom) / geo.dx)), geo.nrows)
    if c1 <= c0 or r1 <= r0:
        return np.empty(0, dtype=np.int64)
    window = Affine(geo.dx, 0, x_left + c0 * geo.dx, 0, -geo.dx, y_top - r0 * geo.dx)
    inside = rasterio.features.geometry_mask(
        [geom], (r1 - r0, c1 - c0), window, all_touched=all_touched, invert=True
    )
    rows, cols = np.nonzero(inside)
    nodes = (geo.nrows - 1 - (rows + r0)) * geo.ncols + (cols + c0)
    return np.sort(nodes.astype(np.int64))
