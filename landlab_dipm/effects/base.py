"""The extension point for physics the baseline DIPM lacks."""

__all__ = ["Effect"]


class Effect:
    """Base class of effects: per-particle physics applied between steps.

    An effect may change the per-particle arrays the kernels read
    (``manning_n``, ``tan_icr``, ``volume``), keep its own per-particle state
    (``particles.add_array``), and exchange mass with grid fields. It never
    touches the kernels.

    Subclasses set ``name``, ``requires`` (grid fields at node it reads) and
    ``params`` (free parameters, ``{name: value}``, that a calibration may
    fit), and override :meth:`setup` and :meth:`update`.

    Attributes
    ----------
    name : str
        Identifier used on command lines (``--effect NAME:param=value``).
    requires : tuple of str
        Node fields the effect reads; checked when the component is built.
    params : dict
        Current parameter values.
    keeps_rest : bool
        The effect never sets a column at rest moving (default False).
    """

    name = "effect"
    requires = ()
    param_bounds = {}
    #: True when the effect never sets a column at rest moving by itself
    #: (it changes nothing a column at rest depends on): the component may
    #: then skip resting columns (``SKIP_RESTING``).
    keeps_rest = False

    def __init__(self, **params):
        unknown = set(params) - set(self.default_params())
        if unknown:
            raise ValueError(
                f"effect {self.name!r}: unknown parameter(s) {sorted(unknown)}; "
                f"known: {sorted(self.default_params())}"
            )
        self.params = {**self.default_params(), **params}
        for key, (lo, hi) in self.param_bounds.items():
            value = self.params[key]
            if isinstance(value, (int, float)) and not lo <= value <= hi:
                raise ValueError(
                    f"effect {self.name!r}: {key}={value} outside [{lo}, {hi}]"
                )

    @classmethod
    def default_params(cls):
        """Default parameter values (override)."""
        return {}

    def check(self, grid):
        """Raise ``ValueError`` naming any required field missing on ``grid``."""
        missing = [f for f in self.requires if f not in grid.at_node]
        if missing:
            raise ValueError(
                f"effect {self.name!r} needs node field(s) {missing}, "
                "not found on the grid"
            )

    def setup(self, grid, particles):
        """Called once, before the first step."""

    def update(self, grid, particles, dt):
        """Called before every time step of length ``dt`` (s)."""

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"
