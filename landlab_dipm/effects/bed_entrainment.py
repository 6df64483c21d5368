r"""Bed entrainment: fast columns scour erodible soil and grow.

A column moving faster than ``min_speed`` over erodible ground takes up soil at

.. math:: \frac{dV}{dt} = E \, \lVert v \rVert \, A_p, \qquad A_p = V / h,

``A_p`` being the column's footprint (its volume over its height ``h``, the
kernel's column height) and ``E`` the entrainment coefficient: the depth
scoured per metre travelled (m/m, dimensionless; ``1e-3`` to ``1e-2`` scours
0.1 to 1 m over 100 m of path). Nothing is entrained where the soil is gone.

The erodible soil is a grid field, ``landslide__erodible_depth`` (m), filled
from the covariate (default ``covariate__soil_depth``) at setup and depleted
in place. Mass is exchanged exactly: in each step the volume the columns over
node ``k`` ask for, ``sum_i E |v_i| A_i dt``, is scaled down where it exceeds
the soil there, ``d_k dx**2``, and what the columns gain is what the node loses,

.. math:: \sum_i \Delta V_i = dx^2 \sum_k \Delta d_k ,

so particle volume plus erodible volume on the grid stays constant to
round-off. A growing column keeps its reference packing: its initial height
``h0`` (which scales the pair interaction, eq. 3) grows in proportion to its
volume. The topography itself is not changed during the run;
``entrained_thickness(grid)`` gives the scour per node.
"""

import numpy as np

from .base import Effect
from .landcover_roughness import covariate_field

__all__ = ["BedEntrainment", "ERODIBLE_FIELD"]

#: Grid field of the erodible soil depth the effect depletes (m).
ERODIBLE_FIELD = "landslide__erodible_depth"


class BedEntrainment(Effect):
    """Volume growth with speed over erodible soil (see the module docstring).

    Parameters
    ----------
    covariate : str
        Covariate giving the erodible depth (m), node field
        ``covariate__<name>``; NaN counts as 0.
    E : float
        Entrainment coefficient (m scoured per m travelled).
    min_speed : float
        Columns slower than this (m/s) do not entrain.
    reset : bool
        Refill ``landslide__erodible_depth`` from the covariate at setup
        (default); with False an existing field is used as it is (e.g. left
        over by an earlier run on the same grid).

    Attributes
    ----------
    entrained_volume : float
        Volume taken up since setup (m3).

    Examples
    --------
    One column of 10 m3 over a 10 m cell with 0.5 m of soil, moving at 2 m/s:

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_dipm.particles import ParticleState
    >>> grid = RasterModelGrid((3, 3), xy_spacing=10.0)
    >>> _ = grid.add_field("covariate__soil_depth", np.full(9, 0.5))
    >>> p = ParticleState.create(np.zeros(1), np.zeros(1), np.array([10.0]),
    ...                          np.ones(1), manning_n=0.1, tan_icr=0.1)
    >>> p.vx[:] = 2.0
    >>> p.node[:] = 0
    >>> effect = BedEntrainment(E=0.01)
    >>> effect.setup(grid, p)
    >>> effect.update(grid, p, 1.0)  # dV = 0.01 * 2 * (10 / 1) * 1
    >>> round(float(p.volume[0]), 6), round(float(effect.entrained_volume), 6)
    (10.2, 0.2)
    >>> depth = grid.at_node["landslide__erodible_depth"]
    >>> round(float(depth[0]), 6)  # 0.5 - 0.2 / 100
    0.498
    """

    name = "bed_entrainment"
    #: Only columns faster than min_speed entrain.
    changes_at_rest = ()
    param_bounds = {"E": (0.0, 0.1), "min_speed": (0.0, 100.0)}
    strength = "E"
    levels = (0.003, 0.006, 0.012, 0.025, 0.05)
    lengthens = 1
    covariate_kinds = ("continuous",)

    @classmethod
    def candidate_forms(cls, evidence):
        """The covariate as the erodible depth (m): one that is a length, or
        declares no units, and is nowhere negative."""
        if not (evidence.is_length() and evidence.minimum() >= 0):
            return []
        return [
            {
                "fixed": {"covariate": evidence.name},
                "why": "the covariate as erodible depth (m)",
            }
        ]

    @classmethod
    def default_params(cls):
        """``covariate="soil_depth"``, ``E=0.005``, ``min_speed=0.5``,
        ``reset=True``."""
        return {"covariate": "soil_depth", "E": 0.005, "min_speed": 0.5, "reset": True}

    def __init__(self, **params):
        super().__init__(**params)
        p = self.params
        self.requires = (covariate_field(p["covariate"]),)
        p["E"] = float(p["E"])
        p["min_speed"] = float(p["min_speed"])
        if not isinstance(p["reset"], (bool, np.bool_)):
            raise ValueError(
                f"effect {self.name!r}: reset must be true or false, got {p['reset']!r}"
            )
        p["reset"] = bool(p["reset"])
        self.entrained_volume = 0.0
        self._initial = None

    def setup(self, grid, particles):
        """Create (or refill) ``landslide__erodible_depth`` from the covariate."""
        soil = np.asarray(grid.at_node[self.requires[0]], dtype=float)
        soil = np.where(np.isfinite(soil), np.maximum(soil, 0.0), 0.0)
        if ERODIBLE_FIELD not in grid.at_node:
            grid.add_field(ERODIBLE_FIELD, soil, at="node", units="m")
        elif self.params["reset"]:
            grid.at_node[ERODIBLE_FIELD][:] = soil
        else:
            depth = grid.at_node[ERODIBLE_FIELD]
            depth[~(depth > 0.0)] = 0.0  # NaN and negative: nothing to erode
        self._initial = grid.at_node[ERODIBLE_FIELD].copy()
        self.entrained_volume = 0.0

    def entrained_thickness(self, grid):
        """Soil scoured at each node since setup (m)."""
        return self._initial - grid.at_node[ERODIBLE_FIELD]

    def update(self, grid, particles, dt):
        """Move soil from the grid into the columns over it for ``dt`` seconds."""
        node = particles.node
        speed = np.hypot(particles.vx, particles.vy)
        moving = np.flatnonzero(
            particles.active & (node >= 0) & (speed > self.params["min_speed"])
        )
        if moving.size == 0 or self.params["E"] == 0.0:
            return
        k = node[moving]
        vol = particles.volume[moving]
        h = particles.h[moving]
        footprint = vol / np.where(h > 0.0, h, particles.h0[moving])
        demand = self.params["E"] * speed[moving] * footprint * dt
        depth = grid.at_node[ERODIBLE_FIELD]
        cell_area = float(grid.dx) ** 2
        n_nodes = depth.shape[0]
        asked = np.bincount(k, weights=demand, minlength=n_nodes)
        available = depth * cell_area
        scale = np.ones(n_nodes)
        short = asked > available
        scale[short] = available[short] / asked[short]
        take = demand * scale[k]
        taken = np.bincount(k, weights=take, minlength=n_nodes)
        depth[:] = np.maximum(depth - taken / cell_area, 0.0)
        grow = (vol + take) / vol
        particles.volume[moving] = vol + take
        particles.h0[moving] *= grow
        self.entrained_volume += float(take.sum())
