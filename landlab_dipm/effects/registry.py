"""Effects by name: the command-line form ``NAME[:param=value,...]``.

Built-in effects are named by their ``name``; a user's own class by its import
path, ``module:Class[:param=value,...]`` (``mypkg.mymod:MyEffect:k=2``), or by
its file, ``path/to/mymod.py:MyEffect[:...]`` (:func:`load_effect_class`). A
user module is imported only when a spec names it explicitly.

Values are parsed as ``true``/``false`` (bool), ``none`` (None), int, float or
text; ``a|b|c`` is a list (``classes=1|2``) and ``key:value`` pairs make a
dict (``n_by_class=1:0.2|3:0.05``). :func:`effect_to_spec` writes the same
form back, for reports.
"""

import importlib
import importlib.util
import math
import sys
from pathlib import Path

from .base import Effect
from .bed_entrainment import BedEntrainment
from .landcover_roughness import LandcoverRoughness
from .water_uptake import WaterUptake

__all__ = [
    "BUILTIN_EFFECTS",
    "effect_to_spec",
    "load_effect_class",
    "make_effect",
    "parse_params",
]

#: The built-in effects, ``{name: class}``.
BUILTIN_EFFECTS = {
    cls.name: cls for cls in (LandcoverRoughness, WaterUptake, BedEntrainment)
}


def _scalar(text):
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("none", "null"):
        return None
    text = text.strip()
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _value(text):
    items = text.split("|")
    if any(":" in item for item in items):
        pairs = [item.partition(":") for item in items]
        bad = [item for item, (_, sep, _) in zip(items, pairs, strict=True) if not sep]
        if bad:
            raise ValueError(f"{text!r}: mix of key:value pairs and plain values")
        return {_scalar(k): _scalar(v) for k, _, v in pairs}
    if len(items) > 1:
        return [_scalar(item) for item in items]
    return _scalar(text)


def parse_params(text):
    """Parse ``param=value,...`` into a dict.

    Examples
    --------
    >>> parse_params("factor=2.5,classes=1|2,covariate=landcover,reset=false")
    {'factor': 2.5, 'classes': [1, 2], 'covariate': 'landcover', 'reset': False}
    >>> parse_params("n_by_class=1:0.2|3:0.05")
    {'n_by_class': {1: 0.2, 3: 0.05}}
    >>> parse_params("")
    {}
    """
    params = {}
    for part in text.split(","):
        if not part.strip():
            continue
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or not key.isidentifier():
            raise ValueError(f"effect parameter {part.strip()!r} is not name=value")
        if key in params:
            raise ValueError(f"effect parameter {key!r} given twice")
        params[key] = _value(value)
    return params


def _module_from_file(path, spec):
    """Import the Python file ``path`` as a module named by its stem."""
    name = path.stem
    if not name.isidentifier():
        raise ValueError(f"effect {spec!r}: {str(path)!r} is not a module file name")
    known = sys.modules.get(name)
    if getattr(known, "__file__", None) and Path(known.__file__).resolve() == path:
        return known
    file_spec = importlib.util.spec_from_file_location(name, path)
    if file_spec is None or file_spec.loader is None:
        raise ValueError(f"effect {spec!r}: cannot import {str(path)!r}")
    module = importlib.util.module_from_spec(file_spec)
    # registered so that the class pickles by reference (cache keys, workers)
    sys.modules[name] = module
    try:
        file_spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def _import_module(target, spec):
    if target.endswith(".py"):
        path = Path(target).expanduser().resolve()
        if not path.is_file():
            raise ValueError(f"effect {spec!r}: no file {target!r}")
        return _module_from_file(path, spec)
    try:
        return importlib.import_module(target)
    except ModuleNotFoundError as exc:
        here = Path.cwd() / f"{target}.py"
        if exc.name != target or "." in target or not here.is_file():
            raise ValueError(
                f"effect {spec!r}: cannot import module {target!r} ({exc})"
            ) from exc
        return _module_from_file(here.resolve(), spec)
    except ImportError as exc:
        raise ValueError(
            f"effect {spec!r}: cannot import module {target!r} ({exc})"
        ) from exc


