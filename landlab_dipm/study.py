"""Parameter studies: sweeps and calibration of (n, i_cr) and effect parameters.

A **run** is :func:`evaluate`: load an area, simulate, score, return the
scores; it writes nothing and gives the same scores for the same inputs
wherever it runs (serially, or as a ``dask.distributed`` task on any worker).
Its arguments are plain data (the area *path*, a dict of model parameters,
effect specs as strings), so it can be shipped to a cluster.

A :class:`ParameterGrid` holds the values of each swept dimension (model
parameters such as ``manning_n``, ``critical_angle_deg``, and effect
parameters ``NAME.PARAM``); a :class:`Sweep` runs a grid over one or more
areas, caches every run on disk (:mod:`landlab_dipm.study_cache`), and writes
per area ``sweep.csv``, a Fig. 4-style heat map ``sweep.png`` and
``calibration.json``; over several areas, the same for the mean accuracy in
``joint/``. :func:`refine_search` finds the grid's best without running the
whole grid.

**Near-best ranges.** The paper reports ranges, not a single best: Tomisato
``n`` 0.05-0.15 and ``i_cr`` 5-10 degrees with accuracies of 63-69 %. Here the
near-best set is every grid point whose accuracy index is within ``margin``
points (default 2) of the best, and the ranges are the smallest and largest
value of each parameter over that set (:func:`calibrate`). The set need not be
a rectangle: the ranges bound it.
"""

import copy
import csv
import functools
import io
import itertools
import json
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .study_cache import (
    RunCache,
    area_input_files,
    code_digest,
    input_hashes,
    run_key,
)

__all__ = [
    "DEFAULT_RANGES",
    "ParameterGrid",
    "Run",
    "StudyArea",
    "Sweep",
    "calibrate",
    "evaluate",
    "iter_results",
    "local_cluster",
    "numba_threads",
    "parse_values",
    "point_inputs",
    "refine_search",
    "refine_steps",
    "study_area",
]

#: Default sweep of the CLI: the paper's Fig. 4 axes.
DEFAULT_RANGES = {"manning_n": "0.03:0.3:8", "critical_angle_deg": "2:12:6"}

#: Scores a run returns (besides its parameters and timings).
SCORE_KEYS = ("tp", "fp", "fn", "tn", "accuracy_index", "precision", "recall", "f1")
_CSV_TAIL = (
    *SCORE_KEYS,
    "kappa",
    "simulated_time_s",
    "steps",
    "at_rest",
    "run_time_s",
    "key",
)
_SIGNIFICANT = 12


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


def _tidy(value):
    """``value`` rounded to 12 significant digits (0.1, not 0.1000000000001)."""
    return float(f"{float(value):.{_SIGNIFICANT}g}")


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
    values = sorted(_tidy(v) for v in values)
    if not values:
        raise ValueError(f"{name}: no values")
    if len(set(values)) != len(values):
        raise ValueError(f"{name}: {whole!r} repeats a value")
    return tuple(values)


# ----------------------------------------------------------------- grids


def _effect_tools():
    # imported when needed: the registry loads every built-in effect
    from .effects.registry import effect_to_spec, make_effect

    return make_effect, effect_to_spec


