"""Read and validate a study area's ``area.toml`` (see ``docs/area_format.md``).

Only the keys of the format are accepted, plus one optional free-form table
``[dipm]`` of model parameters (returned as ``extra["dipm"]`` and validated by
whoever uses it). Every path is resolved against the area folder and must stay
inside it unless ``allow_outside=True``.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

from .errors import AreaError

__all__ = [
    "AreaConfig",
    "CovariateSpec",
    "load_config",
    "resolve_area",
    "CONFIG_NAME",
    "COVARIATE_KINDS",
]

CONFIG_NAME = "area.toml"
COVARIATE_KINDS = ("continuous", "categorical")
DEFAULT_DEPTH_M = 2.0
#: What a column does at DEM cells without elevation (``[dem] nodata``):
#: refuse a run whose failures can reach them, stop at them, or lose into them.
NODATA_POLICIES = ("refuse", "wall", "sink")

_TOP_KEYS = {"name", "description", "inputs", "covariates", "failures", "dipm", "dem"}
_INPUT_KEYS = {
    "dem",
    "failures",
    "observed",
    "covariates",
    "failures_layer",
    "observed_layer",
}
_COVARIATE_KEYS = {"kind", "classes", "units"}
_FAILURE_KEYS = {"depth_attribute", "default_depth_m"}
_DEM_KEYS = {"nodata", "nodata_value"}


@dataclass(frozen=True)
class CovariateSpec:
    """One covariate raster: where it is and how to resample it.

    Attributes
    ----------
    path : pathlib.Path
        Absolute path of the raster.
    kind : str
        ``"continuous"`` (bilinear resampling) or ``"categorical"`` (nearest).
    classes : dict of int to str
        Optional labels of the classes of a categorical covariate.
    units : str or None
        Optional units of a continuous covariate (``units = "m"``, a project
        key of ``area.toml``): the diagnostics use a covariate as an
        erodible depth only if it is a length or has no units given.
    kind_given : bool
        Whether area.toml gives ``kind`` (else ``kind`` is the default,
        continuous, and the FP/FN patch tables guess the kind from the values,
        see :func:`landlab_dipm.postprocess.covariate_is_categorical`).
    """

    path: Path
    kind: str = "continuous"
    classes: dict = field(default_factory=dict)
    units: str | None = None
    kind_given: bool = True


@dataclass(frozen=True)
class AreaConfig:
    """The validated content of ``area.toml``; paths are absolute.

    Attributes
    ----------
    name, description : str
    root : pathlib.Path
        The area folder (resolved).
    dem, failures : pathlib.Path
    observed : pathlib.Path or None
    covariates : dict of str to CovariateSpec
    depth_attribute : str or None
        Per-polygon failure depth column (m).
    default_depth_m : float
        Depth used where the attribute is absent or null.
    extra : dict
        The project's optional tables: ``extra["dipm"]`` (always present, maybe
        empty) holds the model parameters of ``[dipm]``.
    failures_layer, observed_layer : str or None
        The layer to read of a vector file holding several
        (``inputs.failures_layer``, ``inputs.observed_layer``).
    default_depth_given : bool
        ``failures.default_depth_m`` is in area.toml (null depths are refused
        without it).
    nodata : str
        ``[dem] nodata``: ``"refuse"`` (default), ``"wall"`` or ``"sink"``.
    nodata_value : float or None
        ``[dem] nodata_value``: a fill value of a DEM without a nodata tag.
    """

    name: str
    description: str
    root: Path
    dem: Path
    failures: Path
    observed: Path | None
    covariates: dict
    depth_attribute: str | None
    default_depth_m: float
    extra: dict
    failures_layer: str | None = None
    observed_layer: str | None = None
    default_depth_given: bool = False
    nodata: str = "refuse"
    nodata_value: float | None = None

    def relative(self, path):
        """``path`` relative to the area folder when inside it, else in full."""
        path = Path(path)
        try:
            return path.relative_to(self.root).as_posix()
        except ValueError:
            return str(path)


def _type_name(value):
    return type(value).__name__


def _fail(problem):
    return AreaError(CONFIG_NAME, problem)


def _check_keys(table, allowed, prefix):
    for key in table:
        if key not in allowed:
            raise _fail(f"unknown key '{prefix}{key}'")


def _get(table, key, kind, prefix, *, required=False, default=None):
    """``table[key]`` checked against ``kind`` ("string", "table", "number")."""
    if key not in table:
        if required:
            raise _fail(f"missing required key '{prefix}{key}'")
        return default
    value = table[key]
    ok = {
        "string": isinstance(value, str),
        "table": isinstance(value, dict),
        "number": isinstance(value, int | float) and not isinstance(value, bool),
    }[kind]
    if not ok:
        article = "an" if kind[0] in "aeiou" else "a"
        raise _fail(
            f"'{prefix}{key}' must be {article} {kind}, got {_type_name(value)}"
        )
    if kind == "string" and required and not value.strip():
        raise _fail(f"'{prefix}{key}' must not be empty")
    return value


def _resolve(root, key, value, allow_outside):
    """Resolve ``value`` (from key ``key``) inside the area folder ``root``."""
    if not value.strip():
        raise _fail(f"'{key}' must not be empty")
    raw = Path(value)
    path = (root / raw).resolve()
    inside = not raw.is_absolute() and path.is_relative_to(root)
    if not inside and not allow_outside:
        raise _fail(
            f"'{key}' = '{value}' points outside the area folder "
            "(refused; load with allow_outside=True to allow it)"
        )
    return path


def _covariate_tables(tables, paths):
    """Validate ``[covariates.NAME]`` tables.

    Returns name -> (kind, classes, units, whether kind is given).
    """
    out = {}
    for name, table in tables.items():
        prefix = f"covariates.{name}."
        if not isinstance(table, dict):
            raise _fail(f"'covariates.{name}' must be a table, got {_type_name(table)}")
        if name not in paths:
            raise _fail(
                f"[covariates.{name}] has no path in 'inputs.covariates' "
                f"(known: {', '.join(sorted(paths)) or 'none'})"
            )
        _check_keys(table, _COVARIATE_KEYS, prefix)
        kind = _get(table, "kind", "string", prefix, default="continuous")
        if kind not in COVARIATE_KINDS:
            raise _fail(
                f"'{prefix}kind' must be 'continuous' or 'categorical', got '{kind}'"
            )
        classes = {}
        for key, label in _get(table, "classes", "table", prefix, default={}).items():
            try:
                value = int(key)
            except ValueError:
                raise _fail(
                    f"'{prefix}classes' keys must be integers, got '{key}'"
                ) from None
            if not isinstance(label, str):
                raise _fail(
                    f"'{prefix}classes.{key}' must be a string, got {_type_name(label)}"
                )
            classes[value] = label
        if classes and kind != "categorical":
            raise _fail(
                f"'{prefix}classes' given but '{prefix}kind' is not categorical"
            )
        units = _get(table, "units", "string", prefix, default=None)
        if units is not None and kind == "categorical":
            raise _fail(f"'{prefix}units' given but '{prefix}kind' is categorical")
        out[name] = (kind, classes, units, "kind" in table)
    return out


def parse_config(data, root, *, allow_outside=False):
    """Validate the parsed TOML ``data`` of the area folder ``root``.

    Parameters
    ----------
    data : dict
        As returned by ``tomllib.loads``.
    root : path-like
        The area folder; paths are resolved against it.
    allow_outside : bool, optional
        Accept absolute paths and paths leading out of the folder.

    Returns
    -------
    AreaConfig

    Examples
    --------
    >>> cfg = parse_config(
    ...     {"name": "demo", "inputs": {"dem": "dem.tif", "failures": "f.gpkg"}},
    ...     "/data/demo",
    ... )
    >>> cfg.name, cfg.relative(cfg.dem), cfg.observed, float(cfg.default_depth_m)
    ('demo', 'dem.tif', None, 2.0)
    >>> parse_config({"name": "x", "inputs": {"dem": 1}}, "/data/demo")
    Traceback (most recent call last):
    ...
    landlab_dipm.io.errors.AreaError: area.toml: 'inputs.dem' must be a string, got int
    """
    root = Path(root).resolve()
    _check_keys(data, _TOP_KEYS, "")
    name = _get(data, "name", "string", "", required=True)
    description = _get(data, "description", "string", "", default="")
    inputs = _get(data, "inputs", "table", "", required=True)
    _check_keys(inputs, _INPUT_KEYS, "inputs.")

    def path_of(key, *, required=False):
        value = _get(inputs, key, "string", "inputs.", required=required)
        if value is None:
            return None
        return _resolve(root, f"inputs.{key}", value, allow_outside)

    dem = path_of("dem", required=True)
    failures = path_of("failures", required=True)
    observed = path_of("observed")

    cov_paths = {}
    for cname, value in _get(
        inputs, "covariates", "table", "inputs.", default={}
    ).items():
        key = f"inputs.covariates.{cname}"
        if not isinstance(value, str):
            raise _fail(f"'{key}' must be a string, got {_type_name(value)}")
        cov_paths[cname] = _resolve(root, key, value, allow_outside)
    cov_tables = _covariate_tables(
        _get(data, "covariates", "table", "", default={}), cov_paths
    )
    covariates = {
        cname: CovariateSpec(
            path, *cov_tables.get(cname, ("continuous", {}, None, False))
        )
        for cname, path in cov_paths.items()
    }

    ftable = _get(data, "failures", "table", "", default={})
    _check_keys(ftable, _FAILURE_KEYS, "failures.")
    depth_attribute = _get(ftable, "depth_attribute", "string", "failures.")
    depth = _get(
        ftable, "default_depth_m", "number", "failures.", default=DEFAULT_DEPTH_M
    )
    if not (math.isfinite(depth) and depth > 0):
        raise _fail(f"'failures.default_depth_m' must be > 0, got {depth}")

    dtable = _get(data, "dem", "table", "", default={})
    _check_keys(dtable, _DEM_KEYS, "dem.")
    nodata = _get(dtable, "nodata", "string", "dem.", default="refuse")
    if nodata not in NODATA_POLICIES:
        raise _fail(f"'dem.nodata' must be 'refuse', 'wall' or 'sink', got '{nodata}'")
    nodata_value = _get(dtable, "nodata_value", "number", "dem.", default=None)

    dipm = _get(data, "dipm", "table", "", default={})
    return AreaConfig(
        name=name,
        description=description,
        root=root,
        dem=dem,
        failures=failures,
        observed=observed,
        covariates=covariates,
        depth_attribute=depth_attribute,
        default_depth_m=float(depth),
        extra={"dipm": dict(dipm)},
        failures_layer=_get(inputs, "failures_layer", "string", "inputs."),
        observed_layer=_get(inputs, "observed_layer", "string", "inputs."),
        default_depth_given="default_depth_m" in ftable,
        nodata=nodata,
        nodata_value=None if nodata_value is None else float(nodata_value),
    )


def load_config(folder, *, allow_outside=False):
    """Read and validate ``folder/area.toml``.

    Parameters
    ----------
    folder : path-like
        The area folder.
    allow_outside : bool, optional
        Accept paths that are absolute or lead out of the folder.

    Returns
    -------
    AreaConfig

    Raises
    ------
    AreaError
        Missing or unreadable ``area.toml``, invalid TOML, unknown keys, wrong
        types, missing required keys, paths outside the folder, referenced
        files that do not exist.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     folder = pathlib.Path(tmp)
    ...     text = 'name = "demo"\\n[inputs]\\n'
    ...     text += 'dem = "../../etc/passwd"\\nfailures = "f"\\n'
    ...     _ = (folder / "area.toml").write_text(text)
    ...     load_config(folder)
    Traceback (most recent call last):
    ...
    landlab_dipm.io.errors.AreaError: area.toml: 'inputs.dem' = '../../etc/passwd' \
