"""The model parameters, each declared once: name, default, bounds, units, symbol.

:data:`MODEL` is the one registry. Everything else is derived from it:

- the component's defaults and checks
  (:class:`~landlab_dipm.component.DepthIntegratedParticleMethod`, through
  :func:`check`, which uses ``requireit`` as Landlab's components do);
- the workflow's defaults (:data:`~landlab_dipm.workflow.MODEL_PARAMETERS`,
  :func:`~landlab_dipm.workflow.model_parameters`) and so the keys an
  ``area.toml`` ``[dipm]`` table may hold;
- the values a sweep or search accepts (:func:`check`, from
  :class:`~landlab_dipm.study.ParameterGrid`);
- the command-line flags (:func:`flag`: ``--`` and the name with dashes,
  e.g. ``--critical-angle-deg``; the older spellings of :attr:`Parameter.
  aliases` still work, hidden from ``--help``) and their help text
  (:meth:`Parameter.describe`).

:data:`SOLVER` holds the component's numerical settings, checked the same way
but not model parameters (no CLI flag, no ``[dipm]`` key).

Examples
--------
>>> p = MODEL["critical_angle_deg"]
>>> p.symbol, p.units, p.default, p.bounds_text()
('i_cr', 'degrees', 6.0, 'in [0, 90)')
>>> check("critical_angle_deg", 95)
Traceback (most recent call last):
...
ValueError: critical_angle_deg must be in [0, 90), got 95.0
>>> flag("critical_angle_deg")
'--critical-angle-deg'
"""

import math
from dataclasses import dataclass

import requireit

from .kernels._config import GRAVITY

__all__ = [
    "MODEL",
    "SOLVER",
    "Parameter",
    "check",
    "defaults",
    "flag",
]


@dataclass(frozen=True)
class Parameter:
    """One parameter.

    Attributes
    ----------
    name : str
        Its one name (component keyword, ``[dipm]`` key, report key).
    default : float or None
        ``None``: chosen from the grid (``spacing``: half the cell).
    units : str
    symbol : str
        The paper's symbol (``n``, ``i_cr``, ...).
    doc : str
        What it is, in a few words (the CLI help and the reports).
    low, high : float or None
        Bounds (``None``: unbounded).
    low_open, high_open : bool
        Whether a bound itself is excluded.
    default_doc : str, optional
        How the default reads when it is not a number.
    aliases : tuple of str
        Older CLI spellings, still accepted and hidden from ``--help``.
    """

    name: str
    default: float | None
    units: str
    symbol: str
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = True
    high_open: bool = False
    default_doc: str = ""
    aliases: tuple = ()

    def bounds_text(self):
        """The bounds as an error message states them (``> 0``, ``in [0, 90)``)."""
        if self.high is None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        return f"in {left}{self.low:g}, {self.high:g}{right}"

    def describe(self):
        """``doc``, symbol and units, and the default: the CLI's help text.

        Examples
        --------
        >>> MODEL["manning_n"].describe()
        "Manning's coefficient n (s m^-1/3); default 0.1 or area.toml [dipm]"
        """
        default = self.default_doc or f"{self.default:g}"
        symbol = "" if self.symbol == self.name else f" {self.symbol}"
        return (
            f"{self.doc}{symbol} ({self.units}); default {default} or area.toml [dipm]"
        )

    def check(self, value):
        """``value`` as a float, or a ``ValueError``/``TypeError`` naming it."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise TypeError(f"{self.name} must be a number, got {value!r}") from None
        if not math.isfinite(v):
            raise ValueError(f"{self.name} must be finite, got {value!r}")
        try:
            requireit.require_between(
                v,
                self.low,
                self.high,
                inclusive_min=not self.low_open,
                inclusive_max=not self.high_open,
                name=self.name,
            )
        except requireit.ValidationError:
            raise ValueError(
                f"{self.name} must be {self.bounds_text()}, got {v!r}"
            ) from None
        return v


def _registry(*params):
    return {p.name: p for p in params}


#: The model parameters, in the order reports list them.
MODEL = _registry(
    Parameter("manning_n", 0.1, "s m^-1/3", "n", "Manning's coefficient", low=0.0),
    Parameter(
        "critical_angle_deg",
        6.0,
        "degrees",
        "i_cr",
        "critical deposition angle",
        low=0.0,
        high=90.0,
        low_open=False,
        high_open=True,
        aliases=("--critical-angle",),
    ),
    Parameter("density", 1800.0, "kg m^-3", "rho", "flow density", low=0.0),
    Parameter(
        "k0",
        0.5,
        "-",
        "K0",
        "static earth pressure coefficient of eq. 3",
        low=0.0,
        low_open=False,
        default_doc="0.5 (1 - sin 30 deg)",
    ),
    Parameter(
        "affected_depth",
        0.1,
        "m",
        "affected_depth",
        "a cell is affected once the flow is this deep over it",
        low=0.0,
    ),
    Parameter("alpha", 0.6, "-", "alpha", "pair coefficient of eq. 3", low=0.0),
    Parameter(
        "d_lim_ratio", 2.0, "-", "d_lim/d0", "interaction range over spacing", low=1.0
    ),
    Parameter(
        "smoothing_exponent",
        0.0,
        "-",
        "m",
        "exponent of the yield term of eq. 4",
        low=0.0,
        low_open=False,
    ),
    Parameter(
        "spacing",
        None,
        "m",
        "d0",
        "particle spacing",
        low=0.0,
        default_doc="half the DEM cell",
    ),
    # 1800 s, the workflow's value: every pipeline, sweep and diagnosis ran
    # with it (the component's own default was 3600 s)
    Parameter("max_time", 1800.0, "s", "max_time", "longest simulated time", low=0.0),
    Parameter(
        "rest_speed",
        0.01,
        "m/s",
        "rest_speed",
        "the flow rests when no column is faster",
        low=0.0,
    ),
)

#: The component's numerical settings (checked like the model parameters).
SOLVER = _registry(
    Parameter(
        "courant",
        0.25,
        "-",
        "courant",
        "fraction of d0 a column may travel per step",
        low=0.0,
        high=1.0,
    ),
    Parameter("dt_max", 1.0, "s", "dt_max", "largest internal time step", low=0.0),
    Parameter("gravity", GRAVITY, "m s^-2", "g", "gravity", low=0.0),
)


def defaults():
    """``{name: default}`` of the model parameters, in :data:`MODEL` order.

    Examples
    --------
    >>> d = defaults()
    >>> d["manning_n"], d["max_time"], d["spacing"]
    (0.1, 1800.0, None)
    """
    return {name: p.default for name, p in MODEL.items()}


def check(name, value):
    """``value`` of parameter ``name`` as a float, checked against its bounds.

    Raises
    ------
    ValueError
        Out of bounds or not finite (or ``name`` unknown), naming the parameter.
    TypeError
        Not a number.

    Examples
    --------
    >>> check("manning_n", "0.05")
    0.05
    >>> check("manning_n", -0.1)
    Traceback (most recent call last):
    ...
    ValueError: manning_n must be > 0, got -0.1
    """
    param = MODEL.get(name) or SOLVER.get(name)
    if param is None:
        raise ValueError(f"unknown model parameter {name!r}; known: {sorted(MODEL)}")
    return param.check(value)


def flag(name):
    """The command-line flag of parameter ``name``: ``--`` and dashes."""
    return "--" + name.replace("_", "-")
