"""Step 4 of a synthetic area: the observed outline a mapper would have drawn."""

import math

import numpy as np
from scipy import ndimage

from ..outlines import close_gaps, disk
from .common import _rng

__all__ = ["degrade_mask", "mask_to_polygons"]


def degrade_mask(mask, *, seed, closing=2, opening=1, blur=1.0, shift=1.0, min_cells=4):
    """What a mapper draws of an affected area: smooth, slightly off, no holes.

    The mask is closed (gaps between tracks up to ``closing`` cells bridged)
    and opened (specks up to ``opening`` cells removed), blurred with a
    Gaussian of ``blur`` cells, shifted by 0.5 to 1 times ``shift`` cells in a
    random direction (misregistration, bilinear: sub-cell shifts too) and cut
    at 0.5 (a smooth outline); holes are filled and patches under
    ``min_cells`` dropped.

    Parameters
    ----------
    mask : ndarray of bool, (nrows, ncols)
    seed : int
    closing, opening : int
        Radii (cells) of the disk structuring elements; 0 skips.
    blur : float
        Gaussian sigma (cells); 0 skips.
    shift : float
        Largest misregistration (cells).
    min_cells : int

    Returns
    -------
    ndarray of bool

    Examples
    --------
    >>> import numpy as np
    >>> m = np.zeros((20, 20), bool); m[5:15, 5:12] = True; m[9, 8] = False
    >>> d = degrade_mask(m, seed=1)
    >>> bool(d[9:11, 7:10].all()), 50 < int(d.sum()) < 90
    (True, True)
    """
    rng = _rng(seed, 3)
    m = np.asarray(mask, dtype=bool)
    pad = max(closing, opening, int(math.ceil(3 * blur)), int(math.ceil(shift))) + 1
    work = np.pad(m, pad)
    if closing > 0:
        work = close_gaps(work, closing)
    if opening > 0:
        work = ndimage.binary_opening(work, structure=disk(opening))
    soft = work.astype(float)
    if blur > 0:
        soft = ndimage.gaussian_filter(soft, blur)
    if shift > 0:
        angle = rng.uniform(0.0, 2.0 * math.pi)
        offset = shift * rng.uniform(0.5, 1.0)
        soft = ndimage.shift(
            soft, (offset * math.sin(angle), offset * math.cos(angle)), order=1
        )
    work = soft >= 0.5
    work = ndimage.binary_fill_holes(work)
    labels, n = ndimage.label(work, structure=np.ones((3, 3)))
    if n:
        sizes = np.bincount(labels.ravel())
        small = sizes < min_cells
        small[0] = False
        work[small[labels]] = False
    return work[pad:-pad, pad:-pad]


def mask_to_polygons(mask, terrain, *, simplify=0.3):
    """Outline polygons of a node-order mask, in map coordinates, as a list.

    The 4-connected patches of :func:`landlab_dipm.io.polygonize.mask_to_polygons`,
    simplified, each split into its polygons.

    Parameters
    ----------
    mask : ndarray of bool, (nrows, ncols)
        Node order.
    terrain : Terrain or RasterGeo
        The grid (a Terrain gives its ``.geo``).
    simplify : float
        Douglas-Peucker tolerance in cells (a drawn line, not a staircase); 0
        keeps the cell edges.

    Returns
    -------
    list of shapely.Polygon

    Examples
    --------
    >>> import numpy as np
    >>> from landlab_dipm.synthetic import make_terrain
    >>> t = make_terrain((30, 30), 10.0, seed=1)
    >>> m = np.zeros((30, 30), bool); m[2:5, 3:7] = True
    >>> [round(p.area) for p in mask_to_polygons(m, t, simplify=0)]
    [1200]
    """
    from ..io.polygonize import mask_to_polygons as polygonize

    geo = getattr(terrain, "geo", terrain)
    gdf = polygonize(np.asarray(mask, dtype=bool).ravel(), geo, simplify=simplify)
    return [
        g
        for poly in gdf.geometry
        for g in getattr(poly, "geoms", [poly])
        if g.geom_type == "Polygon"
    ]
