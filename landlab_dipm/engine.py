"""The run engine: one run (:func:`evaluate`) and the :class:`Executor` of many.

Sweeps (:mod:`landlab_dipm.study`), the discovery loop and the comparison
(:mod:`landlab_dipm.diagnostics`) all run the model through here:

- :func:`evaluate` loads an area (kept per process while its files are
  unchanged), simulates, scores and returns plain JSON-able data; ``detail``
  says how much: ``"scores"`` (a sweep's), ``"masks"`` (also the packed
  footprint, for probability maps) or ``"diagnostics"`` (also every failure's
  scores, the simulated nodes and the footprints, with the DEM-derived
  covariates an effect asks for). It writes nothing and gives the same result
  wherever it runs, so it can be shipped to a ``dask.distributed`` worker.
- :class:`Executor` runs many jobs (:class:`Job`): those found in their run cache
  (:class:`~landlab_dipm.study_cache.RunCache`) first, then each distinct key
  once, in this process or on a Dask client, storing every result as it
  arrives; when the consumer stops early or a run fails, the runs still
  pending are cancelled.

:func:`tidy` and :func:`tidy_params` round numbers to 12 significant digits so
equal parameters give equal cache keys.
"""

import copy
import functools
import time
from dataclasses import dataclass, field
from pathlib import Path

from .threads import numba_threads  # re-exported: its home was here

__all__ = [
    "DETAILS",
    "Executor",
    "Job",
    "derived_covariates",
    "evaluate",
    "loaded_area",
    "numba_threads",
    "tidy",
    "tidy_params",
]

#: What :func:`evaluate` may return, least first.
DETAILS = ("scores", "masks", "diagnostics")

_SIGNIFICANT = 12

#: Per-failure keys of a ``"diagnostics"`` result.
PER_FAILURE_KEYS = (
    "failure_id",
    "tp",
    "fp",
    "fn",
    "source_cells",
    "simulated_cells",
    "observed_cells",
    "simulated_runout_m",
    "observed_runout_m",
    "runout_error_m",
    "shares_zone_with",
)


def tidy(value):
    """``value`` rounded to 12 significant digits (0.1, not 0.1000000000001).

    Examples
    --------
    >>> tidy(0.1 + 1e-17), tidy(6)
    (0.1, 6.0)
    """
    return float(f"{float(value):.{_SIGNIFICANT}g}")


def tidy_params(params):
    """Parameters rounded by :func:`tidy` (booleans, ``None`` and text kept).

    Examples
    --------
    >>> tidy_params({"manning_n": 0.1 + 1e-17, "critical_angle_deg": 6})
    {'manning_n': 0.1, 'critical_angle_deg': 6.0}
    """
    out = {}
    for key, value in params.items():
        if isinstance(value, bool) or value is None or isinstance(value, str):
            out[key] = value
        else:
            out[key] = tidy(value)
    return out


# ------------------------------------------------------------ loading


def _stamp(path, allow_outside):
    from .study_cache import area_input_files

    files = area_input_files(path, allow_outside=allow_outside)
    out = []
    for name, p in files.items():
        st = p.stat()
        out.append((name, st.st_mtime_ns, st.st_size))
    return tuple(out)


@functools.lru_cache(maxsize=4)
def _load(path, allow_outside, stamp):
    from .io import load_area

    return load_area(path, allow_outside=allow_outside)


@functools.lru_cache(maxsize=4)
def _derived(path, allow_outside, stamp):
    from .diagnostics.terrain import dem_covariates

    area = _load(path, allow_outside, stamp)
    z = area.grid.at_node["topographic__elevation"]
    return dem_covariates(z, area.geo.shape, area.geo.dx)


def loaded_area(area_path, *, allow_outside=False):
    """The loaded area of ``area_path``, kept per process (a few areas, keyed
    by path and the modification times and sizes of its files). Shared: copy
    it before changing it."""
    path = str(Path(area_path).resolve())
    return _load(path, allow_outside, _stamp(path, allow_outside))


def derived_covariates(area_path, *, allow_outside=False):
    """The DEM-derived covariates (:mod:`~landlab_dipm.diagnostics.terrain`)
    of ``area_path``, kept per process like :func:`loaded_area`."""
    path = str(Path(area_path).resolve())
    return _derived(path, allow_outside, _stamp(path, allow_outside))


