r"""Covariates derived from the DEM alone: slope, curvature, drainage, wetness.

Every study area has a DEM, so these are available even where the user ships
no covariate. They are computed on a private copy of the grid (the area's grid
gets no new field) and returned at node, NaN where the elevation is NaN.

==================  =========================================================
name                definition
==================  =========================================================
``slope``           steepest slope (degrees) from central differences
``profile_curv``    curvature along the steepest descent (1/m); positive
                    where the slope flattens downhill (concave: flows slow
                    down), negative where it steepens (convex)
``plan_curv``       curvature across the slope (1/m); positive where contours
                    are concave (flow converges, hollows and channels)
``log_drainage``    :math:`\log_{10}` of the D8 drainage area (m2), from
                    Landlab's ``FlowAccumulator`` with depressions routed
                    through (``DepressionFinderAndRouter``)
``twi``             topographic wetness index :math:`\ln(a / \tan\beta)`, ``a``
                    the specific catchment area (drainage area per unit
                    contour width ``dx``) and :math:`\tan\beta` the slope
                    floored at 0.001
``channel_dist``    distance (m) to the nearest channel cell, channels being
                    the cells whose drainage area is at least
                    ``channel_area`` (default ``200 dx**2``)
==================  =========================================================
"""

import warnings

import numpy as np
from scipy import ndimage

__all__ = [
    "DERIVED_COVARIATES",
    "DERIVED_UNITS",
    "dem_covariates",
    "slope_deg",
    "curvatures",
]

#: Names and kinds of the DEM-derived covariates, in report order.
DERIVED_COVARIATES = {
    "slope": "continuous",
    "profile_curv": "continuous",
    "plan_curv": "continuous",
    "log_drainage": "continuous",
    "twi": "continuous",
    "channel_dist": "continuous",
}

#: Units of the DEM-derived covariates.
DERIVED_UNITS = {
    "slope": "deg",
    "profile_curv": "1/m",
    "plan_curv": "1/m",
    "log_drainage": "log10(m2)",
    "twi": "1",
    "channel_dist": "m",
}

_TAN_FLOOR = 1e-3


def _image(values, shape):
    return np.asarray(values, dtype=float).reshape(shape)


def _filled(z):
    """NaN cells filled by their nearest valid neighbour (for the stencils)."""
    bad = ~np.isfinite(z)
    if not bad.any():
        return z
    if bad.all():
        return np.zeros_like(z)
    idx = ndimage.distance_transform_edt(
        bad, return_distances=False, return_indices=True
    )
    return z[tuple(idx)]


def _derivatives(z, dx):
    """First and second partial derivatives on a 3x3 stencil (edges extrapolated
    linearly, exact on planes).

    Rows of ``z`` run south to north (Landlab order), so axis 0 is +y.
    """
    p = np.pad(_filled(z), 1, mode="reflect", reflect_type="odd")
    c = p[1:-1, 1:-1]
    n, s = p[2:, 1:-1], p[:-2, 1:-1]
    e, w = p[1:-1, 2:], p[1:-1, :-2]
    ne, nw, se, sw = p[2:, 2:], p[2:, :-2], p[:-2, 2:], p[:-2, :-2]
    zx = (e - w) / (2 * dx)
    zy = (n - s) / (2 * dx)
    zxx = (e - 2 * c + w) / dx**2
    zyy = (n - 2 * c + s) / dx**2
    zxy = (ne - nw - se + sw) / (4 * dx**2)
    return zx, zy, zxx, zyy, zxy


def slope_deg(elevation, shape, dx):
    """Steepest slope (degrees) at node from central differences.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.tile(np.arange(5.0) * -1.0, 4)  # falls 1 m per 10 m cell along x
    >>> s = slope_deg(z, (4, 5), 10.0)
    >>> round(float(s[7]), 3)
    5.711
    """
    z = _image(elevation, shape)
    zx, zy, *_ = _derivatives(z, float(dx))
    out = np.degrees(np.arctan(np.hypot(zx, zy)))
    out[~np.isfinite(z)] = np.nan
    return out.ravel()