points outside the area folder (refused; load with allow_outside=True to allow it)
    """
    folder = Path(folder)
    toml_path = folder / CONFIG_NAME
    if not folder.is_dir():
        raise AreaError(folder, "is not a folder")
    if not toml_path.is_file():
        raise AreaError(toml_path, "not found: an area folder needs an area.toml")
    try:
        data = tomllib.loads(toml_path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise _fail(f"is not UTF-8 text ({exc.reason})") from exc
    except OSError as exc:
        raise _fail(f"cannot be read ({exc.strerror or exc})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise _fail(f"invalid TOML: {exc}") from exc
    config = parse_config(data, folder, allow_outside=allow_outside)
    files = [("inputs.dem", config.dem), ("inputs.failures", config.failures)]
    if config.observed is not None:
        files.append(("inputs.observed", config.observed))
    files += [(f"inputs.covariates.{n}", s.path) for n, s in config.covariates.items()]
    for key, path in files:
        if not path.exists():
            raise AreaError(
                config.relative(path), f"not found (named by '{key}' in area.toml)"
            )
    return config


def shipped_areas(samples_dir):
    """Sorted names of the subfolders of ``samples_dir`` holding an area.toml.

    Examples
    --------
    >>> shipped_areas("/no/such/folder")
    []
    """
    samples_dir = Path(samples_dir)
    if not samples_dir.is_dir():
        return []
    return sorted(p.name for p in samples_dir.iterdir() if (p / CONFIG_NAME).is_file())


def resolve_area(name_or_path, samples_dir):
    """Find an area folder from a path or the name of a shipped area.

    Parameters
    ----------
    name_or_path : str or path-like
        An existing folder (or its ``area.toml``), or the name of a subfolder
        of ``samples_dir``.
    samples_dir : path-like
        The folder of shipped areas (``data_samples/``).

    Returns
    -------
    pathlib.Path
        The area folder (resolved).

    Examples
    --------
    >>> resolve_area("no-such-area", "/no/such/folder")
    Traceback (most recent call last):
    ...
    landlab_dipm.io.errors.AreaError: no-such-area: is neither a folder nor the \
name of a shipped area (shipped: none)
    """
    candidate = Path(name_or_path)
    if candidate.is_dir():
        return candidate.resolve()
    if candidate.name == CONFIG_NAME and candidate.is_file():
        return candidate.parent.resolve()
    name = str(name_or_path)
    if samples_dir is not None and candidate.name == name and name not in (".", ".."):
        shipped = Path(samples_dir) / name
        if shipped.is_dir():
            return shipped.resolve()
    names = shipped_areas(samples_dir) if samples_dir is not None else []
    raise AreaError(
        name,
        "is neither a folder nor the name of a shipped area "
        f"(shipped: {', '.join(names) or 'none'})",
    )