def _add_derived(area, area_path, allow_outside, effects):
    """Put the DEM-derived covariates the effects read on the (copied) grid."""
    from .diagnostics.terrain import DERIVED_COVARIATES

    derived = None
    for effect in effects:
        for name in effect.requires:
            short = name.removeprefix("covariate__")
            if name in area.grid.at_node or short not in DERIVED_COVARIATES:
                continue
            if derived is None:
                derived = derived_covariates(area_path, allow_outside=allow_outside)
            area.grid.add_field(name, derived[short].copy(), at="node")


# ---------------------------------------------------------------- a run


def evaluate(
    area_path,
    params,
    effects=(),
    *,
    detail="scores",
    allow_outside=False,
    threads=None,
):
    """One run: load the area, simulate, score. Writes nothing.

    Every run works on its own copy of the loaded area (:func:`loaded_area`),
    so runs do not see each other.

    Parameters
    ----------
    area_path : str or path-like
        The area folder (it needs an observed area).
    params : dict
        Model parameters over the defaults and the area's ``[dipm]`` table.
    effects : sequence of str
        Effect specs (:func:`~landlab_dipm.effects.registry.make_effect`).
    detail : {"scores", "masks", "diagnostics"}
        How much of the run to return (see below).
    allow_outside : bool, optional
        As for :func:`~landlab_dipm.io.load_area`.
    threads : int, optional
        Numba threads for this run (1 on a cluster worker, where every core
        runs a task); all by default. Results do not depend on it.

    Returns
    -------
    dict
        ``"scores"``: ``tp, fp, fn, tn, accuracy_index, precision, recall,
        f1, kappa``, the run's ``parameters`` (all of them, resolved),
        ``simulated_time_s``, ``steps``, ``at_rest`` and ``run_time_s`` (wall
        clock, the only value that changes from run to run). ``"masks"``:
        the same and ``masks``, the cells reached and deposited on, packed
        (:func:`~landlab_dipm.masks.run_masks`). ``"diagnostics"``: ``tp, fp,
        fn, tn, accuracy_index``, ``parameters``, ``effects``,
        ``per_failure`` (per failure: :data:`PER_FAILURE_KEYS`),
        ``simulated`` and ``footprints`` (``{failure id: nodes}``) as
        run-length codes (:func:`~landlab_dipm.diagnostics.runs.
        encode_nodes`), ``steps``, ``simulated_time_s``, ``at_rest``,
        ``outflow_volume_m3``, ``run_time_s``; an effect may read a
        DEM-derived covariate the area does not ship.
    """
    from .effects.registry import make_effect
    from .workflow import model_parameters, score, simulate

    if detail not in DETAILS:
        raise ValueError(f"detail must be one of {DETAILS}, got {detail!r}")
    t0 = time.perf_counter()
    area = copy.deepcopy(loaded_area(area_path, allow_outside=allow_outside))
    p = model_parameters(area, **params)
    built = [make_effect(spec) for spec in effects]
    if detail == "diagnostics":
        _add_derived(area, area_path, allow_outside, built)
    with numba_threads(threads):
        dipm = simulate(area, p, built)
    summary, _ = score(area, dipm, p)
    if summary is None:
        raise ValueError(f"{area.name}: no observed area to score against")
    if detail == "diagnostics":
        out = _diagnostics_result(area, dipm, summary, effects)
    else:
        out = _scores_result(area, dipm, summary, masks=detail == "masks")
    out["run_time_s"] = time.perf_counter() - t0
    return out


def _scores_result(area, dipm, summary, *, masks):
    out = {
        **summary["confusion"],
        **{k: summary[k] for k in ("accuracy_index", "precision", "recall", "f1")},
        "kappa": summary["kappa"],
        "parameters": summary["parameters"],
        "simulated_time_s": float(dipm.time),
        "steps": int(dipm.n_steps),
        "at_rest": bool(dipm.at_rest),
    }
    if masks:
        from .masks import run_masks

        out["masks"] = run_masks(area, dipm)
    return out


