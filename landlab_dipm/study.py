"""Parameter studies: sweeps and calibration of (n, i_cr) and effect parameters.

A **run** is :func:`~landlab_dipm.engine.evaluate` (re-exported here): load
an area, simulate, score, return the scores; it writes nothing and gives the
same scores for the same inputs wherever it runs (serially, or as a
``dask.distributed`` task on any worker). Its arguments are plain data (the
area *path*, a dict of model parameters, effect specs as strings), so it can
be shipped to a cluster; a :class:`Sweep` runs many through the run engine's
:class:`~landlab_dipm.engine.Executor` (cache, Dask, each key once).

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

The grid and its ranges live in :mod:`landlab_dipm.study_grid`, the
calibration and the searches in :mod:`landlab_dipm.study_search` (both
re-exported here). This module is about 600 lines, over the project's 500,
for one reason: :class:`Sweep` is one class (its runs, its search, its
calibration, its tables and heat map read the same per-area results), and
splitting its output methods off would only pass its private state around.
"""

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__
from .engine import Executor, Job, evaluate, numba_threads
from .study_cache import (
    RunCache,
    code_digest,
    input_hashes,
    run_key,
)
from .study_grid import ParameterGrid, effect_tools, parse_values, point_inputs
from .study_search import (
    accuracy,
    at_rest,
    bracketing,
    calibrate,
    coarse_design,
    counted,
    default_budget,
    refine_search,
    refine_steps,
)

__all__ = [
    "DEFAULT_RANGES",
    "ParameterGrid",
    "Run",
    "StudyArea",
    "Sweep",
    "at_rest",
    "bracketing",
    "calibrate",
    "coarse_design",
    "default_budget",
    "evaluate",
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


@dataclass(frozen=True)
class Run:
    """One point of a sweep on one area."""

    area: StudyArea
    index: tuple
    params: dict
    effects: tuple
    key: str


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
        make_effect, _ = effect_tools()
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

    def _executor(self):
        return Executor(
            client=self.client,
            threads=self.threads,
            detail="masks" if self.masks else "scores",
        )

    def _job(self, run):
        return Job(
            key=run.key,
            area_path=run.area.path,
            params=run.params,
            effects=run.effects,
            allow_outside=run.area.allow_outside,
            cache=self.caches[run.area.name],
            info={
                "area": run.area.name,
                "params": run.params,
                "effects": list(run.effects),
                "version": __version__,
            },
            tag=run,
        )

    def missing(self, runs):
        """The runs of ``runs`` that are not in the cache."""
        executor = self._executor()
        return [r for r in runs if executor.cached(self._job(r)) is None]

    def iter_runs(self, runs):
        """Yield ``(run, result, cached)``: cached runs first, then as runs finish.

        Every computed result is stored in the cache as it arrives, so an
        interrupted sweep resumes where it stopped (:class:`~landlab_dipm.
        engine.Executor`).
        """
        jobs = [self._job(run) for run in runs]
        for job, result, cached in self._executor().iter_results(jobs):
            run = job.tag
            self.results[run.area.name][run.index] = result
            self.keys[run.area.name][run.index] = run.key
            if cached:
                self.cached += 1
            else:
                self.ran += 1
            yield run, result, cached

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
                            [counted(self.results[a.name][p]) for a in targets[name]]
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
            accs = [accuracy(self.results[a.name].get(i)) for a in self.areas]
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
            acc = [accuracy(r) for _, _, r in rows]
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
        acc = np.array([accuracy(r) for _, _, r in rows])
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

        make_effect, _ = effect_tools()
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
            acc = {i: accuracy(r) for i, _, r in self._table(name)}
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
