"""Polygons of the patches of a mask at node (:func:`mask_to_polygons`).

The one polygonizer of the package: the importer's source and observed
patches (8-connected), the run's affected area and error patches
(4-connected) and the synthetic areas' observed outlines (4-connected,
simplified) all come from it.
"""

import geopandas as gpd
import numpy as np
import rasterio.features
import shapely
from scipy import ndimage
from shapely.geometry import shape as to_shape

__all__ = ["label_polygons", "mask_to_polygons"]

_STRUCTURE = {4: None, 8: np.ones((3, 3), dtype=int)}


def mask_to_polygons(mask, geo, *, connectivity=4, simplify=0.0):
    """One polygon per patch of the cells where ``mask`` is set.

    Parameters
    ----------
    mask : array-like of bool
        At node (lower-left first).
    geo : RasterGeo
        The DEM grid (``to_band``, ``transform``, ``dx``, ``crs``).
    connectivity : {4, 8}
        Cells of one patch share an edge (4) or an edge or a corner (8).
        With 4, patches come in the order GDAL traces them; with 8, in
        raster order of their first cell (top row first), a patch of cells
        touching only at corners being one (valid) MultiPolygon.
    simplify : float
        Douglas-Peucker tolerance in cells (a drawn line, not a staircase);
        0 keeps the cell edges. Every geometry goes through
        ``shapely.make_valid``.

    Returns
    -------
    geopandas.GeoDataFrame
        ``cells`` and ``area_m2`` (cells x cell area) per patch, in the DEM's
        CRS.

    Raises
    ------
    ValueError
        ``connectivity`` neither 4 nor 8.

    Examples
    --------
    >>> import numpy as np
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 30), (3, 3), 10)
    >>> band = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 0]], bool)  # diagonal pair
    >>> nodes = geo.to_node_order(band)
    >>> mask_to_polygons(nodes, geo)["cells"].tolist()
    [1, 1]
    >>> gdf = mask_to_polygons(nodes, geo, connectivity=8)
    >>> gdf["cells"].tolist(), gdf.geometry[0].geom_type, float(gdf.area[0])
    ([2], 'MultiPolygon', 200.0)
    """
    if connectivity not in _STRUCTURE:
        raise ValueError(f"connectivity must be 4 or 8, got {connectivity!r}")
    band = geo.to_band(np.asarray(mask, dtype=bool))
    tol = float(simplify) * abs(geo.transform.a)
    if connectivity == 4:
        geoms = [
            to_shape(g)
            for g, v in rasterio.features.shapes(
                band.astype(np.uint8), mask=band, transform=geo.transform
            )
            if v == 1
        ]
        cells = np.array([round(g.area / geo.dx**2) for g in geoms], dtype=np.int64)
    else:
        labels, n = ndimage.label(band, structure=_STRUCTURE[connectivity])
        geoms = [shapely.unary_union(p) for p in _label_shapes(labels, n, geo)]
        cells = np.bincount(labels.ravel(), minlength=n + 1)[1:].astype(np.int64)
    if tol > 0:
        geoms = [g.simplify(tol, preserve_topology=True) for g in geoms]
    geoms = [shapely.make_valid(g) for g in geoms]
    return gpd.GeoDataFrame(
        {"cells": cells, "area_m2": cells * geo.dx**2},
        geometry=geoms,
        crs=geo.crs,
    )


def _label_shapes(band_labels, n, geo):
    """The 4-connected pieces of each label ``1..n`` of a top-down raster."""
    parts = [[] for _ in range(n)]
    for g, v in rasterio.features.shapes(
        band_labels.astype(np.int32), mask=band_labels > 0, transform=geo.transform
    ):
        parts[int(v) - 1].append(to_shape(g))
    return parts


def label_polygons(labels, n, geo):
    """The outline of each label ``1..n`` of a labelled raster at node.

    One pass over the raster for all labels: each label's 4-connected
    pieces, each made valid, joined (``None`` for a label with no cell).

    Examples
    --------
    >>> import numpy as np
    >>> from affine import Affine
    >>> from landlab_dipm.io.raster import RasterGeo
    >>> geo = RasterGeo("EPSG:32654", Affine(10, 0, 0, 0, -10, 20), (2, 3), 10)
    >>> labels = np.array([1, 1, 0, 0, 0, 2])  # node order, bottom row first
    >>> [round(g.area) for g in label_polygons(labels, 2, geo)]
    [200, 100]
    """
    parts = _label_shapes(geo.to_band(np.asarray(labels)), n, geo)
    return [
        shapely.union_all([shapely.make_valid(g) for g in p]) if p else None
        for p in parts
    ]