def _diagnostics_result(area, dipm, summary, effects):
    import numpy as np

    from .diagnostics.runs import encode_nodes
    from .workflow import simulated_affected

    sim = simulated_affected(area, dipm)
    per = [{k: row[k] for k in PER_FAILURE_KEYS} for row in summary["per_failure"]]
    return {
        **summary["confusion"],
        "accuracy_index": summary["accuracy_index"],
        "parameters": summary["parameters"],
        "effects": list(effects),
        "per_failure": per,
        "simulated": encode_nodes(np.flatnonzero(sim)),
        "footprints": {str(k): encode_nodes(v) for k, v in dipm.footprints().items()},
        "steps": int(dipm.n_steps),
        "simulated_time_s": float(dipm.time),
        "at_rest": bool(dipm.at_rest),
        "outflow_volume_m3": float(dipm.outflow_volume),
    }


# ------------------------------------------------------------- many runs


@dataclass(frozen=True)
class Job:
    """One run to do: its key, its inputs and where its result is kept.

    Attributes
    ----------
    key : str
        Cache key (:func:`~landlab_dipm.study_cache.run_key`); jobs of one key
        are run once.
    area_path : str
    params : dict
    effects : tuple of str
    allow_outside : bool
    cache : RunCache or None
        Where the result is looked up and stored (``None``: nowhere).
    info : dict
        Stored beside the result (:meth:`~landlab_dipm.study_cache.RunCache.
        put`).
    tag : object
        Anything the caller wants back with the result (e.g. a grid index).
    """

    key: str
    area_path: str
    params: dict
    effects: tuple = ()
    allow_outside: bool = False
    cache: object = None
    info: dict = field(default_factory=dict)
    tag: object = None


class Executor:
    """Runs jobs through their caches, here or on a Dask client.

    Parameters
    ----------
    client : distributed.Client, optional
        Run there (one numba thread per task unless ``threads`` says
        otherwise); serially in this process without one.
    threads : int, optional
        Numba threads of each run (see :func:`evaluate`).
    detail : str
        The :func:`evaluate` detail of every run; a cached ``"masks"``
        result without masks counts as missing.
    """

    def __init__(self, *, client=None, threads=None, detail="scores"):
        if detail not in DETAILS:
            raise ValueError(f"detail must be one of {DETAILS}, got {detail!r}")
        self.client = client
        self.threads = threads
        self.detail = detail

    def cached(self, job):
        """The usable cached result of ``job``, or ``None``."""
        if job.cache is None:
            return None
        result = job.cache.get(job.key)
        if result is None or (self.detail == "masks" and "masks" not in result):
            return None
        return result

    def split(self, jobs):
        """``(found, todo)``: ``[(job, cached result)]`` and the jobs to run."""
        found, todo = [], []
        for job in jobs:
            result = self.cached(job)
            if result is None:
                todo.append(job)
            else:
                found.append((job, result))
        return found, todo

    def iter_results(self, jobs):
        """Yield ``(job, result, cached)``: cached jobs first, then as runs end."""
        found, todo = self.split(jobs)
        for job, result in found:
            yield job, result, True
        for job, result in self.compute(todo):
            yield job, result, False

    def compute(self, jobs):
        """Run ``jobs`` (each key once) and yield ``(job, result)`` for every
        job as its run ends, its result stored in the job's cache first."""
        by_key = {}
        for job in jobs:
            by_key.setdefault(job.key, []).append(job)
        for key, result in self._results([same[0] for same in by_key.values()]):
            for job in by_key[key]:
                if job.cache is not None:
                    job.cache.put(job.key, result, **job.info)
                yield job, result

    def _results(self, jobs):
        """``(key, result)`` of each job, as they end."""
        if self.client is None:
            for job in jobs:
                args, kwargs = self._call(job, self.threads)
                yield job.key, evaluate(*args, **kwargs)
            return
        from distributed import as_completed

        threads = 1 if self.threads is None else self.threads
        keys, futures = {}, []
        for job in jobs:
            args, kwargs = self._call(job, threads)
            fut = self.client.submit(
                evaluate, *args, **kwargs, key=f"dipm-{self.detail}-{job.key}"
            )
            keys[fut.key] = job.key
            futures.append(fut)
        pending = set(futures)
        try:
            for fut in as_completed(futures):
                pending.discard(fut)
                result = fut.result()
                yield keys[fut.key], result
                fut.release()
        finally:
            if pending:
                self.client.cancel(list(pending))

    def _call(self, job, threads):
        """The arguments of :func:`evaluate` for ``job``."""
        args = (job.area_path, job.params, job.effects)
        kwargs = {
            "detail": self.detail,
            "allow_outside": job.allow_outside,
            "threads": threads,
        }
        return args, kwargs