def _with_params(effect, overrides):
    """The spec of ``effect`` with some parameters replaced (validated)."""
    make_effect, effect_to_spec = _effect_tools()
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
        >>> g.run_inputs((0, 1))[1][0].split(",")[4]
        'reduction=0.5'
        >>> ParameterGrid.from_ranges({"manning_n": "-0.1,0.1"})
        Traceback (most recent call last):
        ...
        ValueError: manning_n must be > 0, got -0.1
        """
        from .parameters import check
        from .workflow import MODEL_PARAMETERS

        make_effect, effect_to_spec = _effect_tools()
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
    make_effect, _ = _effect_tools()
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


# ----------------------------------------------------------------- areas


@dataclass(frozen=True)
class StudyArea:
    """An area folder checked for a study, with the hashes of its inputs."""

    name: str
    path: str
    hashes: dict
    covariates: tuple
    allow_outside: bool = False


def study_area(name_or_path, *, samples_dir=None, allow_outside=False):
    """Check an area for a study (it needs an observed area) and hash its inputs.

    Raises
    ------
    AreaError
        The area cannot be found or its ``area.toml`` is invalid, or it has no
        observed area to score against.
    """
    from .io import AreaError, default_samples_dir, load_config, resolve_area

    samples_dir = default_samples_dir() if samples_dir is None else samples_dir
    folder = resolve_area(name_or_path, samples_dir)
    config = load_config(folder, allow_outside=allow_outside)
    if config.observed is None:
        raise AreaError(
            "area.toml", f"area {config.name!r} has no observed area to score against"
        )
    return StudyArea(
        name=config.name,
        path=str(folder),
        hashes=input_hashes(folder, allow_outside=allow_outside),
        covariates=tuple(sorted(config.covariates)),
        allow_outside=allow_outside,
    )


# ------------------------------------------------------------------ runs


def _stamp(path, allow_outside):
    files = area_input_files(path, allow_outside=allow_outside)
    out = []
    for name, p in files.items():
        st = p.stat()
        out.append((name, st.st_mtime_ns, st.st_size))
    return tuple(out)


@contextmanager
def numba_threads(threads):
    """Run the block with ``threads`` numba threads (``None``: leave as is).

    Capped at ``NUMBA_NUM_THREADS``; the previous count is restored after.
    """
    if threads is None:
        yield
        return
    import numba

    old = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(old)


@functools.lru_cache(maxsize=4)
def _load(path, allow_outside, stamp):
    """The loaded area of ``path``, kept per process while its files are unchanged."""
    from .io import load_area

    return load_area(path, allow_outside=allow_outside)


def evaluate(
    area_path,
    params,
    effects_specs=(),
    *,
    allow_outside=False,
    threads=None,
    masks=False,
):
    """One run: load the area, simulate, score. Writes nothing.

    The loaded area is kept per process (a few areas, keyed by path and the
    modification times and sizes of its files), and every run works on its own
    copy, so runs do not see each other.

    Parameters
    ----------
    area_path : str or path-like
        The area folder.
    params : dict
        Model parameters over the defaults and the area's ``[dipm]`` table.
    effects_specs : sequence of str
        Effect specs (:func:`~landlab_dipm.effects.registry.make_effect`).
    allow_outside : bool, optional
        As for :func:`~landlab_dipm.io.load_area`.
    threads : int, optional
        Numba threads for this run (1 on a cluster worker, where every core
        runs a task); all by default. Results do not depend on it.
    masks : bool, optional
        Also return the cells the run reached and deposited on, packed
        (:func:`~landlab_dipm.masks.run_masks`), for probability maps.

    Returns
    -------
    dict
        ``tp, fp, fn, tn, accuracy_index, precision, recall, f1, kappa``, the
        run's ``parameters`` (all of them, resolved), ``simulated_time_s``,
        ``steps``, ``at_rest`` and ``run_time_s`` (wall clock, the only value
        that changes from run to run); with ``masks``, ``masks`` too.
    """
    from .effects.registry import make_effect
    from .workflow import model_parameters, score, simulate

    t0 = time.perf_counter()
    path = str(Path(area_path).resolve())
    area = copy.deepcopy(_load(path, allow_outside, _stamp(path, allow_outside)))
    p = model_parameters(area, **params)
    effects = [make_effect(spec) for spec in effects_specs]
    with numba_threads(threads):
        dipm = simulate(area, p, effects)
    summary, _ = score(area, dipm, p)
    if summary is None:
        raise ValueError(f"{area.name}: no observed area to score against")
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
    out["run_time_s"] = time.perf_counter() - t0
    return out


@dataclass(frozen=True)
class Run:
    """One point of a sweep on one area."""

    area: StudyArea
    index: tuple
    params: dict
    effects: tuple
    key: str


def iter_results(runs, *, client=None, threads=None, masks=False):
    """Run ``runs`` and yield ``(run, result)`` as each finishes.

    Serially in this process without ``client``; else as tasks of the
    ``dask.distributed`` client, in the order they finish (each task uses
    one numba thread unless ``threads`` says otherwise). Runs of one key are
    run once. If a run fails, the remaining tasks are cancelled and the
    error is raised. With ``masks``, results carry the run's masks
    (:func:`evaluate`).
    """
    runs = list({run.key: run for run in runs}.values())
    if client is None:
        for run in runs:
            yield (
                run,
                evaluate(
                    run.area.path,
                    run.params,
                    run.effects,
                    allow_outside=run.area.allow_outside,
                    threads=threads,
                    masks=masks,
                ),
            )
        return
    from distributed import as_completed

    by_key = {}
    futures = []
    for run in runs:
        fut = client.submit(
            evaluate,
            run.area.path,
            run.params,
            run.effects,
            allow_outside=run.area.allow_outside,
            threads=1 if threads is None else threads,
            masks=masks,
            key=f"dipm-evaluate{'-masks' if masks else ''}-{run.key}",
        )
        by_key[fut.key] = run
        futures.append(fut)
    pending = set(futures)
    try:
        for fut in as_completed(futures):
            pending.discard(fut)
            result = fut.result()
            yield by_key[fut.key], result
            fut.release()
    finally:
        if pending:
            client.cancel(list(pending))


#: How many workers may die while running one task before the scheduler gives
#: it up (dask's ``distributed.scheduler.allowed-failures``, 3 by default).
ALLOWED_FAILURES = 10


def local_cluster(n_workers=None, *, host="127.0.0.1", **kwargs):
    """A ``dask.distributed.LocalCluster`` the way sweeps use it.

    One single-threaded worker process per core (or ``n_workers``), listening
    on ``host`` (loopback by default), no dashboard (its plain HTTP server
    takes a free port instead of 8787), tasks rescheduled after up to
    :data:`ALLOWED_FAILURES` lost workers, and the cluster's own logs kept
    to CRITICAL: a heartbeat missed while the main process is busy is
    retried by the worker, and a lost worker reaches the caller as an
    exception. ``kwargs`` go to ``LocalCluster``.
    """
    import logging
    import os

    from distributed import LocalCluster

    scheduler_kwargs = {
        "allowed_failures": ALLOWED_FAILURES,
        "dashboard_address": f"{host}:0",
        **kwargs.pop("scheduler_kwargs", {}),
    }
    return LocalCluster(
        n_workers=n_workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        host=host,
        dashboard_address=None,
        scheduler_kwargs=scheduler_kwargs,
        **{"silence_logs": logging.CRITICAL, **kwargs},
    )


# ------------------------------------------------------------ calibration


def _accuracy(result):
    value = None if result is None else result.get("accuracy_index")
    return math.nan if value is None else float(value)


def at_rest(result):
    """False for a run that ended at ``max_time`` still moving.

    Such a run's map is a snapshot of a moving flow, not a runout: it is shown
    but never counted as calibrated or near-best.

    Examples
    --------
    >>> at_rest({"at_rest": False}), at_rest({"at_rest": True}), at_rest({})
    (False, True, True)
    """
    return result is None or result.get("at_rest", True) is not False


def _counted(result):
    """The accuracy a calibration counts: NaN for a run not at rest."""
    return _accuracy(result) if at_rest(result) else math.nan


def calibrate(points, accuracy, margin=2.0):
    """Best point and near-best ranges of a set of scored grid points.

    Parameters
    ----------
    points : sequence of dict
        ``{dimension: value}`` of each point, in grid order (ties of the best
        go to the first).
    accuracy : sequence of float
        Accuracy index of each point (NaN: not scored).
    margin : float
        Points within ``margin`` accuracy points of the best are near-best.

    Returns
    -------
    dict
        ``{"best": {dimension: value, ..., "accuracy_index"}, "near_best_ranges":
        {dimension: [lo, hi], ..., "margin"}, "near_best_points", "runs"}``.

    Examples
    --------
    >>> pts = [{"manning_n": n, "critical_angle_deg": a}
    ...        for n in (0.05, 0.1, 0.15) for a in (5.0, 10.0)]
    >>> c = calibrate(pts, [60.0, 61.0, 66.0, 65.0, 64.5, 50.0], margin=2.0)
    >>> c["best"]
    {'manning_n': 0.1, 'critical_angle_deg': 5.0, 'accuracy_index': 66.0}
    >>> c["near_best_ranges"]
    {'manning_n': [0.1, 0.15], 'critical_angle_deg': [5.0, 10.0], 'margin': 2.0}
    """
    if not margin >= 0:
        raise ValueError(f"margin must be >= 0 accuracy points, got {margin}")
    acc = np.asarray(accuracy, dtype=float)
    if len(points) != acc.size:
        raise ValueError(f"{len(points)} points but {acc.size} accuracies")
    if not np.isfinite(acc).any():
        raise ValueError("no point has an accuracy index")
    ibest = int(np.nanargmax(acc))
    best_acc = float(acc[ibest])
    near = [p for p, a in zip(points, acc, strict=True) if a >= best_acc - margin]
    ranges = {
        name: [min(p[name] for p in near), max(p[name] for p in near)]
        for name in points[ibest]
    }
    return {
        "best": {**points[ibest], "accuracy_index": best_acc},
        "near_best_ranges": {**ranges, "margin": float(margin)},
        "near_best_points": len(near),
        "runs": int(np.isfinite(acc).sum()),
    }


# ---------------------------------------------------------------- search


def _coarse_levels(k):
    """Both ends and the middle of ``range(k)`` (all of it when ``k <= 3``)."""
    if k <= 3:
        return list(range(k))
    return sorted({0, round((k - 1) / 2), k - 1})


def _neighbours(point, shape):
    out = []
    for d in range(len(shape)):
        for sign in (-1, 1):
            q = list(point)
            q[d] += sign
            if 0 <= q[d] < shape[d]:
                out.append(tuple(q))
    return out


def _predict(values, candidates, shape):
    """Cubic RBF fit (with a linear trend) of ``values``, at ``candidates``."""
    from scipy.interpolate import RBFInterpolator

    dims = [d for d, k in enumerate(shape) if k > 1]
    scale = np.array([shape[d] - 1 for d in dims], dtype=float)
    points = list(values)
    y = np.array([values[p] for p in points])
    finite = np.isfinite(y)
    y[~finite] = y[finite].min() if finite.any() else 0.0
    x = np.array([[p[d] for d in dims] for p in points], dtype=float) / scale
    xc = np.array([[p[d] for d in dims] for p in candidates], dtype=float) / scale
    try:
        return RBFInterpolator(x, y, kernel="cubic", degree=1)(xc)
    except (ValueError, np.linalg.LinAlgError):
        # too few or degenerate points: prefer the candidates nearest the best
        top = max(values, key=values.get)
        best = np.array([top[d] for d in dims], dtype=float)
        return -np.abs(xc * scale - best).sum(axis=1)


def coarse_design(shape):
    """First stage of :func:`refine_steps`: the points run before any fit.

    Up to two dimensions, every combination of both ends and the middle of
    each (``3**D`` points). Beyond two (a third parameter such as ``k0``),
    that 3 x 3 design of the first two at the middle of the others, plus
    both ends of each other dimension at the centre: ``9 + 2 (D - 2)``
    points, so a third dimension adds two coarse runs, not eighteen.

    Examples
    --------
    >>> len(coarse_design((8, 6))), len(coarse_design((8, 6, 3)))
    (9, 11)
    """
    if len(shape) <= 2:
        return list(itertools.product(*(_coarse_levels(k) for k in shape)))
    mid = [round((k - 1) / 2) for k in shape]
    head = itertools.product(*(_coarse_levels(k) for k in shape[:2]))
    out = [(*p, *mid[2:]) for p in head]
    for d in range(2, len(shape)):
        for level in _coarse_levels(shape[d]):
            q = list(mid)
            q[d] = level
            if tuple(q) not in out:
                out.append(tuple(q))
    return out


def default_budget(shape):
    """Runs :func:`refine_steps` may spend when no budget is given.

    A third of the grid, at least the coarse design, for up to two
    dimensions; beyond two, 1.5 times the budget of the grid of the first
    two: a search that also fits ``k0`` costs at most 1.5 times the search
    over ``(n, i_cr)`` alone.

    Examples
    --------
    >>> default_budget((8, 6)), default_budget((8, 6, 3))
    (16, 24)
    """
    shape = tuple(shape)
    if len(shape) <= 2:
        return max(len(coarse_design(shape)), math.prod(shape) // 3)
    return max(len(coarse_design(shape)), (3 * default_budget(shape[:2])) // 2)


def bracketing(dims, best):
    """Where the best point of a grid sits on an edge of a dimension.

    Parameters
    ----------
    dims : sequence of (str, sequence of float)
        The grid's dimensions.
    best : dict
        ``{dimension: value}`` of the best point.

    Returns
    -------
    dict
        ``{dimension: "low" | "high"}`` for each dimension of more than one
        value whose best value is its smallest or largest: the optimum may lie
        beyond the grid there (empty when it is bracketed).

    Examples
    --------
    >>> bracketing([("manning_n", (0.1, 0.2, 0.3)), ("k0", (0.5,))],
    ...            {"manning_n": 0.3, "k0": 0.5})
    {'manning_n': 'high'}
    """
    out = {}
    for name, values in dims:
        values = sorted(values)
        if len(values) < 2 or name not in best:
            continue
        if best[name] == values[0]:
            out[name] = "low"
        elif best[name] == values[-1]:
            out[name] = "high"
    return out


def refine_search(shape, objective, *, budget=None, batch=2, patience=3):
    """Maximise ``objective`` over the index grid ``shape`` without visiting it all.

    Successive refinement guided by a smooth fit of the scores:

    1. a coarse grid of both ends and the middle of every dimension
       (``3**D`` points);
    2. then, stage after stage, a cubic radial-basis-function fit (with a
       linear trend, :class:`scipy.interpolate.RBFInterpolator`) of every score
       so far, and the ``batch`` unvisited points where it predicts the highest
       scores are run next, so the stages close in on the best region (or on a
       better region the fit expects elsewhere);
    3. until ``budget`` points are spent, or the best has not improved for
       ``patience`` stages and all its grid neighbours have been run.

    Every step is deterministic (ties go to the first point in grid order).

    Parameters
    ----------
    shape : tuple of int
        Values per dimension.
    objective : callable
        ``objective(list of index tuples) -> list of float``, called once per
        stage with the stage's new points (so they can run in parallel). NaN
        counts as the worst score.
    budget : int, optional
        Most points to run; default a third of the grid (at least the coarse
        grid).
    batch : int
        New points per stage after the coarse grid.
    patience : int
        Stages without improvement before stopping at a confirmed local best.

    Returns
    -------
    best : tuple of int
    values : dict of tuple to float
        Every point run, with its score.

    Examples
    --------
    >>> f = lambda pts: [-abs(i - 5) - 2 * abs(j - 1) for i, j in pts]
    >>> best, seen = refine_search((8, 6), f)
    >>> best, len(seen) <= 48 // 3
    ((5, 1), True)
    """
    steps = refine_steps(shape, budget=budget, batch=batch, patience=patience)
    points = next(steps)
    while True:
        try:
            points = steps.send(list(objective(points)))
        except StopIteration as done:
            return done.value


def refine_steps(shape, *, budget=None, batch=2, patience=3):
    """:func:`refine_search` as a generator, to drive several searches at once.

    Yields the list of points of each stage and expects their scores back
    through ``send``; returns ``(best, values)`` (in ``StopIteration.value``).
    """
    shape = tuple(int(k) for k in shape)
    if not shape or min(shape) < 1:
        raise ValueError(f"shape must hold counts >= 1, got {shape}")
    if batch < 1 or patience < 0:
        raise ValueError("batch must be >= 1 and patience >= 0")
    coarse = coarse_design(shape)
    if budget is None:
        budget = default_budget(shape)
    values = {}

    def best_point():
        return max(values, key=lambda p: (values[p], tuple(-i for i in p)))

    stage = coarse[:budget]
    stale = 0
    best = None
    while stage:
        scores = yield stage
        for p, v in zip(stage, scores, strict=True):
            v = math.nan if v is None else float(v)
            values[p] = -math.inf if math.isnan(v) else v
        if best is not None:
            stale = 0 if values[best_point()] > values[best] else stale + 1
        best = best_point()
        settled = all(q in values for q in _neighbours(best, shape))
        if len(values) >= budget or (stale >= patience and settled):
            break
        rest = [
            p for p in itertools.product(*(range(k) for k in shape)) if p not in values
        ]
        pred = _predict(values, rest, shape) if rest else []
        order = np.argsort(-np.asarray(pred), kind="stable")
        stage = [rest[i] for i in order[: min(batch, budget - len(values))]]
    return best_point(), values


# ----------------------------------------------------------------- sweeps


class Sweep:
    """A grid over one or more areas, with a run cache and the outputs.

    Parameters
    ----------
    areas : sequence of StudyArea
    grid : ParameterGrid
    out_dir : path-like, optional
        Outputs go to ``out_dir/<area>/`` and ``out_dir/joint/``; by default
        ``outputs/<area>/sweep/`` and ``outputs/joint/sweep/``.
    client : distributed.Client, optional
        Run on this cluster; serially in this process without one.
    threads : int, optional
        Numba threads of each run (see :func:`evaluate`).
    masks : bool, optional
        Keep every run's reached and deposit masks (for probability maps,
        :mod:`landlab_dipm.probability`): a cached run without them is run
        again, with them.
    subfolder : str, optional
        Without ``out_dir``, outputs go to ``outputs/<area>/<subfolder>/``.

    Attributes
    ----------
    results : dict of str to dict
        Per area, ``{index: result}`` of every run done or found in the cache.
    keys : dict of str to dict
        Per area, ``{index: cache key}`` of the same runs.
    cached, ran : int
        Runs found in the cache and runs computed.
    """

    def __init__(
        self,
        areas,
        grid,
        *,
        out_dir=None,
        client=None,
        threads=None,
        masks=False,
        subfolder="sweep",
    ):
        names = [a.name for a in areas]
        if not names:
            raise ValueError("no area to sweep")
        if len(set(names)) != len(names):
            raise ValueError(f"two areas have one name: {names}")
        if len(names) > 1 and "joint" in names:
            raise ValueError("an area named 'joint' clashes with the joint results")
        self.areas = list(areas)
        self.grid = grid
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.client = client
        self.threads = threads
        self.masks = bool(masks)
        self.subfolder = subfolder
        self.results = {a.name: {} for a in self.areas}
        self.keys = {a.name: {} for a in self.areas}
        self._check_folders()
        self.caches = {a.name: RunCache(self.folder(a.name) / "cache") for a in areas}
        self.cached = 0
        self.ran = 0
        self.code = code_digest()
        self._check_effects()

    def _check_folders(self):
        """Every output folder can be written and is no area folder."""
        from .io.outdir import check_output_dir

        names = [a.name for a in self.areas] + (
            ["joint"] if len(self.areas) > 1 else []
        )
        roots = [a.path for a in self.areas]
        for name in names:
            check_output_dir(self.folder(name), areas=roots, content="files")

    def _check_effects(self):
        make_effect, _ = _effect_tools()
        for spec in self.grid.effects:
            effect = make_effect(spec)
            for area in self.areas:
                have = {f"covariate__{c}" for c in area.covariates}
                missing = [f for f in effect.requires if f not in have]
                if missing:
                    raise ValueError(
                        f"effect {effect.name!r} needs {missing} but area "
                        f"{area.name!r} has covariates {list(area.covariates)}"
                    )

    def folder(self, name):
        """Output folder of an area (or of ``"joint"``)."""
        if self.out_dir is None:
            return Path("outputs") / name / self.subfolder
        return self.out_dir / name

    def runs(self, indices=None, areas=None):
        """The :class:`Run` of each area at each index (default: the whole grid,
        every area)."""
        indices = self.grid.indices() if indices is None else indices
        areas = self.areas if areas is None else areas
        out = []
        for index in indices:
            params, effects = self.grid.run_inputs(tuple(index))
            for area in areas:
                key = run_key(area.hashes, params, effects, __version__, self.code)
                out.append(Run(area, tuple(index), params, effects, key))
        return out

    def _cached(self, run):
        result = self.caches[run.area.name].get(run.key)
        if result is None or (self.masks and "masks" not in result):
            return None
        return result

    def missing(self, runs):
        """The runs of ``runs`` that are not in the cache."""
        return [r for r in runs if self._cached(r) is None]

    def iter_runs(self, runs):
        """Yield ``(run, result, cached)``: cached runs first, then as runs finish.

        Every computed result is stored in the cache as it arrives, so an
        interrupted sweep resumes where it stopped.
        """
        todo = []
        for run in runs:
            result = self._cached(run)
            if result is None:
                todo.append(run)
                continue
            self.results[run.area.name][run.index] = result
            self.keys[run.area.name][run.index] = run.key
            self.cached += 1
            yield run, result, True
        by_key = {}
        for run in todo:
            by_key.setdefault(run.key, []).append(run)
        for run, result in iter_results(
            todo, client=self.client, threads=self.threads, masks=self.masks
        ):
            for same in by_key[run.key]:
                self.caches[same.area.name].put(
                    same.key,
                    result,
                    area=same.area.name,
                    params=same.params,
                    effects=list(same.effects),
                    version=__version__,
                )
                self.results[same.area.name][same.index] = result
                self.keys[same.area.name][same.index] = same.key
                self.ran += 1
                yield same, result, False

    def run(self, indices=None, *, areas=None, progress=None):
        """Run the grid (or ``indices``) on every area (or ``areas``).

        ``progress(iterator, total)`` may wrap the iterator of :meth:`iter_runs`
        (e.g. ``lambda it, total: tqdm(it, total=total)``).
        """
        runs = self.runs(indices, areas)
        it = self.iter_runs(runs)
        if progress is not None:
            it = progress(it, len(runs))
        for _ in it:
            pass

    def search(self, *, budget=None, progress=None):
        """Calibrate each area, and the mean over areas, by :func:`refine_search`.

        The searches advance together: each round runs the next stage of every
        search as one batch, so a cluster has the points of all areas to work
        on at once.

        Returns
        -------
        dict of str to int
            Grid points evaluated for each area (and ``"joint"``).
        """
        targets = {a.name: [a] for a in self.areas}
        if len(self.areas) > 1:
            targets["joint"] = self.areas
        searches, asked, counts = {}, {}, {}
        for name in targets:
            searches[name] = refine_steps(self.grid.shape, budget=budget)
            asked[name] = next(searches[name])
        while asked:
            wanted = {}
            for name, points in asked.items():
                for area in targets[name]:
                    for p in points:
                        wanted.setdefault(p, {})[area.name] = area
            runs = []
            for p, areas in wanted.items():
                runs += self.runs([p], areas=list(areas.values()))
            it = self.iter_runs(runs)
            for _ in it if progress is None else progress(it, len(runs)):
                pass
            for name, points in list(asked.items()):
                scores = [
                    float(
                        np.mean(
                            [_counted(self.results[a.name][p]) for a in targets[name]]
                        )
                    )
                    for p in points
                ]
                try:
                    asked[name] = searches[name].send(scores)
                except StopIteration as done:
                    counts[name] = len(done.value[1])
                    del asked[name]
        return counts

    # -- outputs

    def _table(self, name):
        """Scored points of an area in grid order: (index, point, result)."""
        done = self.results[name]
        return [
            (i, self.grid.point(i), done[i]) for i in self.grid.indices() if i in done
        ]

    def _joint(self):
        rows = []
        for i in self.grid.indices():
            accs = [_accuracy(self.results[a.name].get(i)) for a in self.areas]
            if all(math.isfinite(a) for a in accs):
                rows.append((i, self.grid.point(i), accs))
        return rows

    def _moving(self, name):
        """Indices of the runs of ``name`` (any area for "joint") not at rest."""
        names = [a.name for a in self.areas] if name == "joint" else [name]
        return sorted(
            {i for n in names for i, r in self.results[n].items() if not at_rest(r)}
        )

    def calibration(self, name, margin=2.0):
        """:func:`calibrate` of an area's results (or ``"joint"``: the mean).

        Runs that did not come to rest (ended at ``max_time`` still moving)
        are left out of the best point and the near-best ranges, and listed
        under ``not_at_rest``.
        """
        moving = set(self._moving(name))
        if name == "joint":
            rows = self._joint()
            acc = [float(np.mean(a)) for _, _, a in rows]
        else:
            rows = self._table(name)
            acc = [_accuracy(r) for _, _, r in rows]
        if not rows:
            raise ValueError(f"{name}: no scored run")
        acc = [
            math.nan if i in moving else a
            for (i, _, _), a in zip(rows, acc, strict=True)
        ]
        if not any(math.isfinite(a) for a in acc):
            raise ValueError(
                f"{name}: no run came to rest within max_time "
                f"({len(moving)} still moving): raise max_time (area.toml [dipm])"
            )
        out = calibrate([p for _, p, _ in rows], acc, margin)
        out["not_at_rest"] = {
            "count": len(moving),
            "points": [self.grid.point(i) for i in sorted(moving)],
            "note": "runs still moving at max_time: never counted as best or near-best",
        }
        edges = bracketing(self.grid.dims, out["best"])
        out["bracketed"] = not edges
        out["unbracketed"] = edges
        out["area"] = name if name != "joint" else [a.name for a in self.areas]
        out["grid"] = {n: list(v) for n, v in self.grid.dims}
        out["grid_size"] = self.grid.size
        out["effects"] = list(self.grid.effects)
        out["version"] = __version__
        return out

    def best_index(self, name):
        """Index of an area's best run (ties: the first in grid order)."""
        rows = self._table(name)
        acc = np.array([_accuracy(r) for _, _, r in rows])
        if not rows or not np.isfinite(acc).any():
            raise ValueError(f"{name}: no scored run")
        return rows[int(np.nanargmax(acc))][0]

    def write_best(self, name, out_dir=None, *, progress=None):
        """Run an area's best point again and write its full output folder.

        The folder :func:`~landlab_dipm.workflow.run_area` writes (rasters,
        GeoPackage, ``scores.json``, ``map.png``, ``manifest.json``), by
        default ``<area folder>/best``. Returns the
        :class:`~landlab_dipm.workflow.RunResult`.
        """
        from .workflow import run_area

        make_effect, _ = _effect_tools()
        area = next(a for a in self.areas if a.name == name)
        params, specs = self.grid.run_inputs(self.best_index(name))
        out_dir = self.folder(name) / "best" if out_dir is None else Path(out_dir)
        return run_area(
            area.path,
            out_dir=out_dir,
            effects=[make_effect(s) for s in specs],
            progress=progress,
            allow_outside=area.allow_outside,
            **params,
        )

    def csv_text(self, name):
        """The ``sweep.csv`` table of an area, as text."""
        return self._csv(name)

    def write(self, margin=2.0, *, search_counts=None, extra=None):
        """Write ``sweep.csv``, ``sweep.png`` and ``calibration.json`` per area
        (and ``joint/`` with several areas). Returns ``{name: calibration}``.

        ``extra`` (``{name: dict}``) adds keys to an area's calibration."""
        from .io import atomic_path

        out = {}
        names = [a.name for a in self.areas]
        if len(names) > 1:
            names.append("joint")
        for name in names:
            folder = self.folder(name)
            folder.mkdir(parents=True, exist_ok=True)
            cal = self.calibration(name, margin)
            if search_counts is not None:
                cal["search"] = {
                    "method": "refine_search",
                    "runs": search_counts.get(name, cal["runs"]),
                    "grid_size": self.grid.size,
                }
            cal.update((extra or {}).get(name, {}))
            text = self._csv_joint() if name == "joint" else self._csv(name)
            with atomic_path(folder / "sweep.csv") as tmp:
                Path(tmp).write_text(text)
            with atomic_path(folder / "calibration.json") as tmp:
                Path(tmp).write_text(json.dumps(cal, indent=2, allow_nan=False) + "\n")
            self._heatmap(folder / "sweep.png", name, cal)
            out[name] = cal
        return out

    def _csv(self, name):
        rows = self._table(name)
        dims = list(self.grid.names)
        params = []
        for _, _, r in rows:
            params += [k for k in r.get("parameters", {}) if k not in params + dims]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["area", *dims, *params, "effects", *_CSV_TAIL, "counted"])
        for i, point, r in rows:
            p = r.get("parameters", {})
            w.writerow(
                [name, *point.values(), *(p.get(k) for k in params)]
                + [";".join(self.grid.run_inputs(i)[1])]
                + [r.get(k) for k in _CSV_TAIL[:-1]]
                + [self.keys[name][i], at_rest(r)]
            )
        return buf.getvalue()

    def _csv_joint(self):
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = [a.name for a in self.areas]
        w.writerow(
            [
                *self.grid.names,
                *(f"accuracy_index_{n}" for n in names),
                "accuracy_index",
            ]
        )
        for _, point, accs in self._joint():
            w.writerow([*point.values(), *accs, float(np.mean(accs))])
        return buf.getvalue()

    def _heatmap(self, path, name, cal):
        from .plotting import plot_heatmap

        names = self.grid.names
        if not {"manning_n", "critical_angle_deg"} <= set(names):
            return None
        ix, iy = names.index("manning_n"), names.index("critical_angle_deg")
        xs, ys = self.grid.dims[ix][1], self.grid.dims[iy][1]
        best = cal["best"]
        fixed = {
            n: best[n] for n in names if n not in ("manning_n", "critical_angle_deg")
        }
        z = np.full((len(ys), len(xs)), np.nan)
        if name == "joint":
            acc = {i: float(np.mean(a)) for i, _, a in self._joint()}
        else:
            acc = {i: _accuracy(r) for i, _, r in self._table(name)}
        for i, a in acc.items():
            point = self.grid.point(i)
            if all(point[n] == v for n, v in fixed.items()):
                z[i[iy], i[ix]] = a
        label = "mean over areas" if name == "joint" else name
        rng = cal["near_best_ranges"]
        flagged = []
        for i in self._moving(name):
            point = self.grid.point(i)
            if all(point[n] == v for n, v in fixed.items()):
                flagged.append((point["manning_n"], point["critical_angle_deg"]))
        title = (
            f"{label}: best {best['accuracy_index']:.1f} % at n = "
            f"{best['manning_n']:.3g}, i_cr = {best['critical_angle_deg']:.3g}°\n"
            f"within {rng['margin']:g} points: n {rng['manning_n'][0]:.3g}-"
            f"{rng['manning_n'][1]:.3g}, i_cr {rng['critical_angle_deg'][0]:.3g}-"
            f"{rng['critical_angle_deg'][1]:.3g}°"
        )
        if fixed:
            title += " (" + ", ".join(f"{n} = {v:.3g}" for n, v in fixed.items()) + ")"
        if cal.get("unbracketed"):
            title += "\noptimum NOT bracketed: best on the grid's " + ", ".join(
                f"{side} {n} edge" for n, side in cal["unbracketed"].items()
            )
        return plot_heatmap(
            path,
            xs,
            ys,
            z,
            xlabel="Manning's n (s m$^{-1/3}$)",
            ylabel="critical deposition angle $i_{cr}$ (°)",
            best=(best["manning_n"], best["critical_angle_deg"]),
            title=title,
            cbar_label="mean accuracy index (%)"
            if name == "joint"
            else "accuracy index (%)",
            flagged=flagged,
            flag_label="still moving at max_time (not counted)",
        )
