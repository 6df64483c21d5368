"""Outline operations on boolean raster masks: what a mapper's pen does.

A disk structuring element and the three edits a mapped outline differs by
from the flow that made it: drawn a cell inside, a cell outside, or with the
gaps between lobes bridged. :mod:`landlab_dipm.synthetic` degrades a truth
footprint with them; the diagnosis uses them as null maps (what an outline
alone, not the physics, can put into the errors).
"""

import numpy as np
from scipy import ndimage


def disk(radius):
    """Disk structuring element of ``radius`` cells.

    Examples
    --------
    >>> disk(1).astype(int)
    array([[0, 1, 0],
           [1, 1, 1],
           [0, 1, 0]])
    """
    r = int(radius)
    yy, xx = np.mgrid[-r : r + 1, -r : r + 1]
    return xx**2 + yy**2 <= radius**2 + 1e-9


def shrink(mask, cells=1):
    """The outline drawn ``cells`` inside (binary erosion by a disk).

    Examples
    --------
    >>> m = np.zeros((7, 7), bool); m[1:6, 1:6] = True
    >>> int(shrink(m).sum())
    9
    """
    return ndimage.binary_erosion(mask, structure=disk(cells))


def grow(mask, cells=1):
    """The outline drawn ``cells`` outside (binary dilation by a disk).

    Examples
    --------
    >>> m = np.zeros((7, 7), bool); m[3, 3] = True
    >>> int(grow(m).sum())
    5
    """
    return ndimage.binary_dilation(mask, structure=disk(cells))


def close_gaps(mask, cells=2):
    """Gaps of up to about ``cells`` between lobes bridged (binary closing).

    Examples
    --------
    >>> m = np.zeros((9, 12), bool); m[2:7, 1:5] = True; m[2:7, 7:11] = True
    >>> bool(close_gaps(m)[4, 5:7].all())
    True
    """
    return ndimage.binary_closing(mask, structure=disk(cells))
