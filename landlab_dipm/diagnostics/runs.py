"""Runs of the discovery loop: detailed scores, cached on disk, on Dask or here.

A diagnosis needs more of a run than a parameter sweep does: the scores of
every failure (to cross-validate over failures), the simulated mask and each
failure's footprint (for the error maps and the covariate signals). So a
diagnostics run is :func:`landlab_dipm.engine.evaluate` with ``detail=
"diagnostics"`` (:func:`run_detailed`): load the area, add the DEM-derived
covariates an effect asks for (:mod:`.terrain`), simulate, score, and return
all of it as plain JSON-able data (node sets run-length encoded,
:func:`encode_nodes`).

:class:`Runner` runs many of them through the sweeps' run engine
(:class:`landlab_dipm.engine.Executor`): the same run cache
(:class:`~landlab_dipm.study_cache.RunCache`, keyed by
:func:`~landlab_dipm.study_cache.run_key` on the SHA-256 of the area's
inputs, the parameters, the effect specs and the package version, here
tagged ``+diagnostics``), and a ``dask.distributed`` client when given one
(one numba thread per task), serially otherwise.
"""

from pathlib import Path

import numpy as np

from .. import __version__
from ..engine import (
    Executor,
    Job,
    derived_covariates,
    evaluate,
    loaded_area,
    tidy_params,
)
from ..scoring import accuracy_index
from ..study_cache import RunCache, input_hashes, run_key

__all__ = [
    "CACHE_TAG",
    "Runner",
    "run_detailed",
    "encode_nodes",
    "decode_nodes",
    "zone_partition",
    "partition_scores",
    "canonical_effects",
]

#: Appended to the package version in the cache keys of diagnostics runs (their
#: results hold more than a sweep's, so they never share an entry).
CACHE_TAG = "diagnostics-1"


def encode_nodes(nodes):
    """Run-length code of a set of node ids: ``[start, length, start, ...]``.

    Examples
    --------
    >>> encode_nodes([3, 4, 5, 9, 1])
    [1, 1, 3, 3, 9, 1]
    >>> decode_nodes(encode_nodes([3, 4, 5, 9, 1])).tolist()
    [1, 3, 4, 5, 9]
    """
    ids = np.unique(np.asarray(nodes, dtype=np.int64).ravel())
    if ids.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(ids) != 1) + 1
    starts = np.concatenate([[0], breaks])
    stops = np.concatenate([breaks, [ids.size]])
    out = np.empty(2 * starts.size, dtype=np.int64)
    out[0::2] = ids[starts]
    out[1::2] = stops - starts
    return out.tolist()


def decode_nodes(code):
    """Node ids (sorted) of a run-length code of :func:`encode_nodes`."""
    code = np.asarray(code, dtype=np.int64)
    if code.size == 0:
        return np.zeros(0, dtype=np.int64)
    starts, lengths = code[0::2], code[1::2]
    return np.concatenate(
        [
            np.arange(s, s + n, dtype=np.int64)
            for s, n in zip(starts, lengths, strict=True)
        ]
    )


def zone_partition(simulated, observed, failure_ids, shape, valid=None):
    """Give every simulated or observed cell to one failure: the nearest by path.

    Labels spread from each failure's source cells through the zone (the
    simulated, observed and source cells, 8-connected), one ring of cells per
    step, so a cell goes to the failure whose sources it is nearest to
    *within the zone* (a cell reached by two at once goes to the higher id);
    cells the zone does not connect to any source go to the nearest source
    in a straight line.

    Returns
    -------
    ndarray of int64
        Failure id at node, -1 outside the zone.

    Examples
    --------
    >>> import numpy as np
    >>> sim = np.array([1, 1, 0, 0, 0, 1], bool)
    >>> obs = np.array([1, 1, 1, 0, 1, 1], bool)
    >>> ids = np.array([0, -1, -1, -1, -1, 1])
    >>> zone_partition(sim, obs, ids, (1, 6)).tolist()
    [0, 0, 0, -1, 1, 1]
    """
    from scipy import ndimage

    shape = (int(shape[0]), int(shape[1]))
    ids = np.asarray(failure_ids).reshape(shape)
    zone = (np.asarray(simulated, bool) | np.asarray(observed, bool)).reshape(shape)
    zone |= ids >= 0
    if valid is not None:
        zone &= np.asarray(valid, bool).reshape(shape)
    label = np.where(zone & (ids >= 0), ids + 1, 0).astype(np.int64)
    if not (label > 0).any():
        return np.full(zone.size, -1, np.int64)
    while True:
        grown = ndimage.maximum_filter(label, size=3, mode="constant", cval=0)
        new = zone & (label == 0) & (grown > 0)
        if not new.any():
            break
        label[new] = grown[new]
    rest = zone & (label == 0)
    if rest.any():
        idx = ndimage.distance_transform_edt(
            ids < 0, return_distances=False, return_indices=True
        )
        label[rest] = ids[tuple(i[rest] for i in idx)] + 1
    return (label - 1).ravel()


def partition_scores(simulated, observed, label, failure_ids):
    """TP, FP and FN of each failure's share of the zone (:func:`zone_partition`).

    They add up to the whole area's counts. Returns a list of
    ``{"failure_id", "tp", "fp", "fn"}``, sorted by id.
    """
    sim = np.asarray(simulated, bool)
    obs = np.asarray(observed, bool)
    ids = np.unique(np.asarray(failure_ids)[np.asarray(failure_ids) >= 0])
    n = int(ids.max()) + 1 if ids.size else 0
    ok = label >= 0
    out = []
    counts = [
        np.bincount(label[ok & m], minlength=n)
        for m in (sim & obs, sim & ~obs, ~sim & obs)
    ]
    for k in ids.tolist():
        out.append(
            {
                "failure_id": int(k),
                "tp": int(counts[0][k]),
                "fp": int(counts[1][k]),
                "fn": int(counts[2][k]),
            }
        )
    return out


