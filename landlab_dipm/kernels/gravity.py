"""Gravity along the bed and the bed's metric (the driving term of eq. 1).

The columns move on the bed surface ``z(x, y)``. With the bed gradient
``G = grad z`` and the inclination ``theta`` (``tan(theta) = |G|``), the
component of gravity in the bed's tangent plane has magnitude ``g sin(theta)``
down the steepest descent; its horizontal part is

.. math:: a_g = -g \\frac{\\nabla z}{1 + |\\nabla z|^2}
          \\qquad (|a_g| = g \\sin\\theta \\cos\\theta),

and a horizontal force ``F`` per unit mass (the pair interaction) acts on a
column held to the bed through the inverse metric

.. math:: M^{-1} F = F - \\frac{G \\, (G \\cdot F)}{1 + |G|^2}.

A horizontal velocity ``u`` has the along-bed speed
``S = sqrt(|u|^2 + (u . G)^2)``; with the unit heading ``e`` of the velocity
the horizontal speed is ``S / sqrt(1 + (e . G)^2)``. :mod:`.motion` combines
them into the along-bed formulation (docs/theory.md, "Formulation").

``cos(theta) = 1 / sqrt(1 + |G|^2)`` is returned for the normal load of the
yield stress (:mod:`~landlab_dipm.kernels.bed_friction`). The gradient at a
particle is the bilinear interpolation of the node gradient (see
:func:`node_gradient`), exact on planes.
"""

import math

import numpy as np
from numba import njit

from ._config import FASTMATH

__all__ = ["bed_gravity", "node_gradient"]


@njit(cache=True, fastmath=FASTMATH, inline="always")
def bed_gravity(gx, gy, gravity):
    """``(ax, ay, cos_theta)``: horizontal part of the along-bed gravity.

    ``a = -g G / (1 + |G|^2)`` for the bed gradient ``G = (gx, gy)``.
    """
    inv = 1.0 / (1.0 + gx * gx + gy * gy)
    return -gravity * gx * inv, -gravity * gy * inv, math.sqrt(inv)


def node_gradient(z, shape, dx):
    """Gradient of a node field: central differences, one-sided where needed.

    Where a neighbour has no elevation (NaN) or lies off the grid, the
    one-sided difference to the other neighbour is used (zero where there is
    none along an axis), so no-data spreads no further than itself: the
    gradient is NaN exactly at the NaN nodes.

    Parameters
    ----------
    z : ndarray of float
        Elevation at node, Landlab order (row 0 at the bottom).
    shape : tuple of int
        ``(nrows, ncols)``.
    dx : float
        Node spacing (m).

    Returns
    -------
    gx, gy : ndarray of float
        ``dz/dx`` and ``dz/dy`` at node.

    Examples
    --------
    >>> import numpy as np
    >>> x, y = np.meshgrid(np.arange(4.0), np.arange(3.0))
    >>> gx, gy = node_gradient((2 * x - y).ravel(), (3, 4), 1.0)
    >>> float(gx.mean()), float(gy.mean())
    (2.0, -1.0)
    >>> z = (2 * x).ravel(); z[1] = np.nan
    >>> gx, _ = node_gradient(z, (3, 4), 1.0)
    >>> gx.reshape(3, 4)[0].tolist()
    [0.0, nan, 2.0, 2.0]
    """
    zz = np.asarray(z, dtype=float).reshape(shape)
    return (
        _axis_gradient(zz, dx, axis=1).ravel(),
        _axis_gradient(zz, dx, axis=0).ravel(),
    )


def _axis_gradient(zz, dx, *, axis):
    """``dz/d(axis)``: central where both neighbours exist, else one-sided."""
    z = np.moveaxis(zz, axis, 0)
    fwd = np.full_like(z, np.nan)  # z[i+1] - z[i]
    bwd = np.full_like(z, np.nan)  # z[i] - z[i-1]
    if z.shape[0] > 1:
        fwd[:-1] = (z[1:] - z[:-1]) / dx
        bwd[1:] = fwd[:-1]
    both = np.isfinite(fwd) & np.isfinite(bwd)
    out = np.where(both, 0.5 * (fwd + bwd), np.where(np.isfinite(fwd), fwd, bwd))
    out[np.isnan(out) & np.isfinite(z)] = 0.0
    return np.moveaxis(out, 0, axis)
