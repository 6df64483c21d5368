"""Step 1 of a synthetic area: the DEM (:func:`make_terrain`) and :class:`Terrain`.

The terrain is built without a landscape model: a large-scale random field
sets the valley floor, which rises towards the hills in footslope aprons a
little gentler than ``i_cr`` (5.5 degrees, flat 200 m out); tributary valleys
(8 degree thalwegs) are flow lines of the distance to the floor, perturbed by
noise, from valley heads 140 m apart; elevation rises from floor and valley
lines at 26-44 degrees (a min-plus propagation on the 8-neighbour grid), is
capped smoothly at the hill tops, smoothed over about 12 m, and its
single-cell sinks are filled. The result drains: a runout comes to rest where
the ground eases below ``i_cr``, on the aprons and the floor.
"""

import math
from dataclasses import dataclass

import numpy as np
from affine import Affine
from scipy import ndimage

from ..gradient import image_gradient, slope_deg
from .common import DEFAULT_CRS, _rng, smooth_random_field

__all__ = ["Terrain", "make_terrain"]

#: Footslope aprons at the edge of the valley floor: slope (deg), width and
#: the width over which they ease to flat (m).
_APRON = (5.5, 200.0, 60.0)

_NEIGHBOURS = tuple((a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if a or b)


def _neighbour(a, dr, dc, fill):
    """``a[r + dr, c + dc]`` for every cell, ``fill`` beyond the edge."""
    ny, nx = a.shape
    p = np.pad(a, 1, constant_values=fill)
    return p[1 + dr : 1 + dr + ny, 1 + dc : 1 + dc + nx]


def _propagate(z, rise):
    """Min-plus propagation: ``z = min(z, z_neighbour + rise * distance)``.

    Its fixed point is a shortest path on the 8-neighbour grid (edge weight:
    the mean ``rise`` of the two cells times the step length) from a virtual
    source joined to every finite cell of ``z`` by an edge of weight ``z``:
    :func:`scipy.sparse.csgraph.dijkstra`. The path sums are the ones the
    sweep ``z_neighbour + rise * step`` adds, in the same order, so the result
    is the sweep's to the bit (the shipped samples are unchanged). Dijkstra
    takes no negative weight: ``z`` is shifted to start at 1 when it does not
    (then equal to the sweep within rounding).

    Examples
    --------
    >>> z = np.full((1, 4), np.inf); z[0, 0] = 10.0
    >>> _propagate(z, np.ones((1, 4))).tolist()
    [[10.0, 11.0, 12.0, 13.0]]
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    ny, nx = z.shape
    n = ny * nx
    node = np.arange(n, dtype=float).reshape(ny, nx)
    rows, cols, weights = [], [], []
    for dr, dc in _NEIGHBOURS:
        step = math.hypot(dr, dc)
        r = 0.5 * (rise + _neighbour(rise, dr, dc, 0.0))
        other = _neighbour(node, dr, dc, -1.0)
        ok = other >= 0
        rows.append(other[ok].astype(np.int64))
        cols.append(node[ok].astype(np.int64))
        weights.append((r * step)[ok])
    start = z.ravel()
    sources = np.flatnonzero(np.isfinite(start))
    shift = 0.0 if start[sources].min() > 0 else 1.0 - start[sources].min()
    rows.append(np.full(sources.size, n))
    cols.append(sources)
    weights.append(start[sources] + shift)
    graph = coo_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
        shape=(n + 1, n + 1),
    ).tocsr()
    dist = dijkstra(graph, directed=True, indices=n)[:n]
    return (dist - shift if shift else dist).reshape(ny, nx)


def _fill_sinks(z, fixed, max_iter=200):
    """Raise single-cell sinks (outside ``fixed``) just above their lowest neighbour.

    Not Landlab's ``SinkFillerBarnes``: that fills whole depressions (priority
    flood) to their spill height, this only lifts a cell lower than all its
    eight neighbours by 1 mm above the lowest, a few passes; the two agree on
    no terrain with a depression of more than one cell.
    """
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
        from ..io.raster import RasterGeo

        return RasterGeo(self.crs, self.transform, self.shape, self.dx)

    def slope_deg(self):
        """Slope (degrees) from central differences."""
        return slope_deg(self.elevation, self.dx)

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
    gy, gx = image_gradient(potential, dx)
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
    >>> import numpy as np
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
