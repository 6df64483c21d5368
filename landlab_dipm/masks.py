"""A run's footprint as small text: the cells it reached and deposited on.

Probability maps (:mod:`landlab_dipm.probability`) count, cell by cell, how
many runs of a set reached it. A run on a cluster worker returns its scores
as plain JSON to the process that caches it (:mod:`landlab_dipm.study_cache`),
so its masks travel and are stored the same way: bits packed
(:func:`numpy.packbits`), zlib-compressed and base64-encoded: about 200
bytes per mask on the 122 x 80 cells of Mt. St. Helens.

Masks are node arrays in Landlab order (row 0 at the bottom).
"""

import base64
import zlib

import numpy as np

__all__ = ["DEPOSIT_MIN_M", "MASK_NAMES", "pack_mask", "run_masks", "unpack_mask"]

#: A cell counts as a deposit cell when the mass at rest on it is at least
#: this thick (m): 1 cm, below which the spread of a column's volume over
#: the four nodes around it leaves only traces.
DEPOSIT_MIN_M = 0.01

#: The masks of :func:`run_masks`.
MASK_NAMES = ("reached", "deposit")


def pack_mask(mask):
    """A boolean array as ASCII text (packed bits, zlib, base64).

    Examples
    --------
    >>> import numpy as np
    >>> text = pack_mask(np.array([True, False, True]))
    >>> unpack_mask(text, 3).tolist()
    [True, False, True]
    """
    bits = np.packbits(np.asarray(mask, dtype=bool).ravel())
    return base64.b64encode(zlib.compress(bits.tobytes(), 9)).decode("ascii")


def unpack_mask(text, size):
    """The boolean array of ``size`` values that :func:`pack_mask` packed.

    Raises
    ------
    ValueError
        ``text`` is not a packed mask of ``size`` values.

    Examples
    --------
    >>> unpack_mask(pack_mask([1, 1, 0, 0, 1]), 9)
    Traceback (most recent call last):
    ...
    ValueError: a packed mask of 8 bits cannot hold 9 values
    """
    try:
        raw = zlib.decompress(base64.b64decode(text.encode("ascii"), validate=True))
    except (ValueError, zlib.error, AttributeError) as exc:
        raise ValueError(f"not a packed mask: {exc}") from None
    bits = np.unpackbits(np.frombuffer(raw, dtype=np.uint8))
    if not size <= bits.size < size + 8:
        raise ValueError(f"a packed mask of {bits.size} bits cannot hold {size} values")
    return bits[:size].astype(bool)


def run_masks(area, dipm):
    """The packed masks of a finished run on a loaded area.

    ``reached``: the simulated affected area (cells the flow reached, and
    the source cells), as scored; ``deposit``: cells with at least
    :data:`DEPOSIT_MIN_M` of deposit. Both on cells with an elevation only.

    Returns
    -------
    dict
        ``{"nodes": int, "reached": str, "deposit": str}``.
    """
    from .workflow import simulated_affected

    at = dipm.grid.at_node
    valid = np.isfinite(at["topographic__elevation"])
    reached = simulated_affected(area, dipm) & valid
    deposit = (at["landslide__deposit_thickness"] >= DEPOSIT_MIN_M) & valid
    return {
        "nodes": int(valid.size),
        "reached": pack_mask(reached),
        "deposit": pack_mask(deposit),
    }
