"""Procedural study areas with a hidden effect, for testing the discovery loop.

A synthetic area is made in five steps, each deterministic from its seed:

1. :func:`make_terrain`: ash-covered hills of 25-40 degree slopes, dissected
   by tributary valleys, around flat valley-floor fields; optionally a river
   along the main valley.
2. :func:`make_failures`: shallow (1-2.5 m) source polygons on the steep upper
   slopes, elongated downslope.
3. :func:`make_covariates`: land cover (1 forest, 2 grass, 3 field, 4 water),
   soil depth (m), wetness (0..1) and a decoy, ``geology_index``, structured
   in space but tied to no physics.
4. :func:`truth_run`: the DIPM with the hidden effect(s), giving the affected
   area; :func:`degrade_mask` and :func:`mask_to_polygons` turn it into what a
   human mapper would have drawn (smoothed outline, a cell of misregistration,
   holes filled).
5. :func:`make_area` writes it all as a study-area folder (``docs/area_format.md``).
   The hidden effect is named only in ``truth.json``, never in ``area.toml``.

Two-dimensional arrays here are in node order: ``a.ravel()`` is a Landlab node
field, row 0 is the southern row (the reverse of a raster's rows).

The terrain is built without a landscape model: a large-scale random field
sets the valley floor, which rises towards the hills in footslope aprons a
little gentler than ``i_cr`` (5.5 degrees, flat 200 m out); tributary valleys
(8 degree thalwegs) are flow lines of the distance to the floor, perturbed by
noise, from valley heads 140 m apart; elevation rises from floor and valley
lines at 26-44 degrees (a min-plus propagation on the 8-neighbour grid), is
capped smoothly at the hill tops, smoothed over about 12 m, and its
single-cell sinks are filled. The result drains: a runout comes to rest where
the ground eases below ``i_cr``, on the aprons and the floor.

What a hidden effect can show depends on the DIPM's physics. Deposits form
where the bed eases below ``i_cr``; Manning's ``n`` mostly sets how fast the
flow gets there, so a roughness effect moves the edges and toes of the
affected area by a cell or two only, while an effect on ``i_cr`` (water
uptake) moves whole toes. ``truth.json`` records both the truth and the
baseline scored against the observed area, so the size of the signal is known.
"""

import json
import math
import textwrap
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from affine import Affine
from scipy import ndimage

from .outlines import close_gaps, disk

__all__ = [
    "DEFAULT_CRS",
    "LANDCOVER_CLASSES",
    "COVARIATE_KINDS",
    "COVARIATE_UNITS",
    "Terrain",
    "SyntheticArea",
    "smooth_random_field",
    "make_terrain",
    "make_failures",
    "make_covariates",
    "make_synthetic_area",
    "truth_run",
    "degrade_mask",
    "mask_to_polygons",
    "make_area",
    "read_truth",
    "TRUTH_FILE",
]

#: JGD2011 / Japan Plane Rectangular CS XII (Hokkaido, Iburi included), metres.
DEFAULT_CRS = "EPSG:6680"

#: Land-cover codes: code -> (label, colour).
LANDCOVER_CLASSES = {
    1: ("forest", "#2d6a2d"),
    2: ("grass", "#a6d96a"),
    3: ("field", "#e8cf7a"),
    4: ("water", "#2b83ba"),
}

#: Kind of each covariate :func:`make_covariates` returns.
COVARIATE_KINDS = {
    "landcover": "categorical",
    "soil_depth": "continuous",
    "wetness": "continuous",
    "geology_index": "continuous",
}

#: Units of the continuous covariates (``units`` in ``area.toml``).
COVARIATE_UNITS = {"soil_depth": "m", "wetness": "1", "geology_index": "1"}

#: Name of the file holding the hidden truth of an area.
TRUTH_FILE = "truth.json"

#: Footslope aprons at the edge of the valley floor: slope (deg), width and
#: the width over which they ease to flat (m).
_APRON = (5.5, 200.0, 60.0)

