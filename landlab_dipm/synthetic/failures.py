"""Step 2 of a synthetic area: shallow slope-failure polygons (make_failures)."""

import math

import numpy as np
from scipy import ndimage

from ..gradient import image_gradient
from .common import _rng

__all__ = ["make_failures"]


def _bilinear(a, fy, fx):
    """Bilinear sample of a 2-D array at fractional (row, col)."""
    ny, nx = a.shape
    fy = min(max(fy, 0.0), ny - 1.0)
    fx = min(max(fx, 0.0), nx - 1.0)
    r, c = min(int(fy), ny - 2), min(int(fx), nx - 2)
    ty, tx = fy - r, fx - c
    return (
        a[r, c] * (1 - ty) * (1 - tx)
        + a[r, c + 1] * (1 - ty) * tx
        + a[r + 1, c] * ty * (1 - tx)
        + a[r + 1, c + 1] * ty * tx
    )


def _downslope_path(gy, gx, slope, start, length, dx):
    """Steepest-descent path (fractional row, col) of up to ``length`` m."""
    step = 0.25
    path = [start]
    fy, fx = start
    for _ in range(int(length / (step * dx))):
        a, b = _bilinear(gy, fy, fx), _bilinear(gx, fy, fx)
        g = math.hypot(a, b)
        if g < 1e-9 or _bilinear(slope, fy, fx) < 12.0:
            break
        fy, fx = fy - step * a / g, fx - step * b / g
        if not (0.0 <= fy <= gy.shape[0] - 1 and 0.0 <= fx <= gy.shape[1] - 1):
            break
        path.append((fy, fx))
    return np.array(path)


def _scar(path_xy, width, rng):
    """A spoon-shaped scar: round crown, widest in the upper third, narrow toe."""
    import shapely

    n = len(path_xy)
    t = np.linspace(0.0, 1.0, n)
    half = 0.5 * width * (0.7 + 0.3 * np.sin(np.pi * np.minimum(1.5 * t, 1.0)))
    half *= 1.0 - 0.45 * t
    half *= 1.0 + 0.08 * rng.standard_normal() * np.sin(np.pi * t * rng.uniform(1, 3))
    keep = np.unique(np.linspace(0, n - 1, min(n, 24)).round().astype(int))
    discs = [shapely.Point(path_xy[i]).buffer(half[i], quad_segs=8) for i in keep]
    hulls = [
        shapely.convex_hull(shapely.union(a, b))
        for a, b in zip(discs[:-1], discs[1:], strict=True)
    ] or discs
    return shapely.make_valid(shapely.union_all(hulls).simplify(0.2))


