"""The particle state: one structure of arrays owned by one object."""

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ParticleState"]

#: Per-particle arrays and their dtypes, in the order they are permuted.
_CORE = {
    "x": np.float64,  # position (m), in the grid's (map) coordinates
    "y": np.float64,
    "vx": np.float64,  # horizontal velocity (m/s)
    "vy": np.float64,
    "volume": np.float64,  # column volume V (m3)
    "h0": np.float64,  # initial column height h0 (m), used by eq. 3
    "h": np.float64,  # current column height (m)
    "manning_n": np.float64,  # Manning's n per particle (s m^-1/3)
    "tan_icr": np.float64,  # tan(i_cr) per particle
    "source": np.int64,  # failure (source) id, -1 if unknown
    "pid": np.int64,  # permanent particle id (index at creation)
    "node": np.int64,  # nearest grid node, -1 if outside
    "active": np.bool_,  # still in the flow (False once it left the grid)
}


@dataclass
class ParticleState:
    """Soil columns of the DIPM as a structure of arrays.

    Core arrays are listed in ``ParticleState.CORE``; effects may add their
    own named per-particle arrays with :meth:`add_array`, and they are then
    reordered together with the core ones.

    Examples
    --------
    >>> import numpy as np
    >>> p = ParticleState.create(np.array([0.0, 1.0]), np.zeros(2), np.ones(2),
    ...                          np.ones(2), manning_n=0.1, tan_icr=0.1)
    >>> p.size, float(p.total_volume())
    (2, 2.0)
    """

    arrays: dict = field(default_factory=dict)
    CORE = tuple(_CORE)

    @classmethod
    def create(cls, x, y, volume, h0, *, manning_n, tan_icr, source=None):
        """New state at rest from positions, volumes and initial heights."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        n = x.shape[0]
        arrays = {k: np.zeros(n, dtype=t) for k, t in _CORE.items()}
        arrays["x"][:] = x
        arrays["y"][:] = y
        arrays["volume"][:] = volume
        arrays["h0"][:] = h0
        arrays["h"][:] = h0
        arrays["manning_n"][:] = manning_n
        arrays["tan_icr"][:] = tan_icr
        arrays["source"][:] = -1 if source is None else source
        arrays["pid"][:] = np.arange(n)
        arrays["node"][:] = -1
        arrays["active"][:] = True
        return cls(arrays)

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def size(self):
        """Number of particles (active or not)."""
        return self.arrays["x"].shape[0]

    def add_array(self, name, value=0.0, dtype=np.float64):
        """Add (or return the existing) per-particle array ``name``."""
        if name not in self.arrays:
            self.arrays[name] = np.full(self.size, value, dtype=dtype)
        return self.arrays[name]

    def total_volume(self, active_only=True):
        """Sum of column volumes (m3)."""
        v = self.arrays["volume"]
        return v[self.arrays["active"]].sum() if active_only else v.sum()

    def permute(self, order):
        """Reorder every array (``order`` may drop particles); allocates."""
        for name, arr in self.arrays.items():
            self.arrays[name] = np.ascontiguousarray(arr[order])
        self.__dict__.pop("_spare", None)

    def reorder(self, order):
        """Reorder every array by the permutation ``order``, in place.

        Each array is gathered into a spare buffer that then takes its place,
        the array it replaces becoming the spare for the next array of the
        same dtype: one spare per dtype, so a reorder allocates nothing
        after the first call and costs one array of each dtype in memory.
        An array fetched before a reorder is a spare after it: fetch the
        arrays again (``particles.x``) after every reorder.
        """
        from .kernels.cell_list import gather

        spare = self.__dict__.setdefault("_spare", {})
        for name, arr in self.arrays.items():
            key = (arr.dtype.str, arr.shape)
            buf = spare.get(key)
            if buf is None:
                buf = np.empty_like(arr)
            gather(arr, order, out=buf)
            self.arrays[name] = buf
            spare[key] = arr

    def nbytes_per_particle(self):
        """State memory per particle (bytes)."""
        return sum(a.dtype.itemsize for a in self.arrays.values())
