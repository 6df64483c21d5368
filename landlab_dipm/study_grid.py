"""The points of a parameter study: ranges of values and the grid they span.

:func:`parse_values` reads one dimension (``lo:hi:count`` or ``a,b,c``); a
:class:`ParameterGrid` holds every dimension of a sweep, model parameters
(checked by the registry, :mod:`landlab_dipm.parameters`) and effect
parameters ``NAME.PARAM``; :func:`point_inputs` turns a point into the
``(params, effect specs)`` of a run. Used by :mod:`landlab_dipm.study` (which
re-exports them) and :mod:`landlab_dipm.probability`.
"""

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .engine import tidy

__all__ = [
    "ParameterGrid",
    "effect_tools",
    "parse_values",
    "point_inputs",
]


# ---------------------------------------------------------------- ranges


def _number(text, name, whole):
    try:
        value = float(text)
    except ValueError:
        raise ValueError(
            f"{name}: {text.strip()!r} in {whole!r} is not a number"
        ) from None
    if not math.isfinite(value):
        raise ValueError(f"{name}: {text.strip()!r} in {whole!r} is not finite")
    return value


def parse_values(text, name="values"):
    """Values of one sweep dimension from ``lo:hi:count``, ``a,b,c`` or ``a``.

    ``lo:hi:count`` is ``count`` values spaced linearly from ``lo`` to ``hi``
    inclusive (``count >= 1``; ``count = 1`` needs ``lo == hi``). A comma list
    is sorted. Values are rounded to 12 significant digits.

    Parameters
    ----------
    text : str or sequence of float
    name : str
        Named in error messages.

    Returns
    -------
    tuple of float
        Strictly increasing.

    Raises
    ------
    ValueError
        Malformed text, a non-number, ``lo >= hi``, a count below 1, repeated
        values.

    Examples
    --------
    >>> parse_values("0.03:0.3:4", "manning_n")
    (0.03, 0.12, 0.21, 0.3)
    >>> parse_values("6,2, 4")
    (2.0, 4.0, 6.0)
    >>> parse_values("0.3:0.03:5", "manning_n")
    Traceback (most recent call last):
    ...
    ValueError: manning_n: range '0.3:0.03:5' runs backwards (lo 0.3 >= hi 0.03)
    """
    if not isinstance(text, str):
        values = [_number(str(v), name, str(text)) for v in text]
        whole = ",".join(str(v) for v in text)
    else:
        whole = text.strip()
        if not whole:
            raise ValueError(f"{name}: empty range")
        parts = whole.split(":")
        if len(parts) == 3:
            lo, hi = (_number(p, name, whole) for p in parts[:2])
            try:
                count = int(parts[2])
            except ValueError:
                raise ValueError(
                    f"{name}: count {parts[2].strip()!r} in {whole!r} is not a "
                    "whole number"
                ) from None
            if count < 1:
                raise ValueError(f"{name}: count in {whole!r} must be at least 1")
            if count == 1 and lo != hi:
                raise ValueError(f"{name}: range {whole!r} of 1 value needs lo == hi")
            if count > 1 and lo >= hi:
                raise ValueError(
                    f"{name}: range {whole!r} runs backwards (lo {lo:g} >= hi {hi:g})"
                )
            values = np.linspace(lo, hi, count).tolist()
        elif len(parts) == 1:
            values = [_number(p, name, whole) for p in whole.split(",")]
        else:
            raise ValueError(f"{name}: {whole!r} is not lo:hi:count nor a comma list")
    values = sorted(tidy(v) for v in values)
    if not values:
        raise ValueError(f"{name}: no values")
    if len(set(values)) != len(values):
        raise ValueError(f"{name}: {whole!r} repeats a value")
    return tuple(values)


# ----------------------------------------------------------------- grids


def effect_tools():
    """``(make_effect, effect_to_spec)`` of the effect registry."""
    # imported when needed: the registry loads every built-in effect
    from .effects.registry import effect_to_spec, make_effect

    return make_effect, effect_to_spec


def _with_params(effect, overrides):
    """The spec of ``effect`` with some parameters replaced (validated)."""
    make_effect, effect_to_spec = effect_tools()
    new = type(effect)(**{**effect.params, **overrides})
    return effect_to_spec(make_effect(effect_to_spec(new)))


