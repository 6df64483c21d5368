"""Gradient and slope of a 2-D elevation image (outside the kernels).

One finite-difference rule for the non-kernel code (synthetic terrain,
hillshade): central differences ``(z[i+1] - z[i-1]) / (2 dx)`` where both
neighbours have data, one-sided ``(z[i+1] - z[i]) / dx`` (or backwards) next
to the border or to no data (NaN), 0 where a cell has neither neighbour. On
an image without NaN this is :func:`numpy.gradient` to the bit.

The flow's bed gradient (:func:`landlab_dipm.kernels.gravity.node_gradient`)
follows the same rule but averages the two one-sided differences, which
differs in the last bit; it is the physics' and stays with the kernels.
``landlab_dipm.diagnostics.terrain`` keeps its 3 x 3 stencil, which gives the
curvatures too, from the same padded image.
"""

import numpy as np

__all__ = ["axis_gradient", "image_gradient", "slope_deg"]


def axis_gradient(z, dx, axis):
    """``dz/d(axis)`` of a 2-D image, NaN-aware (see the module docstring).

    A NaN cell gets the difference of its neighbours: mask it afterwards.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.array([[0.0, 1.0, np.nan, 4.0, 6.0]])
    >>> axis_gradient(z, 1.0, axis=1).tolist()
    [[1.0, 1.0, 1.5, 2.0, 2.0]]
    """
    pad = [(0, 0), (0, 0)]
    pad[axis] = (1, 1)
    zp = np.pad(z, pad, constant_values=np.nan)
    n = z.shape[axis]
    lo, mid, hi = (zp.take(np.arange(i, i + n), axis=axis) for i in range(3))
    central = (hi - lo) / (2.0 * dx)
    forward = (hi - mid) / dx
    backward = (mid - lo) / dx
    one_sided = np.where(np.isfinite(forward), forward, backward)
    grad = np.where(np.isfinite(central), central, one_sided)
    return np.where(np.isfinite(grad), grad, 0.0)


def image_gradient(z, dx):
    """``(dz/drow, dz/dcol)`` of a 2-D image, as :func:`numpy.gradient` orders them.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.add.outer(np.arange(3.0), 2.0 * np.arange(4.0))
    >>> gy, gx = image_gradient(z, 10.0)
    >>> round(float(gy.mean()), 6), round(float(gx.mean()), 6)
    (0.1, 0.2)
    >>> all(np.array_equal(a, b) for a, b in zip((gy, gx), np.gradient(z, 10.0)))
    True
    """
    z = np.asarray(z, dtype=float)
    return axis_gradient(z, dx, axis=0), axis_gradient(z, dx, axis=1)


def slope_deg(z, dx):
    """Steepest slope (degrees) of a 2-D image from :func:`image_gradient`.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.tile(np.arange(5.0) * 10.0, (3, 1))  # rises one cell per cell
    >>> round(float(slope_deg(z, 10.0)[1, 2]), 6)
    45.0
    """
    gy, gx = image_gradient(z, dx)
    return np.degrees(np.arctan(np.hypot(gx, gy)))
