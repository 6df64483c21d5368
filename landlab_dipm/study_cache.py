"""On-disk cache of parameter-study runs: one small JSON file per run.

A run is identified by a **key**, the SHA-256 of

- the SHA-256 of every input file of its area (``area.toml``, DEM, failures,
  observed area, covariates, and the side files of a shapefile or raster),
- its model parameters and effect specs (canonical JSON),
- the package version and the SHA-256 of the package's Python source
  (:func:`code_digest`: with an editable install, editing the code between
  two sweeps must not bring back results of the old code). Modules that
  cannot change a run's scores are left out (:data:`NOT_RUN_CODE`: studies,
  plots, diagnostics, synthetic areas, the run engine's bookkeeping), so
  editing them keeps the cache.

So editing any input, parameter, effect or the code, or upgrading the package,
gives new keys, and a repeated sweep finds every run it has already done. Entries are
written atomically (:func:`landlab_dipm.io.atomic_path`); an unreadable or
foreign entry counts as missing and is run again.
"""

import hashlib
import json
import math
from pathlib import Path

from .io import atomic_path, load_config
from .manifest import sha256_file as file_sha256

__all__ = [
    "CACHE_FORMAT",
    "NOT_RUN_CODE",
    "RunCache",
    "area_input_files",
    "canonical_json",
    "code_digest",
    "file_sha256",
    "input_hashes",
    "run_key",
]

#: Version of the entry layout; part of every key.
CACHE_FORMAT = 1

#: Parts of the package that a run (load, simulate, score) never executes;
#: :func:`code_digest` skips them. Anything else counts, new modules included.
NOT_RUN_CODE = (
    "study.py",
    "study_cache.py",
    "study_grid.py",
    "study_search.py",
    "engine.py",
    "probability.py",
    "ensemble.py",
    "plotting.py",
    "charts.py",
    "figures.py",
    "postprocess.py",
    "verification.py",
    "synthetic/",
    "manifest.py",
    "diagnostics/",
)

_SHAPEFILE_PARTS = (".shx", ".dbf", ".prj", ".cpg", ".qix", ".sbn", ".sbx")
_SIDECAR_SUFFIXES = (".aux.xml", ".ovr", ".msk")


def code_digest(package_dir=None):
    """SHA-256 of the ``*.py`` files of the package that runs execute.

    Names and bytes of every module but those of :data:`NOT_RUN_CODE`.

    Examples
    --------
    >>> len(code_digest())
    64
    """
    root = Path(__file__).resolve().parent if package_dir is None else Path(package_dir)
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        name = path.relative_to(root).as_posix()
        if "__pycache__" in path.parts or name.startswith(NOT_RUN_CODE):
            continue
        digest.update(name.encode() + b"\0")
        digest.update(file_sha256(path).encode())
    return digest.hexdigest()


def _with_side_files(path):
    path = Path(path)
    files = [path]
    if path.suffix.lower() == ".shp":
        files += [path.with_suffix(s) for s in _SHAPEFILE_PARTS]
    files += [Path(f"{path}{s}") for s in _SIDECAR_SUFFIXES]
    return [p for p in files if p.is_file()]


def area_input_files(folder, *, allow_outside=False):
    """Every file a run of the area reads, by its name relative to the folder.

    Parameters
    ----------
    folder : path-like
        The area folder (validated with :func:`~landlab_dipm.io.load_config`).
    allow_outside : bool, optional
        As for :func:`~landlab_dipm.io.load_area`.

    Returns
    -------
    dict of str to pathlib.Path
        Sorted by name; ``area.toml`` included.
    """
    config = load_config(folder, allow_outside=allow_outside)
    paths = [config.root / "area.toml", config.dem, config.failures]
    if config.observed is not None:
        paths.append(config.observed)
    paths += [spec.path for spec in config.covariates.values()]
    files = {}
    for path in paths:
        for p in _with_side_files(path):
            files[config.relative(p)] = p
    return dict(sorted(files.items()))


def input_hashes(folder, *, allow_outside=False):
    """``{relative name: sha256}`` of :func:`area_input_files`."""
    files = area_input_files(folder, allow_outside=allow_outside)
    return {name: file_sha256(path) for name, path in files.items()}


def _canonical(value):
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int | float):
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{value} cannot be part of a cache key")
        return value
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    raise TypeError(f"{type(value).__name__} cannot be part of a cache key")


def canonical_json(value):
    """Compact JSON with sorted keys and every number as a float.

    ``2`` and ``2.0`` give the same text, so they give the same key.

    Examples
    --------
    >>> canonical_json({"b": 2, "a": [0.1, "x"]})
    '{"a":[0.1,"x"],"b":2.0}'
    """
    return json.dumps(
        _canonical(value), sort_keys=True, separators=(",", ":"), allow_nan=False
    )


def run_key(hashes, params, effects, version, code=""):
    """The cache key (64 hex digits) of one run.

    Parameters
    ----------
    hashes : dict of str to str
        :func:`input_hashes` of the area.
    params : dict
        Model parameters given to the run.
    effects : sequence of str
        Effect specs, in order.
    version : str
        Package version.
    code : str, optional
        :func:`code_digest`.

    Examples
    --------
    >>> a = run_key({"area.toml": "00"}, {"manning_n": 0.1}, (), "0.1.0")
    >>> a == run_key({"area.toml": "00"}, {"manning_n": 0.1}, [], "0.1.0")
    True
    >>> a == run_key({"area.toml": "00"}, {"manning_n": 0.1}, (), "0.2.0")
    False
    """
    text = canonical_json(
        {
            "format": CACHE_FORMAT,
            "inputs": dict(hashes),
            "params": dict(params),
            "effects": list(effects),
            "version": str(version),
            "code": str(code),
        }
    )
    return hashlib.sha256(text.encode()).hexdigest()


class RunCache:
    """A folder of run results, ``<key>.json`` each.

    Parameters
    ----------
    folder : path-like
        Created on the first :meth:`put`.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     cache = RunCache(tmp)
    ...     key = "ab" * 32
    ...     print(cache.get(key))
    ...     cache.put(key, {"accuracy_index": 66.0})
    ...     cache.get(key)["accuracy_index"], len(cache)
    None
    (66.0, 1)
    """

    def __init__(self, folder):
        self.folder = Path(folder)

    def path(self, key):
        """File of the entry ``key``."""
        if len(key) != 64 or any(c not in "0123456789abcdef" for c in key):
            raise ValueError(f"{key!r} is not a cache key (64 lower-case hex digits)")
        return self.folder / f"{key}.json"

    def get(self, key):
        """The stored result of ``key``, or ``None`` (missing or unreadable)."""
        try:
            entry = json.loads(self.path(key).read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(entry, dict) or entry.get("key") != key:
            return None
        result = entry.get("result")
        return result if isinstance(result, dict) else None

    def put(self, key, result, **info):
        """Store ``result`` (a JSON-able dict) under ``key``, atomically.

        ``info`` (e.g. area, parameters) is stored beside it for people who
        read the folder; :meth:`get` returns only ``result``.
        """
        entry = {"key": key, **info, "result": result}
        text = json.dumps(entry, indent=1, allow_nan=False)
        with atomic_path(self.path(key)) as tmp:
            Path(tmp).write_text(text)

    def __len__(self):
        if not self.folder.is_dir():
            return 0
        return sum(1 for _ in self.folder.glob("*.json"))