@dataclass(frozen=True)
class ParameterGrid:
    """The points of a sweep: every combination of the values of each dimension.

    Build it with :meth:`from_ranges`. A dimension is a model parameter
    (:data:`~landlab_dipm.workflow.MODEL_PARAMETERS`) or an effect parameter
    ``NAME.PARAM`` of one of ``effects``.

    Attributes
    ----------
    dims : tuple of (str, tuple of float)
        Name and values of each dimension, in order.
    effects : tuple of str
        Canonical specs of the effects of every run (before the effect
        dimensions are applied).
    """

    dims: tuple
    effects: tuple = ()

    @classmethod
    def from_ranges(cls, ranges, effects=(), effect_params=None):
        """Check and build a grid.

        Parameters
        ----------
        ranges : dict of str to str or sequence
            Model parameters to sweep, ``{name: "lo:hi:count"}`` (see
            :func:`parse_values`).
        effects : sequence of str
            Effect specs ``NAME[:param=value,...]`` for every run.
        effect_params : dict of str to str or sequence, optional
            ``{"NAME.PARAM": "lo:hi:count"}``. An effect named here but not in
            ``effects`` is added with its defaults.

        Raises
        ------
        ValueError
            Bad ranges, out-of-bounds values (``manning_n <= 0``, an effect
            parameter outside its bounds), unknown parameters or effects.

        Examples
        --------
        >>> g = ParameterGrid.from_ranges({"manning_n": "0.05:0.15:3",
        ...                                "critical_angle_deg": "5,10"})
        >>> g.shape, g.point((2, 1))
        ((3, 2), {'manning_n': 0.15, 'critical_angle_deg': 10.0})
        >>> g = ParameterGrid.from_ranges(
        ...     {"manning_n": "0.1"}, effect_params={"water_uptake.reduction": "0:1:3"})
        >>> [kv for kv in g.run_inputs((0, 1))[1][0].split(",") if "reduction" in kv]
        ['reduction=0.5']
        >>> ParameterGrid.from_ranges({"manning_n": "-0.1,0.1"})
        Traceback (most recent call last):
        ...
        ValueError: manning_n must be > 0, got -0.1
        """
        from .parameters import check
        from .workflow import MODEL_PARAMETERS

        make_effect, effect_to_spec = effect_tools()
        dims = []
        for name, text in ranges.items():
            if name not in MODEL_PARAMETERS:
                known = sorted(MODEL_PARAMETERS)
                raise ValueError(f"unknown model parameter {name!r}; known: {known}")
            values = parse_values(text, name)
            for v in values:
                check(name, v)
            dims.append((name, values))
        built = [make_effect(spec) for spec in effects]
        for dim, text in (effect_params or {}).items():
            ename, dot, param = dim.partition(".")
            if not dot or not ename or not param:
                raise ValueError(f"effect parameter {dim!r} is not NAME.PARAM")
            matches = [e for e in built if e.name == ename]
            if len(matches) > 1:
                raise ValueError(f"{dim}: {len(matches)} effects are named {ename!r}")
            if not matches:
                built.append(make_effect(ename))
                matches = built[-1:]
            effect = matches[0]
            if param not in effect.params:
                raise ValueError(
                    f"{dim}: effect {ename!r} has no parameter {param!r}; "
                    f"known: {sorted(effect.params)}"
                )
            values = parse_values(text, dim)
            for v in values:
                _with_params(effect, {param: v})
            dims.append((dim, values))
        names = [d[0] for d in dims]
        if len(set(names)) != len(names):
            raise ValueError(f"a dimension is given twice: {names}")
        if not dims:
            raise ValueError("nothing to sweep: no dimension given")
        return cls(tuple(dims), tuple(effect_to_spec(e) for e in built))

    @property
    def names(self):
        """Names of the dimensions."""
        return tuple(name for name, _ in self.dims)

    @property
    def shape(self):
        """Number of values of each dimension."""
        return tuple(len(values) for _, values in self.dims)

    @property
    def size(self):
        """Number of points."""
        return math.prod(self.shape)

    def indices(self):
        """Every index tuple, in row-major order."""
        return list(itertools.product(*(range(k) for k in self.shape)))

    def point(self, index):
        """``{dimension: value}`` at ``index``."""
        return {
            name: values[i] for (name, values), i in zip(self.dims, index, strict=True)
        }

    def run_inputs(self, index):
        """``(params, effect_specs)`` of the run at ``index``."""
        return point_inputs(self.point(index), self.effects)


def point_inputs(point, effects):
    """``(params, effect_specs)`` of a run at ``point``.

    ``point`` maps model parameters and effect parameters ``NAME.PARAM`` to
    values; the effect parameters replace those of ``effects`` (specs).
    """
    make_effect, _ = effect_tools()
    params, by_effect = {}, {}
    for name, value in point.items():
        ename, dot, param = name.partition(".")
        if dot:
            by_effect.setdefault(ename, {})[param] = value
        else:
            params[name] = value
    specs = []
    for spec in effects:
        effect = make_effect(spec)
        overrides = by_effect.get(effect.name)
        specs.append(_with_params(effect, overrides) if overrides else spec)
    return params, tuple(specs)