def make_failures(
    terrain,
    *,
    seed,
    n,
    depth_range=(1.0, 2.5),
    margin=None,
    near_floor=300.0,
    tributary=0.3,
):
    """Shallow slope-failure polygons on the steep upper slopes.

    Crowns are drawn among cells with slopes of 25-40 degrees in the upper
    part of the local relief (near ridges), away from the edges; each scar
    follows the steepest descent for 50-140 m (it ends earlier where the slope
    eases below 12 degrees) and is 20-45 m wide, widest in its upper third.
    Scars do not overlap (15 m apart at least) and stay off the valley floor.

    Parameters
    ----------
    terrain : Terrain
    seed : int
    n : int
        Number of failures wanted; fewer are returned when the terrain has
        no room for more.
    depth_range : tuple of float
        Failure depths (m) are uniform in this range.
    margin : float, optional
        Distance kept from the edges (m); default 30 cells.
    near_floor : float, optional
        Crowns are drawn with weights ``exp(-d / near_floor)``, ``d`` the
        distance to the valley floor (m), so that most runouts reach it;
        None draws them uniformly.
    tributary : float
        Chance of keeping a crown whose steepest descent ends in a tributary
        valley rather than on the floor (0..1).

    Returns
    -------
    geopandas.GeoDataFrame
        In ``terrain.crs``, one row per failure: ``id`` (1..n), ``type``
        ("slope failure"), ``depth_m``, ``area_m2``, ``length_m``,
        ``width_m``, ``slope_deg`` (mean under the scar) and the polygon.

    Examples
    --------
    >>> from landlab_dipm.synthetic import make_terrain
    >>> t = make_terrain((60, 60), 10.0, seed=3)
    >>> f = make_failures(t, seed=3, n=3, margin=60.0)
    >>> len(f), bool(f.geometry.is_valid.all()), f["type"].iloc[0]
    (3, True, 'slope failure')
    >>> bool(f["depth_m"].between(1.0, 2.5).all())
    True
    """
    import geopandas as gpd
    import shapely

    rng = _rng(seed, 1)
    dx = terrain.dx
    z = terrain.elevation
    slope = terrain.slope_deg()
    gy, gx = image_gradient(ndimage.gaussian_filter(z, 1.0), dx)
    window = max(3, int(round(150.0 / dx)) | 1)
    zmax = ndimage.maximum_filter(z, size=window, mode="nearest")
    zmin = ndimage.minimum_filter(z, size=window, mode="nearest")
    upper = (z - zmin) > 0.5 * np.maximum(zmax - zmin, 1e-9)
    margin = 30 * dx if margin is None else float(margin)
    m = int(math.ceil(margin / dx))
    inner = np.zeros(z.shape, dtype=bool)
    inner[m:-m, m:-m] = True
    steep = (slope >= 25.0) & (slope <= 40.0)
    candidates = np.argwhere(steep & upper & inner & ~terrain.floor)
    # Weighted draw without replacement (Efraimidis-Spirakis): crowns within a
    # few hundred metres of the floor are likelier, as their runout reaches it.
    dist_floor = ndimage.distance_transform_edt(~terrain.floor) * dx
    dist = dist_floor[tuple(candidates.T)]
    weight = np.exp(-dist / near_floor) if near_floor else np.ones(len(dist))
    u = rng.uniform(1e-12, 1.0, len(candidates))
    candidates = candidates[np.argsort(-np.log(u) / weight, kind="stable")]
    x0, y0 = terrain.x0, terrain.y0
    left, bottom, right, top = terrain.bounds
    keep_out = shapely.box(left + margin, bottom + margin, right - margin, top - margin)
    floor_cells = terrain.floor
    scars, rows, taken = [], [], []
    for r, c in candidates[: 50 * max(int(n), 1)]:
        if len(scars) >= n:
            break
        length = rng.uniform(50.0, 140.0)
        width = rng.uniform(20.0, 45.0)
        path = _downslope_path(gy, gx, slope, (float(r), float(c)), length, dx)
        run = np.hypot(*np.diff(path, axis=0).T).sum() * dx if len(path) > 1 else 0
        if run < max(0.6 * length, 2 * dx):
            continue
        # Most scars sit on the valley sides, straight above the floor; the
        # others feed tributary valleys.
        fall = _downslope_path(gy, gx, slope, (float(r), float(c)), 400.0, dx)
        end = fall[-1].round().astype(int)
        if dist_floor[end[0], end[1]] > 30.0 and rng.random() > tributary:
            continue
        xy = np.column_stack([x0 + path[:, 1] * dx, y0 + path[:, 0] * dx])
        poly = _scar(xy, width, rng)
        if poly.geom_type != "Polygon" or not keep_out.contains(poly):
            continue
        if any(poly.distance(other) < 15.0 for other in taken):
            continue
        inside = shapely.contains_xy(
            poly,
            x0 + np.arange(z.shape[1])[None, :] * dx,
            y0 + np.arange(z.shape[0])[:, None] * dx,
        )
        if not inside.any() or (inside & floor_cells).any():
            continue
        mean_slope = float(slope[inside].mean())
        if mean_slope < 20.0:
            continue
        taken.append(poly)
        scars.append(poly)
        rows.append(
            {
                "id": len(scars),
                "type": "slope failure",
                "depth_m": round(float(rng.uniform(*depth_range)), 2),
                "area_m2": round(float(poly.area), 1),
                "length_m": round(float(run), 1),
                "width_m": round(float(width), 1),
                "slope_deg": round(mean_slope, 1),
            }
        )
    columns = ["id", "type", "depth_m", "area_m2", "length_m", "width_m", "slope_deg"]
    frame = {k: [row[k] for row in rows] for k in columns}
    return gpd.GeoDataFrame(frame, geometry=scars, crs=terrain.crs)