_NEIGHBOURS = tuple((a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b)


def _rng(seed, stream):
    """Independent generator ``stream`` of ``seed`` (terrain, failures, ...)."""
    return np.random.default_rng([int(seed), int(stream)])


def smooth_random_field(shape, dx, length, rng):
    """Gaussian random field of zero mean, unit variance, correlation ``length``.

    White noise filtered in Fourier space with a Gaussian of standard
    deviation ``length`` (m); periodic.

    Examples
    --------
    >>> import numpy as np
    >>> f = smooth_random_field((64, 64), 10.0, 50.0, np.random.default_rng(0))
    >>> round(float(f.mean()), 6) == 0.0, round(float(f.std()), 6)
    (True, 1.0)
    """
    noise = rng.standard_normal(shape)
    ky = np.fft.fftfreq(shape[0], d=dx)[:, None]
    kx = np.fft.rfftfreq(shape[1], d=dx)[None, :]
    kernel = np.exp(-2.0 * (math.pi * length) ** 2 * (kx**2 + ky**2))
    f = np.fft.irfft2(np.fft.rfft2(noise) * kernel, s=shape)
    f -= f.mean()
    return f / f.std()


def _neighbour(a, dr, dc, fill):
    """``a[r + dr, c + dc]`` for every cell, ``fill`` beyond the edge."""
    ny, nx = a.shape
    p = np.pad(a, 1, constant_values=fill)
    return p[1 + dr : 1 + dr + ny, 1 + dc : 1 + dc + nx]


def _propagate(z, rise, max_iter=10000):
    """Min-plus propagation: ``z = min(z, z_neighbour + rise * distance)``."""
    z = z.copy()
    for _ in range(max_iter):
        before = z.copy()
        for dr, dc in _NEIGHBOURS:
            step = math.hypot(dr, dc)
            r = 0.5 * (rise + _neighbour(rise, dr, dc, 0.0))
            np.minimum(z, _neighbour(z, dr, dc, np.inf) + r * step, out=z)
        if np.array_equal(before, z):
            break
    return z


def _fill_sinks(z, fixed, max_iter=200):
    """Raise single-cell sinks (outside ``fixed``) just above their lowest neighbour."""
    z = z.copy()
    for _ in range(max_iter):
        low = np.min([_neighbour(z, dr, dc, np.inf) for dr, dc in _NEIGHBOURS], axis=0)
        sink = (z <= low) & ~fixed
        if not sink.any():
            break
        z[sink] = low[sink] + 1e-3
    return z


def _apron(dist):
    """Apron height at distance ``dist`` (m) from the hill foot into the floor."""
    angle, width, ease = _APRON
    t = np.tan(np.radians(angle))
    d = np.clip(width - dist, 0.0, None)  # distance from the outer edge
    return t * np.where(d < ease, 0.5 * d**2 / ease, d - 0.5 * ease)


def _slope_deg(z, dx):
    gy, gx = np.gradient(z, dx)
    return np.degrees(np.arctan(np.hypot(gx, gy)))


@dataclass(frozen=True)
class Terrain:
    """A procedural DEM and the hidden structure it was built from.

    Attributes
    ----------
    elevation : ndarray of float, (nrows, ncols)
        Metres, node order (row 0 south).
    floor : ndarray of bool
        The flat valley floor (fields).
    river : ndarray of bool
        River channel cells (all False without a river).
    valleys : ndarray of bool
        Tributary valley lines in the hills.
    dx : float
        Cell size (m).
    xy_of_lower_left : tuple of float
        Map coordinates of the lower-left corner of the lower-left cell.
    crs : str
        Projected CRS in metres.
    kind : str
        ``"hills"`` or ``"valley"``.
    seed : int
    """

    elevation: np.ndarray
    floor: np.ndarray
    river: np.ndarray
    valleys: np.ndarray
    dx: float
    xy_of_lower_left: tuple
    crs: str
    kind: str
    seed: int

    @property
    def shape(self):
        """``(nrows, ncols)``."""
        return self.elevation.shape

    @property
    def x0(self):
        """x of node 0 (the centre of the lower-left cell)."""
        return self.xy_of_lower_left[0] + 0.5 * self.dx

    @property
    def y0(self):
        """y of node 0."""
        return self.xy_of_lower_left[1] + 0.5 * self.dx

    @property
    def xy(self):
        """Node coordinates ``(x, y)`` as 2-D arrays."""
        ny, nx = self.shape
        x = self.x0 + self.dx * np.arange(nx)
        y = self.y0 + self.dx * np.arange(ny)
        return np.meshgrid(x, y)

    @property
    def bounds(self):
        """``(left, bottom, right, top)`` of the cell edges."""
        left, bottom = self.xy_of_lower_left
        ny, nx = self.shape
        return (left, bottom, left + nx * self.dx, bottom + ny * self.dx)

    @property
    def transform(self):
        """North-up pixel-corner transform of the raster."""
        left, _, _, top = self.bounds
        return Affine(self.dx, 0.0, left, 0.0, -self.dx, top)

    @property
    def geo(self):
        """The :class:`~landlab_dipm.io.raster.RasterGeo` of the DEM."""
        from .io.raster import RasterGeo

        return RasterGeo(self.crs, self.transform, self.shape, self.dx)

    def slope_deg(self):
        """Slope (degrees) from central differences."""
        return _slope_deg(self.elevation, self.dx)

    def to_grid(self):
        """A ``RasterModelGrid`` with ``topographic__elevation`` (map coordinates)."""
        from landlab import RasterModelGrid

        grid = RasterModelGrid(
            self.shape, xy_spacing=self.dx, xy_of_lower_left=(self.x0, self.y0)
        )
        grid.add_field(
            "topographic__elevation", self.elevation.ravel().astype(float), at="node"
        )
        return grid


def _valley_axis(rng, x, length_y):
    """y of the main valley axis along x: a gentle meander across the area."""
    length_x = x.max() - x.min() + 1.0
    phase = rng.uniform(0.0, 2.0 * math.pi)
    wavelength = rng.uniform(0.8, 1.4) * length_x
    offset = rng.uniform(-0.08, 0.08)
    return length_y * (
        0.5 + offset + 0.1 * np.sin(2 * math.pi * x / wavelength + phase)
    )


def _valley_heads(rng, dist_floor, spacing_cells, min_dist):
    cand = np.argwhere(dist_floor > min_dist)
    rng.shuffle(cand)
    taken = np.zeros(dist_floor.shape, dtype=bool)
    heads = []
    r = int(spacing_cells)
    for i, j in cand:
        if taken[i, j]:
            continue
        heads.append((int(i), int(j)))
        taken[max(0, i - r) : i + r + 1, max(0, j - r) : j + r + 1] = True
    return heads


def _trace_valleys(heads, potential, floor, dx):
    """Rasterised flow lines of ``potential`` from each head down to the floor."""
    ny, nx = floor.shape
    gy, gx = np.gradient(potential, dx)
    lines = np.zeros(floor.shape, dtype=bool)
    for i, j in heads:
        py, px = float(i), float(j)
        for _ in range(4 * (ny + nx)):
            r, c = int(round(py)), int(round(px))
            if not (0 <= r < ny and 0 <= c < nx) or floor[r, c]:
                break
            lines[r, c] = True
            g = math.hypot(gy[r, c], gx[r, c])
            if g < 1e-9:
                break
            py -= 0.5 * gy[r, c] / g
            px -= 0.5 * gx[r, c] / g
    return lines


def make_terrain(
    shape,
    dx,
    *,
    seed,
    kind="hills",
    river=None,
    xy_of_lower_left=(0.0, 0.0),
    crs=DEFAULT_CRS,
    base_elevation=40.0,
):
    """Hills of 25-40 degree slopes around flat valley-floor fields.

    Parameters
    ----------
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Cell size (m); the shapes are scaled in metres, so 5-20 m all work.
    seed : int
    kind : {"hills", "valley"}
        ``"hills"``: a branching valley floor (30 % of the area) between
        hills; ``"valley"``: one main valley (15 %) across the area.
    river : bool, optional
        A river channel (1.5 m below the floor) meandering along the main
        valley, cutting into the foot of the hills at its outer bends.
        Default: True for ``"valley"``, False for ``"hills"``.
    xy_of_lower_left : tuple of float
        Map coordinates of the lower-left cell corner.
    crs : str
        Projected CRS in metres (default JGD2011 / Japan Plane Rectangular
        CS XII, EPSG:6680).
    base_elevation : float
        Floor elevation at the western edge of the main valley (m).

    Returns
    -------
    Terrain

    Examples
    --------
    >>> t = make_terrain((60, 60), 10.0, seed=3)
    >>> t.shape, bool(t.floor.any()), bool(t.river.any())
    ((60, 60), True, False)
    >>> slope = t.slope_deg()
    >>> 20 < float(np.median(slope[~t.floor])) < 40
    True
    """
    if kind not in ("hills", "valley"):
        raise ValueError(f"kind must be 'hills' or 'valley', got {kind!r}")
    ny, nx = (int(shape[0]), int(shape[1]))
    if ny < 20 or nx < 20:
        raise ValueError(f"shape must be at least 20 x 20, got {shape!r}")
    dx = float(dx)
    if not (math.isfinite(dx) and dx > 0):
        raise ValueError(f"dx must be > 0, got {dx!r}")
    river = (kind == "valley") if river is None else bool(river)
    rng = _rng(seed, 0)
    cols, rows = np.meshgrid(np.arange(nx), np.arange(ny))
    x, y = cols * dx, rows * dx
    length_y = ny * dx

    # 1. The valley floor: low ground of a large-scale field, plus the main valley.
    f = 0.8 * smooth_random_field(shape, dx, 250.0, rng)
    f += 0.2 * smooth_random_field(shape, dx, 120.0, rng)
    axis = _valley_axis(rng, x[0], length_y)[None, :]
    d_axis = np.abs(y - axis)
    if kind == "valley":  # one main valley, 200-500 m wide
        f += -3.0 * np.exp(-((d_axis / 200.0) ** 2)) + 1.5 * d_axis / length_y
        floor_fraction = 0.15
    else:  # a branching floor between hills
        f += -1.5 * np.exp(-((d_axis / (0.06 * length_y)) ** 2))
        floor_fraction = 0.3
    # The river meanders across the floor and cuts into the hill foot at bends.
    amplitude = rng.uniform(0.9, 1.2) * (180.0 if kind == "valley" else 100.0)
    wavelength = rng.uniform(700.0, 1200.0)
    phase = rng.uniform(0.0, 2.0 * math.pi)
    meander = amplitude * np.sin(2 * math.pi * x[0] / wavelength + phase)
    d_river = np.abs(y - axis - meander[None, :])
    floor = (f < np.quantile(f, floor_fraction)) | (d_axis < max(60.0, 3 * dx))
    if river:
        floor |= d_river < max(20.0, 2 * dx)
    else:
        d_river = d_axis
    labels, _ = ndimage.label(floor)
    floor = labels == labels.flat[int(np.argmin(d_river))]
    z_floor = base_elevation + 0.004 * x + 0.002 * d_river

    # Footslope aprons: the floor rises towards the hills at a little under
    # 6 degrees (just gentler than i_cr: runouts coast on them), easing to flat
    # 200 m out (not along the river, which stays low).
    apron = _apron(ndimage.distance_transform_edt(floor) * dx)
    if river:  # a 2 degree bank at most rises from the river
        bank = math.tan(math.radians(2.0)) * np.maximum(d_river - 15.0, 0.0)
        apron = np.minimum(apron, bank)
    z_base = np.where(floor, z_floor + apron, z_floor)

    # 2. Tributary valleys: flow lines of the distance to the floor, meandering.
    dist_floor, nearest = ndimage.distance_transform_edt(~floor, return_indices=True)
    dist_floor *= dx
    foot = z_base[nearest[0], nearest[1]]  # the floor (apron) below each cell
    potential = dist_floor + 45.0 * smooth_random_field(shape, dx, 120.0, rng)
    heads = _valley_heads(rng, dist_floor, 140.0 / dx, 100.0)
    valleys = _trace_valleys(heads, potential, floor, dx) & ~floor

    # 3. Slopes rise from floor and valleys at 24-42 degrees, capped at the tops.
    start = np.full(shape, np.inf)
    start[floor] = z_base[floor]
    start[valleys] = foot[valleys] + math.tan(math.radians(8.0)) * dist_floor[valleys]
    angle = np.clip(36.0 + 5.0 * smooth_random_field(shape, dx, 300.0, rng), 26, 44)
    z = _propagate(start, np.tan(np.radians(angle)) * dx)
    cap = np.maximum(100.0 + 25.0 * smooth_random_field(shape, dx, 400.0, rng), 30.0)
    cap += math.tan(math.radians(8.0)) * dist_floor  # higher hills inland
    k = 0.08
    rel = -k * np.logaddexp(-(z - z_floor) / cap / k, -1.0 / k)
    z = z_floor + cap * rel
    z = ndimage.gaussian_filter(z, 12.0 / dx, mode="nearest")
    z = np.where(floor, z_base, np.maximum(z, z_floor + 0.05))

    # 4. The river: a channel 1.5 m deep along its meandering line.
    channel = np.zeros(shape, dtype=bool)
    if river:
        channel = floor & (d_river <= max(0.5 * dx, 6.0))
        z = np.where(channel, z - 1.5, z)
    z = _fill_sinks(z, floor)
    return Terrain(
        elevation=z,
        floor=floor,
        river=channel,
        valleys=valleys,
        dx=dx,
        xy_of_lower_left=(float(xy_of_lower_left[0]), float(xy_of_lower_left[1])),
        crs=str(crs),
        kind=kind,
        seed=int(seed),
    )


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
    gy, gx = np.gradient(ndimage.gaussian_filter(z, 1.0), dx)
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


def make_covariates(terrain, *, seed, wet_reach_m=150.0):
    """Land cover, soil depth, wetness and a decoy on the terrain's grid.

    - ``landcover`` (categorical, :data:`LANDCOVER_CLASSES`): forest (1) on
      most of the hills with grass (2) clearings; fields (3) on the valley
      floor with forest patches and windbreaks, grass at the hill foot;
      water (4) on the river.
    - ``soil_depth`` (m): 0.3-2.5 m on the hills, thinner on steep slopes;
      2.5-4 m of deposits on the floor.
    - ``wetness`` (0..1): highest at the river, high on the floor and in the
      tributary valleys, low on the hills. Its river term decays over
      ``wet_reach_m`` from the river: with the default 150 m, the floor is
      above 0.6 up to about 225 m from the river; a shorter reach confines
      the wet ground to a band along the river.
    - ``geology_index`` (0..1): a smooth random field, structured in space but
      tied to no physics: the decoy a diagnosis must not pick.

    Parameters
    ----------
    terrain : Terrain
    seed : int
    wet_reach_m : float
        Decay length of the wetness away from the river (m).

    Returns
    -------
    dict of str to ndarray
        float64, node order, shape ``terrain.shape``; kinds in
        :data:`COVARIATE_KINDS`.

    Examples
    --------
    >>> t = make_terrain((60, 60), 10.0, seed=3, kind="valley")
    >>> cov = make_covariates(t, seed=3)
    >>> sorted(cov), sorted(np.unique(cov["landcover"]).tolist())
    (['geology_index', 'landcover', 'soil_depth', 'wetness'], [1.0, 2.0, 3.0, 4.0])
    >>> bool((cov["wetness"][t.river] > 0.9).all())
    True
    """
    rng = _rng(seed, 2)
    dx = terrain.dx
    shape = terrain.shape
    floor, river, valleys = terrain.floor, terrain.river, terrain.valleys
    slope = terrain.slope_deg()
    x, y = terrain.xy

    def field_(length):
        return smooth_random_field(shape, dx, length, rng)

    clearing = field_(150.0) > 0.1
    floor_forest = field_(120.0) > 1.0
    belt_every = rng.uniform(300.0, 500.0)
    belt_dir = rng.integers(2)
    belt = np.abs(((x if belt_dir else y) - x.min()) % belt_every) < max(dx, 15.0)
    hill_dist = ndimage.distance_transform_edt(floor) * dx
    landcover = np.where(floor, 3.0, 1.0)
    landcover[~floor & clearing] = 2.0
    landcover[floor & (floor_forest | belt)] = 1.0
    landcover[floor & (hill_dist <= 20.0) & ~floor_forest] = 2.0
    landcover[river] = 4.0

    noise = field_(200.0)
    hill_soil = 2.4 * np.exp(-slope / 28.0) * (1.0 + 0.15 * noise)
    floor_soil = 3.2 + 0.4 * noise
    soil = np.where(floor, floor_soil, np.clip(hill_soil, 0.3, 2.5))
    soil[river] = 0.5

    if river.any():
        near_river = np.exp(
            -ndimage.distance_transform_edt(~river) * dx / float(wet_reach_m)
        )
    else:
        near_river = np.zeros(shape)
    if valleys.any():
        near_valley = np.exp(-ndimage.distance_transform_edt(~valleys) * dx / 25.0)
    else:
        near_valley = np.zeros(shape)
    near_floor = np.exp(-ndimage.distance_transform_edt(~floor) * dx / 40.0)
    wetness = (
        0.1
        + 0.25 * near_floor
        + 0.15 * floor
        + 0.45 * near_river
        + 0.2 * near_valley * ~floor
        + 0.04 * field_(100.0)
    )
    wetness[river] = 1.0
    wetness = np.clip(wetness, 0.0, 1.0)

    geology = np.clip(0.5 + 0.2 * field_(350.0), 0.0, 1.0)
    return {
        "landcover": landcover,
        "soil_depth": soil,
        "wetness": wetness,
        "geology_index": geology,
    }


@dataclass
class SyntheticArea:
    """An in-memory synthetic area: terrain, failures and covariates.

    Attributes
    ----------
    terrain : Terrain
    failures : geopandas.GeoDataFrame
        With ``depth_m``.
    covariates : dict of str to ndarray
        Node order, shape ``terrain.shape``.
    name : str
    """

    terrain: Terrain
    failures: object
    covariates: dict = field(default_factory=dict)
    name: str = "synthetic"

    def to_grid(self):
        """A fresh grid with ``topographic__elevation`` and ``covariate__<name>``."""
        grid = self.terrain.to_grid()
        for cname, values in self.covariates.items():
            grid.add_field(
                f"covariate__{cname}", values.ravel().astype(float), at="node"
            )
        return grid


def make_synthetic_area(
    shape,
    dx,
    *,
    seed,
    n_failures,
    kind="hills",
    river=None,
    xy_of_lower_left=(0.0, 0.0),
    crs=DEFAULT_CRS,
    name="synthetic",
    covariate_options=None,
):
    """Terrain, failures and covariates in one call (see the step functions).

    ``covariate_options`` go to :func:`make_covariates`.

    Examples
    --------
    >>> area = make_synthetic_area((60, 60), 10.0, seed=3, n_failures=2)
    >>> grid = area.to_grid()
    >>> "covariate__landcover" in grid.at_node, len(area.failures)
    (True, 2)
    """
    terrain = make_terrain(
        shape,
        dx,
        seed=seed,
        kind=kind,
        river=river,
        xy_of_lower_left=xy_of_lower_left,
        crs=crs,
    )
    margin = min(30 * terrain.dx, 0.1 * min(terrain.shape) * terrain.dx)
    failures = make_failures(terrain, seed=seed, n=n_failures, margin=margin)
    covariates = make_covariates(terrain, seed=seed, **(covariate_options or {}))
    return SyntheticArea(terrain, failures, covariates, name)


def _grid_and_failures(area, failures):
    """(grid, failures GeoDataFrame with depth_m) from any form of area."""
    from landlab import RasterModelGrid

    if isinstance(area, SyntheticArea):
        return area.to_grid(), area.failures
    if isinstance(area, RasterModelGrid):
        if failures is None:
            raise ValueError(
                "truth_run on a grid needs failures= (polygons with depth_m)"
            )
        return area, failures
    if isinstance(area, (str, Path)):
        from .io.area import load_area

        area = load_area(area)
    if hasattr(area, "grid") and hasattr(area, "failures"):
        return area.grid, area.failures
    raise TypeError(
        "area must be an area folder, an io.Area, a SyntheticArea or a "
        f"RasterModelGrid, got {type(area).__name__}"
    )


def truth_run(
    area,
    *,
    effects=(),
    manning_n=0.1,
    critical_angle_deg=6.0,
    spacing=5.0,
    failures=None,
    max_time=1800.0,
    return_model=False,
    **component_args,
):
    """Run the DIPM with the hidden effect(s); the affected area as a mask.

    Parameters
    ----------
    area : path-like, io.Area, SyntheticArea or RasterModelGrid
        An area folder (loaded with :func:`~landlab_dipm.io.area.load_area`),
        a loaded area, an in-memory synthetic area, or a grid with
        ``topographic__elevation`` and the covariates the effects need.
    effects : sequence of Effect or str
        The hidden physics: instances or specs (``NAME[:param=value,...]``).
    manning_n, critical_angle_deg, spacing : float
        Baseline parameters (paper: n = 0.1, i_cr = 6 degrees; d0 = 5 m).
    failures : geopandas.GeoDataFrame, optional
        Failure polygons with ``depth_m``; required with a bare grid.
    max_time : float
        Longest simulated time (s).
    return_model : bool
        Also return the component.
    **component_args
        Passed on to :class:`~landlab_dipm.DepthIntegratedParticleMethod`.

    Returns
    -------
    mask : ndarray of bool, (nrows, ncols)
        Node order; True where the flow has been (sources and runout).
    model : DepthIntegratedParticleMethod
        Only with ``return_model=True``.

    Examples
    --------
    >>> area = make_synthetic_area((60, 60), 10.0, seed=3, n_failures=2)
    >>> mask = truth_run(area, effects=["landcover_roughness:factor=2"])
    >>> mask.shape, bool(mask.sum() > 10)
    ((60, 60), True)
    """
    from .component import DepthIntegratedParticleMethod
    from .effects.registry import make_effect
    from .seeding import seed_from_polygons

    grid, failures = _grid_and_failures(area, failures)
    effects = [make_effect(e) for e in effects]
    origin = (float(grid.x_of_node[0]), float(grid.y_of_node[0]))
    x, y, volume, h0, source = seed_from_polygons(
        list(failures.geometry),
        failures["depth_m"].to_numpy(float),
        spacing,
        origin=origin,
    )
    model = DepthIntegratedParticleMethod(
        grid,
        manning_n=manning_n,
        critical_angle_deg=critical_angle_deg,
        spacing=spacing,
        particles={"x": x, "y": y, "volume": volume, "h0": h0, "source": source},
        effects=effects,
        max_time=max_time,
        **component_args,
    )
    model.run_until_rest()
    shape = (grid.number_of_node_rows, grid.number_of_node_columns)
    mask = grid.at_node["landslide__affected"].reshape(shape) > 0
    return (mask, model) if return_model else mask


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
    """Polygons of a node-order mask, in map coordinates (rasterio.features.shapes).

    Parameters
    ----------
    mask : ndarray of bool, (nrows, ncols)
        Node order.
    terrain : Terrain or RasterGeo
        Supplies the transform (``.transform``).
    simplify : float
        Douglas-Peucker tolerance in cells (a drawn line, not a staircase); 0
        keeps the cell edges.

    Returns
    -------
    list of shapely.Polygon

    Examples
    --------
    >>> import numpy as np
    >>> t = make_terrain((30, 30), 10.0, seed=1)
    >>> m = np.zeros((30, 30), bool); m[2:5, 3:7] = True
    >>> [round(p.area) for p in mask_to_polygons(m, t, simplify=0)]
    [1200]
    """
    import rasterio.features
    import shapely
    from shapely.geometry import shape as to_shape

    band = np.flipud(np.asarray(mask, dtype=np.uint8))
    dx = abs(terrain.transform.a)
    polys = []
    for geom, value in rasterio.features.shapes(
        band, mask=band.astype(bool), transform=terrain.transform, connectivity=4
    ):
        if value != 1:
            continue
        poly = to_shape(geom)
        if simplify > 0:
            poly = poly.simplify(simplify * dx, preserve_topology=True)
        poly = shapely.make_valid(poly)
        polys.extend(
            g for g in getattr(poly, "geoms", [poly]) if g.geom_type == "Polygon"
        )
    return polys


def _toml_string(text):
    return json.dumps(str(text), ensure_ascii=False)


def _area_toml(name, description, covariates):
    lines = [
        f"name = {_toml_string(name)}",
        f"description = {_toml_string(description)}",
        "",
        "[inputs]",
        'dem = "dem.tif"',
        'failures = "failures.gpkg"',
        'observed = "observed.gpkg"',
        "covariates = { "
        + ", ".join(f'{c} = "covariates/{c}.tif"' for c in covariates)
        + " }",
        "",
    ]
    for cname in covariates:
        kind = COVARIATE_KINDS[cname]
        lines.append(f"[covariates.{cname}]")
        lines.append(f'kind = "{kind}"')
        if cname in COVARIATE_UNITS:
            lines.append(f"units = {_toml_string(COVARIATE_UNITS[cname])}")
        if cname == "landcover":
            labels = ", ".join(f'{k} = "{v[0]}"' for k, v in LANDCOVER_CLASSES.items())
            lines.append(f"classes = {{ {labels} }}")
        lines.append("")
    lines += ["[failures]", 'depth_attribute = "depth_m"', "default_depth_m = 2.0", ""]
    return "\n".join(lines)


_README = """# {name}: a SYNTHETIC study area

{intro}

{description}

## How it was made

```bash
{command}
```

{how}

Run the baseline model on it with `python pipelines/run_area.py {name}` (or the
folder's path).
"""


def _readme(
    name, *, place, description, command, terrain, failures, covariates, params
):
    def para(text):
        return textwrap.fill(" ".join(text.split()), width=79, break_on_hyphens=False)

    river = " and a river along it" if terrain.river.any() else ""
    intro = para(
        f"**This is not real data.** It is a procedural stand-in for the GSI 10 m "
        f"DEM and slope-failure map of {place}, which cannot be fetched on the "
        "machines this project is built on. Nothing in it says anything about "
        "the real place."
    )
    how = para(
        f"`landlab_dipm.synthetic.make_area` built the hills, the valley floor{river}, "
        f"{len(failures)} shallow slope failures and the covariates "
        f"({', '.join(covariates)}) from seed {terrain.seed}, on a "
        f"{terrain.shape[0]} x {terrain.shape[1]} grid of {terrain.dx:g} m cells in "
        f"{terrain.crs}. The *observed* affected area (`observed.gpkg`) comes from "
        f"a truth run of the DIPM (n = {params['manning_n']:g}, i_cr = "
        f"{params['critical_angle_deg']:g} deg, d0 = {params['spacing']:g} m) "
        "**with physics the baseline model lacks**, then degraded the way a "
        "mapper's outline is (smoothed, shifted by up to a cell, holes filled). "
        "Which physics that is, and with which parameters, is written only in "
        "`truth.json`, for tests and documentation: a diagnosis must find it from "
        "the data without reading that file."
    )
    return _README.format(
        name=name,
        intro=intro,
        description=para(description) if description else "",
        command=command,
        how=how,
    )


def _write_rasters(folder, terrain, covariates):
    from .io.writers import write_geotiff, write_qml

    geo = terrain.geo
    write_geotiff(
        folder / "dem.tif",
        terrain.elevation.ravel(),
        geo,
        dtype="float32",
        description="elevation (m), synthetic",
    )
    (folder / "covariates").mkdir()
    for cname, values in covariates.items():
        path = folder / "covariates" / f"{cname}.tif"
        if COVARIATE_KINDS[cname] == "categorical":
            colors = {k: v[1] for k, v in LANDCOVER_CLASSES.items()}
            write_geotiff(
                path,
                values.ravel(),
                geo,
                dtype="uint8",
                nodata=0,
                colormap=colors,
                description=cname,
            )
            write_qml(path.with_suffix(".qml"), LANDCOVER_CLASSES)
        else:
            write_geotiff(path, values.ravel(), geo, dtype="float32", description=cname)


def _observed_frame(polygons, crs):
    import geopandas as gpd

    return gpd.GeoDataFrame(
        {
            "id": list(range(1, len(polygons) + 1)),
            "type": ["affected area"] * len(polygons),
            "area_m2": [round(float(p.area), 1) for p in polygons],
        },
        geometry=list(polygons),
        crs=crs,
    )


def make_area(
    out_dir,
    *,
    name,
    shape,
    dx,
    seed,
    hidden_effects=(),
    n_failures=20,
    description="",
    kind="hills",
    river=None,
    manning_n=0.1,
    critical_angle_deg=6.0,
    spacing=5.0,
    xy_of_lower_left=(0.0, 0.0),
    crs=DEFAULT_CRS,
    command=None,
    place="a real area",
    score_baseline=True,
    covariate_options=None,
):
    """Write a whole synthetic study area folder (``docs/area_format.md``).

    ``area.toml``, ``dem.tif`` (float32), ``failures.gpkg``,
    ``observed.gpkg``, ``covariates/*.tif`` (land cover with its colour table
    and a QGIS style), a ``README.md`` saying plainly that the area is
    synthetic, and ``truth.json``: the hidden effects (as specs), the baseline
    parameters, the seed and a few scores. The folder is filled as a hidden
    sibling and swapped in at the end.

    Parameters
    ----------
    out_dir : path-like
        The area folder (replaced if it exists).
    name : str
        The area's short id.
    shape, dx, seed, kind, river, xy_of_lower_left, crs
        See :func:`make_terrain`.
    hidden_effects : sequence of Effect or str
        The physics of the truth run that the baseline lacks.
    n_failures : int
    description : str
        Free text for ``area.toml`` (it should say the area is synthetic; it
        must not name the hidden effect).
    manning_n, critical_angle_deg, spacing : float
        Baseline DIPM parameters of the truth run.
    command : str, optional
        The command that made the folder, for the README.
    place : str
        What the area stands in for, for the README.
    score_baseline : bool
        Also run the baseline (no hidden effect) and store its accuracy index
        against the observed area in ``truth.json``.
    covariate_options : dict, optional
        Keyword arguments of :func:`make_covariates` (e.g. ``wet_reach_m``),
        recorded in ``truth.json``.

    Returns
    -------
    pathlib.Path
        ``out_dir``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = make_area(pathlib.Path(tmp) / "demo", name="demo", shape=(60, 60),
    ...                     dx=10.0, seed=3, n_failures=2, score_baseline=False,
    ...                     hidden_effects=["water_uptake:rate=0.1"])
    ...     print(sorted(p.name for p in out.iterdir()))
    ...     print(read_truth(out)["hidden_effects"][0].split(":")[0])
    ['README.md', 'area.toml', 'covariates', 'dem.tif', 'failures.gpkg', \
'observed.gpkg', 'truth.json']
    water_uptake
    """
    from .effects.registry import effect_to_spec, make_effect
    from .io.vectors import rasterize_polygons
    from .io.writers import OutputFolder, write_geopackage
    from .scoring import confusion

    effects = [make_effect(e) for e in hidden_effects]
    specs = [effect_to_spec(e) for e in effects]
    area = make_synthetic_area(
        shape,
        dx,
        seed=seed,
        n_failures=n_failures,
        kind=kind,
        river=river,
        xy_of_lower_left=xy_of_lower_left,
        crs=crs,
        name=name,
        covariate_options=covariate_options,
    )
    terrain = area.terrain
    if len(area.failures) == 0:
        raise ValueError(f"area {name!r}: the terrain has no room for failures")
    params = {
        "manning_n": float(manning_n),
        "critical_angle_deg": float(critical_angle_deg),
        "spacing": float(spacing),
    }
    truth, model = truth_run(area, effects=effects, return_model=True, **params)
    observed = degrade_mask(truth, seed=seed)
    polygons = mask_to_polygons(observed, terrain)
    observed_frame = _observed_frame(polygons, terrain.crs)
    # What the loader will read: the polygons burnt back onto the cells.
    observed_cells = rasterize_polygons(observed_frame, terrain.geo) > 0
    truth_score = confusion(truth.ravel(), observed_cells.ravel())
    record = {
        "synthetic": True,
        "name": name,
        "hidden_effects": specs,
        "baseline_parameters": params,
        "seed": int(seed),
        "covariate_options": dict(covariate_options or {}),
        "kind": terrain.kind,
        "river": bool(terrain.river.any()),
        "shape": list(terrain.shape),
        "dx": terrain.dx,
        "crs": terrain.crs,
        "n_failures": int(len(area.failures)),
        "failure_volume_m3": round(
            float((area.failures.area * area.failures["depth_m"]).sum()), 1
        ),
        "truth_run": {
            "time_s": round(float(model.time), 2),
            "at_rest": bool(model.at_rest),
            "outflow_volume_m3": round(float(model.outflow_volume), 3),
            "affected_cells": int(truth.sum()),
        },
        "observed_cells": int(observed_cells.sum()),
        "accuracy_truth_vs_observed": round(truth_score.accuracy_index, 2),
    }
    if score_baseline:
        base = truth_run(area, **params)
        record["accuracy_baseline_vs_observed"] = round(
            confusion(base.ravel(), observed_cells.ravel()).accuracy_index, 2
        )
        record["baseline_affected_cells"] = int(base.sum())
    if command is None:
        command = f"make_area({str(out_dir)!r}, seed={seed}, ...)"
    readme = _readme(
        name,
        place=place,
        description=description,
        command=command,
        terrain=terrain,
        failures=area.failures,
        covariates=list(area.covariates),
        params=params,
    )
    with OutputFolder(out_dir, content="area") as work:
        _write_rasters(work, terrain, area.covariates)
        write_geopackage(work / "failures.gpkg", {"failures": area.failures})
        write_geopackage(work / "observed.gpkg", {"observed": observed_frame})
        (work / "area.toml").write_text(
            _area_toml(name, description, list(area.covariates)), encoding="utf-8"
        )
        (work / "README.md").write_text(readme, encoding="utf-8")
        (work / TRUTH_FILE).write_text(
            json.dumps(record, indent=2, allow_nan=False) + "\n", encoding="utf-8"
        )
    return Path(out_dir)


def read_truth(area_dir):
    """The hidden truth of a synthetic area (``truth.json``) as a dict.

    For tests and documentation only: a diagnosis must not read it.
    """
    path = Path(area_dir) / TRUTH_FILE
    if not path.is_file():
        raise ValueError(f"{path}: not found (not a synthetic area?)")
    return json.loads(path.read_text(encoding="utf-8"))
