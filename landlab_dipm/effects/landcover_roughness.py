r"""Manning's n by land-cover class (vegetation makes the bed rougher).

Each column takes the class ``c`` of the covariate at its nearest node and

.. math::

    n_i = \begin{cases}
        n_c & c \in \texttt{n\_by\_class} \\
        f_c \, n_{base,i} & c \in \texttt{factor\_by\_class} \\
        f \, n_{base,i} & c \in \texttt{classes} \\
        n_{base,i} & \text{otherwise}
    \end{cases}

where ``n_base`` is the column's own ``n`` when the run starts (the
component's ``manning_n``, kept in the per-particle array ``n_base``) and
``f`` is ``factor``. The single scalar ``factor`` is the calibratable form
("forest is ``factor`` times rougher"); ``factor_by_class`` gives every class
its own factor ``f_c`` (the per-class form a diagnosis fits, one factor a
class); ``n_by_class`` sets absolute values per class for users who know
them. Nodes without data (NaN) and columns off the grid keep ``n_base``.

The module also holds the small helpers the covariate-bound built-in effects
share (:func:`covariate_field`, :func:`class_codes`, :func:`at_particles`).
"""

import math

import numpy as np

from .base import Effect

__all__ = [
    "LandcoverRoughness",
    "at_particles",
    "by_class",
    "class_codes",
    "class_table",
    "covariate_field",
]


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


def class_table(table, *, effect, key, what, need="> 0", ok=lambda v: v > 0):
    """A ``{class: value}`` parameter of effect ``effect`` checked and sorted
    by class, or None; each value must pass ``ok`` (``need`` says how).

    Examples
    --------
    >>> class_table({"3": 0.5, 1: 2}, effect="e", key="factor_by_class",
    ...             what="factor")
    {1: 2.0, 3: 0.5}
    >>> class_table({1: 0}, effect="e", key="factor_by_class", what="factor")
    Traceback (most recent call last):
    ...
    ValueError: effect 'e': factor_by_class[1] must be > 0, got 0
    """
    if table is None:
        return None
    if not hasattr(table, "items"):
        raise ValueError(
            f"effect {effect!r}: {key} must map class -> {what}, got {table!r}"
        )
    clean = {}
    for code, value in table.items():
        (c,) = class_codes(code, key)
        v = float(value)
        if not (math.isfinite(v) and ok(v)):
            raise ValueError(
                f"effect {effect!r}: {key}[{c}] must be {need}, got {value!r}"
            )
        clean[c] = v
    return dict(sorted(clean.items()))


def by_class(codes, table, fill):
    """Per-node values from a ``{class: value}`` table over class ``codes``
    (:func:`node_classes`); nodes of other classes get ``fill``.

    Examples
    --------
    >>> by_class(np.array([1, 2, -1, 3]), {1: 2.0, 3: 0.5}, 1.0).tolist()
    [2.0, 1.0, 1.0, 0.5]
    """
    out = np.full(np.shape(codes), fill, dtype=float)
    for code, value in (table or {}).items():
        out[codes == code] = value
    return out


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
    factor_by_class : dict of int to float, optional
        Multiplier of ``n`` per class; takes precedence over ``factor``.
    n_by_class : dict of int to float, optional
        Absolute ``n`` per class (s m^-1/3); takes precedence over both
        factors.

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
    changes_at_rest = ()
    param_bounds = {"factor": (0.05, 20.0)}
    strength = "factor"
    #: Levels of the *rougher* candidate (shortens the runout).
    levels = (1.5, 2.0, 3.0, 4.5, 7.0)
    #: Levels of the *smoother* candidate (lengthens it).
    smoother_levels = (0.67, 0.5, 0.33, 0.22, 0.15)
    lengthens = -1
    covariate_kinds = ("categorical",)

    #: Factors a class may take in the per-class candidate (one search axis
    #: a class), about 1.6 apart; the middle one (1.0) leaves a class as the
    #: baseline has it.
    class_levels = (0.25, 0.4, 0.63, 1.0, 1.6, 2.5, 4.0)
    #: The per-class candidate is proposed with at least this many classes
    #: (with two, the single-class candidates and n say the same).
    min_classes_per_class = 3

    @classmethod
    def candidate_forms(cls, evidence):
        """Rougher on the class whose paths go with running too far, smoother
        on the one whose paths go with running too short, and (with at least
        :attr:`min_classes_per_class` classes) a factor for every class,
        fitted class by class (``factor_by_class``; its search starts with
        the rough class one level up and the smooth one one level down)."""
        rough, smooth = evidence.extreme_classes()
        if rough is None:
            return []
        name = evidence.name
        forms = []
        usable = evidence.usable_classes()
        if len(usable) >= cls.min_classes_per_class:
            one = cls.class_levels.index(1.0)
            start = tuple(
                one + (c == rough) - (c == smooth and smooth != rough) for c in usable
            )
            forms.append(
                {
                    "fixed": {"covariate": name, "classes": ()},
                    "why": "a factor for every class, fitted",
                    "levels": (1.0,),
                    "axes": tuple(
                        tuple({"factor_by_class": {c: f}} for f in cls.class_levels)
                        for c in usable
                    ),
                    "start": start,
                }
            )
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
            *forms,
        ]

    @classmethod
    def default_params(cls):
        """``covariate="landcover"``, ``classes=(1,)``, ``factor=2.0``,
        ``factor_by_class=None``, ``n_by_class=None``."""
        return {
            "covariate": "landcover",
            "classes": (1,),
            "factor": 2.0,
            "factor_by_class": None,
            "n_by_class": None,
        }

    def __init__(self, **params):
        super().__init__(**params)
        p = self.params
        self.requires = (covariate_field(p["covariate"]),)
        p["classes"] = class_codes(p["classes"], "classes")
        p["factor"] = float(p["factor"])
        for key, what in (("factor_by_class", "factor"), ("n_by_class", "n")):
            p[key] = class_table(p[key], effect=self.name, key=key, what=what)
        self._factor_at_node = None
        self._n_at_node = None

    def setup(self, grid, particles):
        """Keep each column's baseline ``n`` and tabulate the classes at node."""
        particles.add_array("n_base")[:] = particles.manning_n
        codes = node_classes(grid.at_node[self.requires[0]])
        factor = by_class(codes, self.params["factor_by_class"], 1.0)
        others = np.isin(codes, self.params["classes"])
        if self.params["factor_by_class"]:
            others &= ~np.isin(codes, list(self.params["factor_by_class"]))
        factor[others] = self.params["factor"]
        self._factor_at_node = factor
        self._n_at_node = by_class(codes, self.params["n_by_class"], np.nan)

    def update(self, grid, particles, dt):
        """Set ``particles.manning_n`` from the class under each column."""
        node = particles.node
        n = particles.n_base * at_particles(self._factor_at_node, node, 1.0)
        n_abs = at_particles(self._n_at_node, node, np.nan)
        fixed = np.isfinite(n_abs)
        n[fixed] = n_abs[fixed]
        particles.manning_n[:] = n
