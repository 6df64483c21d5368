"""How many threads the numba kernels use, for the length of a block."""

from contextlib import contextmanager

__all__ = ["numba_threads"]


@contextmanager
def numba_threads(threads):
    """Run the block with ``threads`` numba threads (``None``: leave as is).

    Capped at ``NUMBA_NUM_THREADS``; the previous count is restored after.

    Examples
    --------
    >>> import numba
    >>> before = numba.get_num_threads()
    >>> with numba_threads(1):
    ...     numba.get_num_threads()
    1
    >>> numba.get_num_threads() == before
    True
    """
    if threads is None:
        yield
        return
    import numba

    old = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(old)