def add_partition(area, result):
    """Store the :func:`partition_scores` of a run result in it (once)."""
    if "partition" in result:
        return result
    z = area.grid.at_node["topographic__elevation"]
    valid = np.isfinite(z)
    sim = np.zeros(valid.size, bool)
    sim[decode_nodes(result["simulated"])] = True
    sim &= valid
    obs = area.observed_mask.astype(bool) & valid
    ids = area.failure_ids_at_node
    label = zone_partition(sim, obs, ids, area.geo.shape, valid=valid)
    result["partition"] = partition_scores(sim, obs, label, ids)
    return result


def canonical_effects(effects):
    """Effect specs in the registry's canonical form (instances accepted)."""
    from ..effects.registry import effect_to_spec, make_effect

    return tuple(effect_to_spec(make_effect(e)) for e in effects)


def load_for_run(area_path, *, allow_outside=False):
    """The loaded area of ``area_path`` (kept per process while its files are
    unchanged; do not modify it) and its DEM-derived covariates."""
    return (
        loaded_area(area_path, allow_outside=allow_outside),
        derived_covariates(area_path, allow_outside=allow_outside),
    )


def run_detailed(area_path, params, effects=(), *, allow_outside=False, threads=None):
    """One run with everything a diagnosis needs: :func:`~landlab_dipm.engine.
    evaluate` with ``detail="diagnostics"``. Writes nothing."""
    return evaluate(
        area_path,
        params,
        effects,
        detail="diagnostics",
        allow_outside=allow_outside,
        threads=threads,
    )


class Runner:
    """Cached detailed runs of one area, on a Dask client or in this process.

    Parameters
    ----------
    area_path : path-like
        The area folder.
    cache_dir : path-like
        Folder of the run cache (one JSON file per run).
    client : distributed.Client, optional
        Run there, one numba thread per task; serially here without one.
    allow_outside : bool
    threads : int, optional
        Numba threads of runs done here (default 1: on a busy machine numba's
        parallel loops slow down by orders of magnitude; several runs in
        parallel, on Dask, use the cores better).
    progress : bool
        Show a progress bar (tqdm, on stderr) over the runs of each batch.
    fixed : dict, optional
        Model parameters held for every run (e.g. ``{"k0": 0.4}``); a job's
        own parameters take precedence.

    Attributes
    ----------
    ran, cached : int
        Runs computed and runs found in the cache so far.
    run_seconds : float
        Sum of the wall-clock time of the computed runs.
    run_times : list of float
        The wall-clock time of each computed run, in the order they ended.
    """

    def __init__(
        self,
        area_path,
        cache_dir,
        *,
        client=None,
        allow_outside=False,
        threads=None,
        progress=False,
        fixed=None,
    ):
        self.area_path = str(Path(area_path).resolve())
        self.fixed = dict(fixed or {})
        self.allow_outside = allow_outside
        self.hashes = input_hashes(self.area_path, allow_outside=allow_outside)
        self.cache = RunCache(cache_dir)
        self.client = client
        self.threads = threads
        self.progress = bool(progress)
        self.ran = 0
        self.cached = 0
        self.run_times = []
        self._memo = {}

    @property
    def run_seconds(self):
        """Sum of the wall-clock time of the computed runs."""
        return float(sum(self.run_times))

    @property
    def runs(self):
        """Distinct runs used so far (computed or from the cache)."""
        return len(self._memo)

    def key(self, params, effects):
        """Cache key of a run."""
        return run_key(self.hashes, params, list(effects), f"{__version__}+{CACHE_TAG}")

    def run(self, jobs):
        """Results of ``jobs``, a sequence of ``(params, effect specs)``, in order.

        Parameters are tidied (:func:`~landlab_dipm.engine.tidy_params`) and
        effects put in canonical form, so equal runs share one key; each
        distinct run is computed once.
        """
        prepared = []
        for params, effects in jobs:
            params = tidy_params({**self.fixed, **params})
            effects = canonical_effects(effects)
            prepared.append((self.key(params, effects), params, effects))
        todo = {}
        for key, params, effects in prepared:
            if key not in self._memo and key not in todo:
                todo[key] = Job(
                    key=key,
                    area_path=self.area_path,
                    params=params,
                    effects=effects,
                    allow_outside=self.allow_outside,
                    cache=self.cache,
                    info={"params": params, "effects": list(effects), "tag": CACHE_TAG},
                )
        executor = Executor(
            client=self.client, threads=self.threads, detail="diagnostics"
        )
        found, missing = executor.split(list(todo.values()))
        for job, result in found:
            self._memo[job.key] = result
            self.cached += 1
        done = executor.compute(missing)
        if self.progress and missing:
            from tqdm.auto import tqdm

            done = tqdm(done, total=len(missing), desc="runs", unit="run", leave=False)
        for job, result in done:
            self._memo[job.key] = result
            self.ran += 1
            self.run_times.append(float(result.get("run_time_s", 0.0)))
        return [self._memo[key] for key, _, _ in prepared]


def accuracy(tp, fp, fn):
    """Pooled accuracy index (%), NaN when nothing is simulated nor observed."""
    return accuracy_index(tp, fp, fn)