def load_effect_class(target, class_name, spec=None):
    """The :class:`~landlab_dipm.effects.base.Effect` subclass a user names.

    The one loader of a user's effect class; :func:`make_effect` calls it for
    a ``module:Class`` or ``path/to/file.py:Class`` spec. ``sys.path`` is
    never changed.

    Parameters
    ----------
    target : str
        A module's import name (``mypkg.mymod``) or the path of a Python file
        (``path/to/mymod.py``, imported as module ``mymod``). A plain module
        name that does not import is looked for as ``<name>.py`` in the
        current folder, so ``mymod:MyEffect`` works from the folder holding
        ``mymod.py``.
    class_name : str
        The class in that module, dotted for a nested class.
    spec : str, optional
        The spec as the user gave it, for the error messages (default
        ``target:class_name``).

    Returns
    -------
    type
        The class.

    Raises
    ------
    ValueError
        Naming the spec: the module or file cannot be imported, it has no
        such class, or the class is not an ``Effect`` subclass.

    Examples
    --------
    >>> load_effect_class("landlab_dipm.effects.water_uptake", "WaterUptake")
    <class 'landlab_dipm.effects.water_uptake.WaterUptake'>
    >>> load_effect_class("landlab_dipm.effects.base", "Rain")
    Traceback (most recent call last):
    ...
    ValueError: effect 'landlab_dipm.effects.base:Rain': module \
'landlab_dipm.effects.base' has no 'Rain'
    """
    spec = spec if spec is not None else f"{target}:{class_name}"
    module = _import_module(target, spec)
    obj = module
    for attr in class_name.split("."):
        obj = getattr(obj, attr, None)
        if obj is None:
            raise ValueError(
                f"effect {spec!r}: module {target!r} has no {class_name!r}"
            )
    if not (isinstance(obj, type) and issubclass(obj, Effect)):
        raise ValueError(
            f"effect {spec!r}: {target}:{class_name} is not an Effect subclass"
        )
    return obj


def _unknown(spec):
    return ValueError(
        f"unknown effect {spec!r}: built-ins are {', '.join(sorted(BUILTIN_EFFECTS))}"
        "; a class of your own is named module:Class[:param=value,...]"
    )


def make_effect(spec):
    """Build an effect from ``NAME[:params]`` or ``module:Class[:params]``.

    A user's class may also be named by its file, ``path/to/mymod.py:Class``
    (:func:`load_effect_class` imports it).

    Parameters
    ----------
    spec : str or Effect
        The spec; an :class:`~landlab_dipm.effects.base.Effect` instance is
        returned as it is.

    Returns
    -------
    Effect

    Raises
    ------
    ValueError
        Unknown name (the message lists the built-ins), a module or class that
        cannot be imported, malformed or unknown parameters.

    Examples
    --------
    >>> make_effect("landcover_roughness:factor=3,classes=1|2")  # doctest: +ELLIPSIS
    LandcoverRoughness(covariate='landcover', classes=(1, 2), factor=3.0, ...)
    >>> spec = "landlab_dipm.effects.water_uptake:WaterUptake:rate=0.2"
    >>> make_effect(spec).params["rate"]
    0.2
    >>> make_effect("snow")
    Traceback (most recent call last):
    ...
    ValueError: unknown effect 'snow': built-ins are bed_entrainment, \
landcover_roughness, water_uptake; a class of your own is named \
module:Class[:param=value,...]
    """
    if isinstance(spec, Effect):
        return spec
    if not isinstance(spec, str):
        raise TypeError(f"an effect spec must be a string, got {type(spec).__name__}")
    spec = spec.strip()
    head, _, rest = spec.partition(":")
    if head in BUILTIN_EFFECTS:
        cls, params = BUILTIN_EFFECTS[head], rest
    else:
        class_name, _, params = rest.partition(":")
        is_file = head.endswith(".py")
        module_ok = is_file or all(part.isidentifier() for part in head.split("."))
        class_ok = all(part.isidentifier() for part in class_name.split("."))
        if not (module_ok and class_ok):
            raise _unknown(spec)
        cls = load_effect_class(head, class_name, spec)
    try:
        return cls(**parse_params(params))
    except ValueError as exc:
        raise ValueError(f"effect {spec!r}: {exc}") from exc


def _format(value, key):
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "none"
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"parameter {key!r}: {value} cannot be written")
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, dict):
        if not value:
            return "none"
        return "|".join(
            f"{_format(k, key)}:{_format(v, key)}" for k, v in value.items()
        )
    if isinstance(value, (list, tuple)):
        if not value:
            return "none"
        return "|".join(_format(v, key) for v in value)
    text = str(value)
    if any(c in text for c in ",=|:") or _scalar(text) != text:
        raise ValueError(f"parameter {key!r}: {text!r} cannot be written in a spec")
    return text


def effect_to_spec(effect):
    """The spec :func:`make_effect` turns back into an equal effect.

    Examples
    --------
    >>> from landlab_dipm.effects.water_uptake import WaterUptake
    >>> effect = WaterUptake(covariate="wetness", threshold=0.8)
    >>> spec = effect_to_spec(effect)
    >>> print(spec.replace(",", ", "))
    water_uptake:covariate=wetness, wet_classes=none, threshold=0.8, ramp=0.0,
    rate=0.05, reduction=0.5, dry_rate=0.0, hold_covariate=none,
    share_by_class=none
    >>> make_effect(spec).params == effect.params
    True
    """
    cls = type(effect)
    if BUILTIN_EFFECTS.get(cls.name) is cls:
        head = cls.name
    else:
        head = f"{cls.__module__}:{cls.__qualname__}"
    body = ",".join(f"{k}={_format(v, k)}" for k, v in effect.params.items())
    return f"{head}:{body}" if body else head
