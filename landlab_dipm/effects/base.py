"""The extension point for physics the baseline DIPM lacks.

An effect also says how a diagnosis may propose it (``landlab_dipm.diagnostics``):
the parameter it fits (``strength``), its ``levels`` (weakest first), whether
it lengthens or shortens the runout (``lengthens``), the kinds of covariate
it binds to (``covariate_kinds``), the level of its screen (``screen``), and
the settings it takes on one covariate (:meth:`Effect.candidate_forms`). A
subclass that declares a ``strength`` is a candidate of every diagnosis from
the moment it is defined (:func:`candidate_classes`), without a change to
the package.
"""

__all__ = ["Effect", "candidate_classes", "forget_candidate"]

#: Classes that declare a ``strength``, in the order they were defined.
_CANDIDATES = []


def candidate_classes():
    """Effect classes that declare a ``strength``, in the order they were defined.

    Examples
    --------
    >>> from landlab_dipm.effects import BUILTIN_EFFECTS
    >>> set(BUILTIN_EFFECTS.values()) <= set(candidate_classes())
    True
    """
    return list(_CANDIDATES)


def forget_candidate(cls):
    """Stop proposing ``cls`` (a test's effect, once the test is done)."""
    if cls in _CANDIDATES:
        _CANDIDATES.remove(cls)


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
    changes_at_rest : tuple of str or None
        The per-particle arrays the effect may change on a column at rest
        (``()``: none; None, the default: unknown).
    """

    name = "effect"
    requires = ()
    param_bounds = {}
    #: The per-particle arrays (``ParticleState`` names) the effect may
    #: change on a column at rest: ``()`` when it changes nothing a column
    #: at rest depends on, ``("tan_icr",)`` when it may soften one. The
    #: component skips resting columns (``SKIP_RESTING``) and compares these
    #: arrays before and after each update, waking the columns where they
    #: changed; None (an effect that does not say) turns the skipping off.
    changes_at_rest = None

    #: The parameter a diagnosis fits; None: the effect is never proposed.
    strength = None
    #: The strength's levels, weakest first.
    levels = ()
    #: Index of the level the screen runs at (the middle of five).
    screen = 2
    #: +1 if the effect lengthens the runout (the screen moves the baseline's
    #: ``(n, i_cr)`` towards shorter runouts to leave it room), -1 if it
    #: shortens it.
    lengthens = 1
    #: Kinds of covariate the effect binds to (``"categorical"``,
    #: ``"continuous"``), through its ``covariate`` parameter.
    covariate_kinds = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("strength") is not None:
            _CANDIDATES.append(cls)

    @classmethod
    def candidate_forms(cls, evidence):
        """The settings a diagnosis proposes on one covariate.

        Parameters
        ----------
        evidence : object
            What the calibrated baseline's errors say of the covariate
            (``landlab_dipm.diagnostics.candidates.CovariateEvidence``):
            ``name``, ``kind``, ``units``, and the classes and thresholds
            read from the errors.

        Returns
        -------
        list of dict
            One dict a candidate: ``fixed`` (effect parameters other than
            the strength) and optionally ``why``, ``levels``, ``lengthens``,
            ``variants`` (alternatives of one fixed setting, each a dict
            overriding ``fixed``) and ``variant`` (the one to screen). The
            default: the covariate, nothing else.
        """
        return [{"fixed": {"covariate": evidence.name}}]

    @classmethod
    def pair_forms(cls, evidence, other):
        """The settings a diagnosis proposes on two covariates together.

        Parameters
        ----------
        evidence, other : object
            What the baseline's errors say of a continuous covariate and of
            a categorical one (the first of each kind among the signals, see
            ``landlab_dipm.diagnostics.candidates.propose_candidates``).

        Returns
        -------
        list of dict
            As :meth:`candidate_forms`, the candidate bound to
            ``evidence.name``; ``axes`` and ``start`` (several settings
            searched together) are allowed too. The default: none.
        """
        return []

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
