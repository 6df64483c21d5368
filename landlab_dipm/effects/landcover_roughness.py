r"""Manning's n by land-cover class (vegetation makes the bed rougher).

Each column takes the class ``c`` of the covariate at its nearest node and

.. math::

    n_i = \begin{cases}
        n_c & c \in \texttt{n\_by\_class} \\
        f \, n_{base,i} & c \in \texttt{classes} \\
        n_{base,i} & \text{otherwise}
    \end{cases}

where ``n_base`` is the column's own ``n`` when the run starts (the
component's ``manning_n``, kept in the per-particle array ``n_base``) and
``f`` is ``factor``. The single scalar ``factor`` is the calibratable form
("forest is ``factor`` times rougher"); ``n_by_class`` sets absolute values
per class for users who know them. Nodes without data (NaN) and columns off the
grid keep ``n_base``.

The module also holds the small helpers the covariate-bound built-in effects
share (:func:`covariate_field`, :func:`class_codes`, :func:`at_particles`).
"""

import math

import numpy as np

from .base import Effect

__all__ = ["LandcoverRoughness", "covariate_field", "class_codes", "at_particles"]


def covariate_field(name):
    """Node field name of covariate ``name``: ``covariate__<name>``.

    Examples
    --------
    >>> covariate_field("landcover")
    'covariate__landcover'
    """
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"covariate must be a non-empty name, got {name!r}")
    return f"covariate__{name}"


def class_codes(value, what):
    """Class codes as a sorted tuple of ints (from an int, a sequence or ``None``).

    Examples
    --------
    >>> class_codes([2, 1.0], "classes"), class_codes(4, "wet_classes")
    ((1, 2), (4,))
    """
    if value is None:
        return ()
    items = [value] if np.ndim(value) == 0 else list(value)
    codes = []
    for item in items:
        try:
            code = float(item)
        except (TypeError, ValueError):
            code = math.nan
        if not (math.isfinite(code) and code == round(code)):
            raise ValueError(f"{what}: class codes must be integers, got {item!r}")
        codes.append(int(code))
    return tuple(sorted(set(codes)))


def node_classes(values):
    """Categorical covariate values as int codes; NaN becomes -1."""
    values = np.asarray(values, dtype=float)
    codes = np.full(values.shape, -1, dtype=np.int64)
    ok = np.isfinite(values)
    codes[ok] = np.rint(values[ok]).astype(np.int64)
    return codes


def at_particles(values_at_node, node, fill):
    """``values_at_node[node]``, ``fill`` where ``node`` is -1 (off the grid).

    Examples
    --------
    >>> import numpy as np
    >>> at_particles(np.array([5.0, 6.0]), np.array([1, -1, 0]), 0.0).tolist()
    [6.0, 0.0, 5.0]
    """
    node = np.asarray(node)
    out = np.asarray(values_at_node)[np.maximum(node, 0)]
    out[node < 0] = fill
    return out


class LandcoverRoughness(Effect):
    """Manning's n per land-cover class (see the module docstring).

    Parameters
    ----------
    covariate : str
        Categorical covariate, read from the node field ``covariate__<name>``.
    classes : int or sequence of int
        Classes whose columns get ``factor * n_base`` (default 1, forest).
    factor : float
        Multiplier of ``n`` on ``classes``; the calibratable parameter.
    n_by_class : dict of int to float, optional
        Absolute ``n`` per class (s m^-1/3); takes precedence over ``factor``.

    Examples
    --------
    Columns over forest (class 1) get twice the baseline n, over fields
    (class 3) a fixed 0.05:

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> from landlab_dipm.particles import ParticleState
    >>> grid = RasterModelGrid((3, 3), xy_spacing=10.0)
    >>> _ = grid.add_field("covariate__landcover", np.repeat([1.0, 2.0, 3.0], 3))
    >>> p = ParticleState.create(np.zeros(3), np.zeros(3), np.ones(3), np.ones(3),
    ...                          manning_n=0.1, tan_icr=0.1)
    >>> effect = LandcoverRoughness(factor=2.0, n_by_class={3: 0.05})
    >>> effect.requires
    ('covariate__landcover',)
    >>> effect.setup(grid, p)
    >>> p.node[:] = [0, 3, 6]  # one column per row
    >>> effect.update(grid, p, 0.1)
    >>> [round(float(v), 3) for v in p.manning_n]
    [0.2, 0.1, 0.05]
    """

    name = "landcover_roughness"
    #: n matters only to a moving column (friction stops one at rest first).
    keeps_rest = True
    param_bounds = {"factor": (0.05, 20.0)}
    strength = "factor"
    #: Levels of the *rougher* candidate (shortens the runout).
    levels = (1.5, 2.0, 3.0, 4.5, 7.0)
    #: Levels of the *smoother* candidate (lengthens it).
    smoother_levels = (0.67, 0.5, 0.33, 0.22, 0.15)
    lengthens = -1
    covariate_kinds = ("categorical",)

    @classmethod
    def candidate_forms(cls, evidence):
        """Rougher on the class whose paths go with running too far, smoother
        on the one whose paths go with running too short."""
        rough, smooth = evidence.extreme_classes()
        if rough is None:
            return []
        name = evidence.name
        return [
            {
                "fixed": {"covariate": name, "classes": (rough,)},
                "why": "paths over it go with running too far",
            },
            {
                "fixed": {"covariate": name, "classes": (smooth,)},
                "why": "paths over it go with running too short",
                "levels": cls.smoother_levels,
                "lengthens": 1,
            },
        ]

    @classmethod
    def default_params(cls):
        """``covariate="landcover"``, ``classes=(1,)``, ``factor=2.0``,
        ``n_by_class=None``."""
        return {
            "covariate": "landcover",
            "classes": (1,),
            "factor": 2.0,
            "n_by_class": None,
        }

    def __init__(self, **params):
        super().__init__(**params)
        p = self.params
        self.requires = (covariate_field(p["covariate"]),)
        p["classes"] = class_codes(p["classes"], "classes")
        p["factor"] = float(p["factor"])
        table = p["n_by_class"]
        if table is not None:
            if not hasattr(table, "items"):
                raise ValueError(
                    f"effect {self.name!r}: n_by_class must map class -> n, "
                    f"got {table!r}"
                )
            clean = {}
            for key, value in table.items():
                (code,) = class_codes(key, "n_by_class")
                n = float(value)
                if not (math.isfinite(n) and n > 0):
                    raise ValueError(
                        f"effect {self.name!r}: n_by_class[{code}] must be > 0, "
                        f"got {value!r}"
                    )
                clean[code] = n
            p["n_by_class"] = dict(sorted(clean.items()))
        self._factor_at_node = None
        self._n_at_node = None

    def setup(self, grid, particles):
        """Keep each column's baseline ``n`` and tabulate the classes at node."""
        particles.add_array("n_base")[:] = particles.manning_n
        codes = node_classes(grid.at_node[self.requires[0]])
        factor = np.ones(codes.shape)
        factor[np.isin(codes, self.params["classes"])] = self.params["factor"]
        n_abs = np.full(codes.shape, np.nan)
        for code, n in (self.params["n_by_class"] or {}).items():
            n_abs[codes == code] = n
        self._factor_at_node = factor
        self._n_at_node = n_abs

    def update(self, grid, particles, dt):
        """Set ``particles.manning_n`` from the class under each column."""
        node = particles.node
        n = particles.n_base * at_particles(self._factor_at_node, node, 1.0)
        n_abs = at_particles(self._n_at_node, node, np.nan)
        fixed = np.isfinite(n_abs)
        n[fixed] = n_abs[fixed]
        particles.manning_n[:] = n
