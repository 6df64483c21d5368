"""How a field mapper's outline departs from the flow: the suite's own noise.

Written apart from the package's mapper model
(:func:`landlab_dipm.synthetic.degrade_mask`, a close, open, blur and shift
of the whole mask): the mapper draws around each deposit (gaps of a cell
between tracks bridged), the outline wanders along its length (a smooth
random offset of the boundary, ``wander`` cells standard deviation), thin
tails are missed on some deposits and not others (one patch in two, drawn
per patch), and the map is misregistered by a whole number of cells.
"""

import numpy as np
from scipy import ndimage

__all__ = ["mapper_outline"]


def _smooth_noise(shape, length, rng):
    """A smooth random field of unit standard deviation, correlation
    ``length`` cells."""
    field = ndimage.gaussian_filter(rng.standard_normal(shape), length, mode="reflect")
    return field / (field.std() or 1.0)


def mapper_outline(mask, *, seed, wander=0.7, length=3.0, shift=1, min_cells=4):
    """The observed outline of a truth mask, as an independent mapper draws it.

    Parameters
    ----------
    mask : ndarray of bool, (nrows, ncols)
        Where the truth run's flow has been.
    seed : int
        The noise's seed (its own stream).
    wander : float
        Standard deviation of the boundary's offset (cells).
    length : float
        Correlation length of the offset along the boundary (cells).
    shift : int
        Misregistration: a whole-cell shift in a random direction (cells).
    min_cells : int
        Patches smaller than this are not mapped.

    Returns
    -------
    ndarray of bool

    Examples
    --------
    >>> m = np.zeros((40, 40), bool); m[10:30, 12:24] = True
    >>> out = mapper_outline(m, seed=1)
    >>> out.shape, bool(0.6 < out.sum() / m.sum() < 1.4)
    ((40, 40), True)
    """
    mask = np.asarray(mask, dtype=bool)
    if not mask.any():
        return mask.copy()
    rng = np.random.default_rng([int(seed), 4242])
    cross = ndimage.generate_binary_structure(2, 1)
    mask = ndimage.binary_closing(mask, structure=cross, border_value=0) | mask
    # signed distance to the outline (cells, positive inside)
    inside = ndimage.distance_transform_edt(mask)
    outside = ndimage.distance_transform_edt(~mask)
    signed = np.where(mask, inside - 0.5, 0.5 - outside)
    drawn = signed + wander * _smooth_noise(mask.shape, length, rng) > 0.0
    # thin tails (under 3 cells wide) missed on one patch in two
    labels, count = ndimage.label(drawn)
    opened = ndimage.binary_opening(drawn, structure=np.ones((3, 3), bool))
    miss = rng.random(count + 1) < 0.5
    miss[0] = False
    drawn = np.where(miss[labels], opened, drawn)
    drawn = ndimage.binary_fill_holes(drawn)
    labels, count = ndimage.label(drawn)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    drawn = (sizes[labels] >= min_cells) & (labels > 0)
    if shift:
        angle = rng.uniform(0, 2 * np.pi)
        dr, dc = int(round(shift * np.sin(angle))), int(round(shift * np.cos(angle)))
        drawn = ndimage.shift(drawn.astype(float), (dr, dc), order=0) > 0.5
    return drawn