def curvatures(elevation, shape, dx):
    """Profile and plan curvature (1/m) at node (see the module docstring).

    Returns
    -------
    profile, plan : ndarray
        NaN where the elevation is NaN; 0 on flat ground.

    Examples
    --------
    A valley (V along x, falling along y) has converging contours:

    >>> import numpy as np
    >>> y, x = np.mgrid[0:9, 0:9] * 10.0
    >>> z = 0.5 * np.abs(x - 40.0) + 0.1 * y + 0.002 * (x - 40.0) ** 2
    >>> prof, plan = curvatures(z.ravel(), (9, 9), 10.0)
    >>> bool(plan[4 * 9 + 4] > 0)
    True
    """
    z = _image(elevation, shape)
    zx, zy, zxx, zyy, zxy = _derivatives(z, float(dx))
    g2 = zx**2 + zy**2
    flat = g2 < 1e-12
    g2s = np.where(flat, 1.0, g2)
    # Second derivative along the gradient direction (profile) and across it
    # (plan), normalised by the gradient: the standard Zevenbergen-Thorne forms.
    along = (zxx * zx**2 + 2 * zxy * zx * zy + zyy * zy**2) / g2s
    across = (zxx * zy**2 - 2 * zxy * zx * zy + zyy * zx**2) / g2s
    profile = np.where(flat, 0.0, along / (1.0 + g2) ** 1.5)
    plan = np.where(flat, 0.0, across / np.sqrt(g2s))
    bad = ~np.isfinite(z)
    profile[bad] = np.nan
    plan[bad] = np.nan
    return profile.ravel(), plan.ravel()


def drainage_area(elevation, shape, dx):
    """D8 drainage area (m2) with depressions routed through, at node.

    Uses Landlab's ``FlowAccumulator`` on a private grid; NaN elevation nodes
    are closed and get NaN.
    """
    from landlab import RasterModelGrid
    from landlab.components import FlowAccumulator

    z = np.asarray(elevation, dtype=float)
    grid = RasterModelGrid(tuple(shape), xy_spacing=float(dx))
    bad = ~np.isfinite(z)
    zz = np.where(bad, np.nanmax(z) if (~bad).any() else 0.0, z)
    grid.add_field("topographic__elevation", zz.copy(), at="node")
    grid.status_at_node[bad] = grid.BC_NODE_IS_CLOSED
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fa = FlowAccumulator(
            grid,
            flow_director="D8",
            depression_finder="DepressionFinderAndRouter",
        )
        fa.run_one_step()
    area = np.asarray(grid.at_node["drainage_area"], dtype=float).copy()
    # Landlab gives boundary nodes an area of 0; every node drains at least itself.
    area = np.maximum(area, float(dx) ** 2)
    area[bad] = np.nan
    return area


def dem_covariates(elevation, shape, dx, *, channel_area=None):
    """Every DEM-derived covariate of :data:`DERIVED_COVARIATES`, at node.

    Parameters
    ----------
    elevation : ndarray
        ``topographic__elevation`` at node (NaN: no data).
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Cell size (m).
    channel_area : float, optional
        Drainage area (m2) from which a cell is a channel; default
        ``200 dx**2``.

    Returns
    -------
    dict of str to ndarray
        float64 at node.

    Examples
    --------
    >>> import numpy as np
    >>> y, x = np.mgrid[0:20, 0:20] * 10.0
    >>> z = (0.3 * np.abs(x - 100.0) + 0.2 * y).ravel()
    >>> cov = dem_covariates(z, (20, 20), 10.0, channel_area=1000.0)
    >>> sorted(cov) == sorted(DERIVED_COVARIATES)
    True
    >>> i = 10 * 20 + 10  # on the valley axis
    >>> bool(cov["channel_dist"][i] == 0.0), bool(cov["twi"][i] > cov["twi"][i - 5])
    (True, True)
    """
    shape = (int(shape[0]), int(shape[1]))
    dx = float(dx)
    z = np.asarray(elevation, dtype=float)
    bad = ~np.isfinite(z)
    slope = slope_deg(z, shape, dx)
    profile, plan = curvatures(z, shape, dx)
    area = drainage_area(z, shape, dx)
    tan_b = np.maximum(np.tan(np.radians(np.nan_to_num(slope))), _TAN_FLOOR)
    twi = np.log(area / dx / tan_b)
    threshold = 200.0 * dx * dx if channel_area is None else float(channel_area)
    channel = (area >= threshold) & ~bad
    if channel.any():
        dist = ndimage.distance_transform_edt(~channel.reshape(shape)).ravel() * dx
    else:
        dist = np.full(z.shape, float(np.hypot(*shape) * dx))
    out = {
        "slope": slope,
        "profile_curv": profile,
        "plan_curv": plan,
        "log_drainage": np.log10(area),
        "twi": twi,
        "channel_dist": dist.astype(float),
    }
    for values in out.values():
        values[bad] = np.nan
    return out
