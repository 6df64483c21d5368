"""The discovery loop, steps 1 and 2: where the model fails, which effect is missing.

:func:`diagnose` runs, in this order (every run through a :class:`~.runs.
Runner`, so cached and on Dask when it has a client):

1. **Baseline calibration**: :func:`calibrate_with_effects` over the
   ``(n, i_cr)`` grid (:data:`~.candidates.N_VALUES` x
   :data:`~.candidates.ICR_VALUES`), the sweeps' successive refinement.
2. **Where it fails**: the error map of the best run, its FP and FN patches
   and per-failure scores.
3. **Covariate signals** (:mod:`.signals`) against the area's covariates and
   the DEM-derived ones (:mod:`.terrain`), with the null maps of the
   neighbouring grid points.
4. **Candidates** (:mod:`.candidates`): every built-in effect on every
   compatible covariate, screened at its middle strength at the baseline's
   ``n`` and ``i_cr`` moved against what the effect does (the calibrated
   baseline has bent it towards the effect, see
   :data:`~.candidates.SCREEN_OFFSETS`); the most
   promising (those that beat the baseline in the screen, and the best
   :data:`MIN_REFINE` screened in any case; at most ``refine``, as the time
   budget allows) get a local search by single steps (:func:`_compass`):
   over (strength, i_cr), diagonals included, and one step of the wet
   threshold (a continuous covariate's) either side; ``n`` stays at the
   screen point's. Under a time budget (``minutes``) the screen is cut to
   its farthest points so that the local searches keep their runs
   (:func:`screen_offsets`).
5. **Cross-validation over failures** of every candidate against the
   baseline, and the verdict.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..outlines import close_gaps, grow, shrink
from .candidates import (
    ICR_VALUES,
    N_VALUES,
    SCREEN,
    SCREEN_OFFSETS,
    Family,
    cross_validate,
    make_folds,
    propose_candidates,
)
from .runs import add_partition, decode_nodes, load_for_run
from .signals import covariate_signals, error_map
from .terrain import DERIVED_COVARIATES, DERIVED_UNITS

__all__ = [
    "Diagnosis",
    "diagnose",
    "calibrate_baseline",
    "calibrate_with_effects",
    "CANDIDATE_DERIVED",
    "area_covariates",
    "run_error_map",
]

#: DEM-derived covariates that also get candidates (effect names allowed).
CANDIDATE_DERIVED = {"twi": ("water_uptake",)}
#: Runs of the baseline calibration (successive refinement, before the polish).
BASELINE_BUDGET = 16
#: The best screened candidates that get the local search even when their
#: screen points do not beat the calibrated baseline: the accuracy surface
#: can fall by several points in one degree of i_cr (columns that stop on a
#: footslope or run over it), so the baseline's best sits on a peak the two
#: screen points of a candidate may both miss.
MIN_REFINE = 2


def _job(n_idx, icr_idx, effects=(), max_time=None):
    params = {"manning_n": N_VALUES[n_idx], "critical_angle_deg": ICR_VALUES[icr_idx]}
    if max_time is not None:
        params["max_time"] = max_time
    return params, tuple(effects)


def _acc(result):
    """The accuracy a calibration counts: none for a run that did not come to
    rest (a runaway, or still moving at ``max_time``: never calibrated)."""
    if result.get("runaway") or result.get("at_rest") is False:
        return -math.inf
    v = result.get("accuracy_index")
    return -math.inf if v is None else float(v)


def calibrate_with_effects(
    runner,
    effects=(),
    *,
    budget=BASELINE_BUDGET,
    name=None,
    stop=None,
    polish=2,
    starts=(),
    climb=4,
):
    """Calibrate ``(n, i_cr)`` with fixed effects on the ``N_VALUES`` x
    ``ICR_VALUES`` grid.

    By :func:`landlab_dipm.study.refine_search`, the sweeps' search (a coarse
    3 x 3 grid, then the points a smooth fit of the scores predicts best, two
    at a time): the accuracy ridge along ``i_cr`` is narrow, and a compass
    search with this budget stopped short of it (Tomisato: 69.5 % against the
    full sweep's 74.4 %). Then up to ``polish`` rounds over the 8 grid
    neighbours of the best, until none is better: the candidates get the same
    local search, so the baseline is not left at a coarser optimum than they
    are. From each of ``starts`` (grid indices, e.g. the calibrated
    baseline's point when the effects are added to it) a hill climb of up to
    ``climb`` such rounds follows: the surface has several peaks, and the
    smooth fit can settle on another one than the one next to a known good
    point. ``stop()``, asked after every stage, ends it early (a time budget).

    Returns
    -------
    Family
        Every evaluated point, best by whole-area accuracy at :meth:`Family.best`.
    """
    family = Family(name or ("baseline" if not effects else "+".join(effects)))
    seen = {}

    def objective(points):
        results = runner.run([_job(i, j, effects) for i, j in points])
        out = []
        for (i, j), res in zip(points, results, strict=True):
            if (i, j) not in seen:
                seen[(i, j)] = res
                family.add(
                    {
                        "manning_n": N_VALUES[i],
                        "critical_angle_deg": ICR_VALUES[j],
                        "effects": list(effects),
                        "index": (i, j),
                    },
                    res,
                )
            out.append(_acc(res))
        return out

    from ..study import refine_steps

    shape = (len(N_VALUES), len(ICR_VALUES))
    steps = refine_steps(shape, budget=budget)
    points = next(steps)
    while True:
        scores = objective(points)
        if stop is not None and stop():
            return family
        try:
            points = steps.send(scores)
        except StopIteration:
            break

    def climb_from(start, rounds):
        """Move to the best of the 8 grid neighbours while one is better."""
        here = tuple(start)
        for _ in range(rounds):
            polls = _neighbours8(here, shape)
            fresh = [p for p in polls if p not in seen]
            if stop is not None and stop():
                return
            if fresh:
                objective(fresh)
            top = max([here, *polls], key=lambda p: _acc(seen[p]))
            if _acc(seen[top]) <= _acc(seen[here]):
                return
            here = top

    # polish: the 8 grid neighbours of the best, until none is better; this
    # also gives the signals their null maps (the neighbours' runs)
    for _ in range(polish):
        best = family.points[family.best()]["index"]
        polls = [p for p in _neighbours8(best, shape) if p not in seen]
        if not polls or (stop is not None and stop()):
            break
        objective(polls)
        if family.points[family.best()]["index"] == best:
            break
    for start in starts:
        start = tuple(int(v) for v in start)
        if start not in seen:
            if stop is not None and stop():
                break
            objective([start])
        climb_from(start, climb)
    return family


def _neighbours8(index, shape):
    i, j = index
    return [
        (i + di, j + dj)
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        if (di or dj) and 0 <= i + di < shape[0] and 0 <= j + dj < shape[1]
    ]


def calibrate_baseline(runner, *, budget=BASELINE_BUDGET, stop=None):
    """The baseline family (no effect), see :func:`calibrate_with_effects`."""
    return calibrate_with_effects(runner, (), budget=budget, name="baseline", stop=stop)


def area_covariates(area, derived):
    """Covariates for the signals: ``(values, kinds, sources, labels)``."""
    values, kinds, sources = {}, {}, {}
    for name, v in area.covariates.items():
        values[name] = np.asarray(v, float)
        kinds[name] = area.covariate_kinds[name]
        sources[name] = "area"
    for name, kind in DERIVED_COVARIATES.items():
        if name in values:
            continue
        values[name] = derived[name]
        kinds[name] = kind
        sources[name] = "dem"
    labels = {
        name: {int(k): str(v) for k, v in spec.classes.items()}
        for name, spec in area.config.covariates.items()
        if spec.classes
    }
    return values, kinds, sources, labels


def run_error_map(area, result, observed=None):
    """:class:`~.signals.ErrorMap` of a run result (against ``observed``, a
    node mask; the area's observed mask by default)."""
    n = area.grid.number_of_nodes
    sim = np.zeros(n, bool)
    sim[decode_nodes(result["simulated"])] = True
    if observed is None:
        observed = area.observed_mask.astype(bool)
    foot = {int(k): decode_nodes(v) for k, v in result["footprints"].items()}
    z = area.grid.at_node["topographic__elevation"]
    return error_map(
        sim,
        observed,
        area.failure_ids_at_node,
        foot,
        area.geo.shape,
        dx=area.geo.dx,
        elevation=z,
        valid=np.isfinite(z),
    )


def _simulated(area, result):
    sim = np.zeros(area.grid.number_of_nodes, bool)
    sim[decode_nodes(result["simulated"])] = True
    return sim


def _null_maps(area, family, best):
    """Null error maps: what a mis-set parameter and a mapped outline produce.

    The runs at the neighbours of the best point scored against the best
    run; and the best run scored against its own outline as a mapper might
    draw it (:data:`OUTLINE_NULLS`: shrunk or grown by a cell, gaps of up to
    two cells between lobes filled). Those errors lie at the margins of the
    paths and between lobes, farther from the channels and on other
    curvatures, whatever the physics.
    """
    i0, j0 = family.points[best]["index"]
    best_res = family.results[best]
    ref = _simulated(area, best_res)
    maps = []
    for point, res in zip(family.points, family.results, strict=True):
        i, j = point["index"]
        if (i, j) != (i0, j0) and abs(i - i0) + abs(j - j0) == 1:
            maps.append(run_error_map(area, res, observed=ref))
    image = ref.reshape(area.geo.shape)
    for outline in OUTLINE_NULLS.values():
        maps.append(run_error_map(area, best_res, observed=outline(image).ravel()))
    return maps


#: Outlines a mapper could draw around a simulated footprint (the null maps
#: of the covariate signals): one cell in, one cell out, gaps of up to two
#: cells filled.
OUTLINE_NULLS = {
    "shrunk by 1 cell": shrink,
    "grown by 1 cell": grow,
    "gaps of 2 cells filled": close_gaps,
}


def _volumes(area):
    f = area.failures
    return {
        int(k): float(a * d)
        for k, a, d in zip(f["failure_id"], f.geometry.area, f["depth_m"], strict=True)
    }


@dataclass
class Diagnosis:
    """Everything a diagnosis found (see :func:`diagnose`).

    ``as_dict()`` is the ``diagnosis.json`` content.
    """

    area: object
    baseline: Family
    best: int
    emap: object
    signals: list
    candidates: list
    verdict: dict
    runs: int
    cached: int
    ran: int
    folds: int
    seconds: float
    families: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def baseline_result(self):
        return self.baseline.results[self.best]

    def as_dict(self):
        from ..scoring import _jsonable

        b = self.baseline.points[self.best]
        return _jsonable(
            {
                "area": self.area.name,
                "baseline": {
                    "parameters": {
                        "manning_n": b["manning_n"],
                        "critical_angle_deg": b["critical_angle_deg"],
                    },
                    "accuracy_index": self.baseline_result["accuracy_index"],
                    "confusion": {
                        k: self.baseline_result[k] for k in ("tp", "fp", "fn", "tn")
                    },
                    "runs": len(self.baseline.points),
                },
                "candidates": self.candidates,
                "covariate_signals": self.signals,
                "verdict": self.verdict,
                "runs": self.runs,
                "runs_computed": self.ran,
                "runs_from_cache": self.cached,
                "folds": self.folds,
                "failures": len(self.baseline_result["per_failure"]),
                "seconds": self.seconds,
                "per_failure": self.baseline_result["per_failure"],
                "notes": self.notes,
            }
        )


def _compass(runner, cand, start, budget, known=None, max_time=None):
    """Local search over (strength, i_cr[, variant]) indices from ``start``
    (n fixed).

    Points are ``(strength, n, i_cr, variant)`` indices. Each round polls the
    8 neighbours of the best point in the (strength, i_cr) plane, diagonals
    included: a stronger effect needs a higher i_cr to keep the runout of the
    failures it does not touch, so the ridge of good fits runs diagonally.
    A candidate with variants of a setting (the wet threshold of a
    continuous covariate, :attr:`~.candidates.Candidate.variants`) is also
    polled one variant either side. It moves to the best of them if that is
    better and stops when none is or ``budget`` runs are spent. ``known``
    points (already run) are not run again nor counted. Returns ``{index:
    result}`` of every point it ran or knew.
    """
    shape = (len(cand.levels), len(N_VALUES), len(ICR_VALUES), len(cand.variants))

    def job(idx):
        s, i, j, t = idx
        return _job(i, j, (cand.spec(s, t),), max_time)

    seen = dict(known or {})
    spent = 0

    def run(points):
        nonlocal spent
        new = [p for p in dict.fromkeys(points) if p not in seen]
        new = new[: max(0, budget - spent)]
        spent += len(new)
        for p, res in zip(new, runner.run([job(p) for p in new]), strict=True):
            seen[p] = _mark_runaway(res, max_time)

    run([start])
    best = start
    while spent < budget:
        s0, i0, j0, t0 = best
        polls = [
            (s0 + ds, i0, j0 + dj, t0)
            for ds in (-1, 0, 1)
            for dj in (-1, 0, 1)
            if (ds or dj) and 0 <= s0 + ds < shape[0] and 0 <= j0 + dj < shape[2]
        ]
        polls += [(s0, i0, j0, t0 + dt) for dt in (-1, 1) if 0 <= t0 + dt < shape[3]]
        # the axis moves first, so that a cut budget keeps them
        polls.sort(key=lambda q: abs(q[0] - s0) + abs(q[2] - j0) + abs(q[3] - t0))
        polls = [p for p in polls if p not in seen]
        if not polls:
            break
        run(polls)
        new_best = max(seen, key=lambda p: _acc(seen[p]))
        if _acc(seen[new_best]) <= _acc(seen[best]):
            break
        best = new_best
    return seen


#: A candidate run stops at this multiple of the calibrated baseline's
#: simulated time (at least :data:`MIN_CAP_S`); still moving then, it is a
#: runaway, left out of its family.
RUNAWAY_FACTOR = 3.0
MIN_CAP_S = 600.0


def _time_cap(base_result):
    from ..workflow import MODEL_PARAMETERS

    full = float(
        base_result["parameters"].get("max_time", MODEL_PARAMETERS["max_time"])
    )
    cap = max(MIN_CAP_S, RUNAWAY_FACTOR * float(base_result["simulated_time_s"]))
    cap = 10.0 * math.ceil(cap / 10.0)
    return None if cap >= full else cap


def _mark_runaway(result, cap):
    """Flag a capped run that had not come to rest (once, in place)."""
    if cap is not None and not result.get("at_rest", True):
        result["runaway"] = True
    return result


#: Cost of a candidate run in baseline runs, for the time budget's screen:
#: effects that lengthen the runouts run longer than the baseline runs the
#: clock has measured so far. On horonai (8.5 min) a screen at three points
#: sized at the baseline's run time left 13 runs of the 32 it meant to keep
#: for the local searches (50 runs in all), so candidate runs cost about 1.5
#: baseline runs there; 2 leaves a margin.
CANDIDATE_RUN_COST = 2.0


def screen_offsets(affordable, n_candidates, keep, offsets=SCREEN_OFFSETS):
    """The screen points that fit in ``affordable`` baseline runs.

    Every candidate is screened at every point of ``offsets`` (nearest the
    baseline first) when that and ``keep`` runs for the local searches fit,
    at :data:`CANDIDATE_RUN_COST` baseline runs each; otherwise the nearest
    points are dropped, down to the last one.

    Examples
    --------
    >>> screen_offsets(10**9, 8, 32) == SCREEN_OFFSETS
    True
    >>> screen_offsets(100, 8, 32)  # 2 x (2 x 8 + 32) = 96 fits
    ((4, 0), (0, 4))
    >>> screen_offsets(0, 8, 32)
    ((0, 4),)
    """
    offsets = tuple(offsets)
    while len(offsets) > 1 and affordable < CANDIDATE_RUN_COST * (
        len(offsets) * n_candidates + keep
    ):
        offsets = offsets[1:]
    return offsets


class _Clock:
    """How many more runs fit in the time budget."""

    def __init__(self, t0, minutes, workers):
        self.deadline = None if minutes is None else t0 + 60.0 * float(minutes)
        self.workers = max(1, int(workers))

    def affordable(self, runner):
        """Runs that still fit: the time left over the mean run time, the
        larger of all computed runs' and the last 8 (the later runs sit near
        the calibrated point, where the candidates run, and take longer than
        the coarse grid's)."""
        if self.deadline is None:
            return 10**9
        left = self.deadline - time.perf_counter()
        if runner.ran == 0:
            return 10**9 if left > 0 else 0
        mean = runner.run_seconds / runner.ran
        recent = runner.run_times[-8:]
        if recent:
            mean = max(mean, sum(recent) / len(recent))
        return max(0, int(left * self.workers / max(mean, 1e-3)))


def diagnose(
    area_path,
    runner,
    *,
    folds=5,
    repeats=20,
    seed=0,
    refine=None,
    min_refine=MIN_REFINE,
    refine_budget=16,
    baseline_budget=BASELINE_BUDGET,
    minutes=None,
    workers=1,
    allow_outside=False,
):
    """Diagnose an area: where the calibrated baseline fails, what is missing.

    Parameters
    ----------
    area_path : path-like
        Area folder with an observed area.
    runner : Runner
        Runs (and caches) every simulation.
    folds, repeats : int
        Cross-validation over failures: ``folds`` folds, ``repeats`` random
        splits.
    seed : int
        Seed of the splits and of the permutation tests.
    refine : int, optional
        At most this many candidates get the local search: those that beat
        the calibrated baseline in the screen and the best ``min_refine``
        screened, best first (all of them by default, as the time budget
        allows).
    min_refine : int
        The best screened candidates refined even if they do not beat the
        baseline in the screen (:data:`MIN_REFINE`).
    refine_budget : int
        Runs of each local search (the same for every refined candidate).
    baseline_budget : int
        Runs of the baseline calibration.
    minutes : float, optional
        Time budget: the local searches of the candidates stop when the runs
        they would need no longer fit (estimated from the mean time of the
        runs so far, on ``workers`` parallel workers). Every candidate is
        screened whatever the budget.
    workers : int
        Runs done at once (the Dask workers), for the time estimate.

    Returns
    -------
    Diagnosis
    """
    t0 = time.perf_counter()
    clock = _Clock(t0, minutes, workers)
    area, derived = load_for_run(area_path, allow_outside=allow_outside)
    notes = []

    # keep time for one screen run of every candidate (and a little more)
    reserve = (
        2
        + sum(
            3 if kind == "categorical" else 2 for kind in area.covariate_kinds.values()
        )
        + len(CANDIDATE_DERIVED)
    )
    stopped = []

    def out_of_time():
        if clock.affordable(runner) < reserve + 4:
            stopped.append(True)
        return bool(stopped)

    baseline = calibrate_baseline(runner, budget=baseline_budget, stop=out_of_time)
    if stopped:
        notes.append(
            f"time budget: the baseline calibration stopped after "
            f"{len(baseline.points)} runs"
        )
    best = baseline.best()
    best_pt = baseline.points[best]
    base_res = baseline.results[best]
    emap = run_error_map(area, base_res)
    values, kinds, sources, labels = area_covariates(area, derived)
    nulls = _null_maps(area, baseline, best)
    signals = covariate_signals(
        emap,
        values,
        kinds,
        sources=sources,
        labels=labels,
        volumes=_volumes(area),
        null_maps=nulls,
        seed=seed,
    )

    # candidates on the area's covariates and the derived ones meant for them
    cand_values = {k: v for k, v in values.items() if sources[k] == "area"}
    cand_kinds = dict(kinds)
    for name in CANDIDATE_DERIVED:
        cand_values[name] = values[name]
    cands = [
        c
        for c in propose_candidates(
            emap,
            cand_values,
            cand_kinds,
            signals,
            labels=labels,
            units={**DERIVED_UNITS, **area.covariate_units},
        )
        if sources.get(c.covariate) == "area"
        or c.effect in CANDIDATE_DERIVED.get(c.covariate, ())
    ]
    i0, j0 = best_pt["index"]
    # a candidate run whose flow is still moving long after the calibrated
    # baseline's has come to rest is running away: it is stopped and left out
    cap = _time_cap(base_res)
    screened = {}
    jobs = []
    # the screen leaves time for the local searches of ``min_refine``
    # candidates, or is cut to its last points
    keep = max(1, min_refine) * refine_budget
    offsets = screen_offsets(clock.affordable(runner), len(cands), keep)
    if offsets != SCREEN_OFFSETS:
        notes.append(
            f"time budget: every candidate screened at {len(offsets)} point(s) "
            "((n, i_cr) grid steps against the effect: "
            + ", ".join(f"({di}, {dj})" for di, dj in offsets)
            + ")"
        )
    n_i, n_j = len(N_VALUES), len(ICR_VALUES)
    for c in cands:
        for di, dj in offsets:
            i = min(max(i0 + di * c.lengthens, 0), n_i - 1)
            j = min(max(j0 + dj * c.lengthens, 0), n_j - 1)
            jobs.append((c, (SCREEN, i, j, c.variant)))
    jobs = list({(c.label, idx): (c, idx) for c, idx in jobs}.values())
    results = runner.run([_job(i, j, (c.spec(s, t),), cap) for c, (s, i, j, t) in jobs])
    for (c, idx), res in zip(jobs, results, strict=True):
        screened.setdefault(c.label, {})[idx] = _mark_runaway(res, cap)
    order = sorted(
        cands, key=lambda c: -max(_acc(r) for r in screened[c.label].values())
    )
    # refine, best screened first, every candidate that beat the baseline in
    # the screen and the best ``min_refine`` (at most ``refine``), each with
    # the same budget, while the time budget lasts
    base_acc = _acc(base_res)
    promising = [
        c
        for k, c in enumerate(order)
        if k < min_refine or max(_acc(r) for r in screened[c.label].values()) > base_acc
    ]
    if refine is not None:
        promising = promising[:refine]
    refined = []
    for c in promising:
        left = clock.affordable(runner)
        if left < 2:
            notes.append(
                f"time budget spent: {len(refined)} of {len(promising)} promising "
                "candidates refined"
            )
            break
        top = max(screened[c.label], key=lambda p: _acc(screened[c.label][p]))
        screened[c.label].update(
            _compass(runner, c, top, min(refine_budget, left), screened[c.label], cap)
        )
        refined.append(c.label)

    for fam_results in [
        baseline.results,
        *[list(v.values()) for v in screened.values()],
    ]:
        for res in fam_results:
            add_partition(area, res)
    failure_ids = [row["failure_id"] for row in base_res["partition"]]
    units = [[k] for k in failure_ids]
    records = []
    families = {"baseline": baseline}
    if len(units) < 2:
        notes.append(
            f"{len(failure_ids)} failure: cross-validation over failures is "
            "impossible; candidate gains are in-sample only and none can be "
            "significant"
        )
        split = None
    else:
        split = make_folds(units, folds, repeats=repeats, seed=seed)
    for c in cands:
        fam = Family(c.label, list(baseline.points), list(baseline.results))
        runaways = 0
        for (s, i, j, t), res in sorted(screened[c.label].items()):
            if res.get("runaway"):
                runaways += 1
                continue
            fam.add(
                {
                    "manning_n": N_VALUES[i],
                    "critical_angle_deg": ICR_VALUES[j],
                    "effects": [c.spec(s, t)],
                    "settings": c.settings(s, t),
                },
                res,
            )
        families[c.label] = fam
        nb = len(baseline.points)
        if len(fam.points) == nb:  # every run of the candidate ran away
            fam.add(
                {
                    "manning_n": best_pt["manning_n"],
                    "critical_angle_deg": best_pt["critical_angle_deg"],
                    "effects": [c.spec(SCREEN)],
                    "settings": c.settings(SCREEN),
                },
                {**base_res, "accuracy_index": None, "partition": []},
            )
        # the candidate's own best (effect on); the CV family also holds the
        # baseline's points (effect off)
        k = nb + Family(c.label, fam.points[nb:], fam.results[nb:]).best()
        own = fam.points[k]
        rec = {
            "effect": c.effect,
            "covariates": [c.covariate],
            "label": c.label_of(own["settings"]),
            "spec": own["effects"][0],
            "parameters": {
                "manning_n": own["manning_n"],
                "critical_angle_deg": own["critical_angle_deg"],
                **{k: v for k, v in own["settings"].items() if k != "covariate"},
            },
            "accuracy_index": fam.results[k]["accuracy_index"],
            "in_sample_gain": (
                _acc(fam.results[k]) - base_acc
                if fam.results[k]["accuracy_index"] is not None
                else None
            ),
            "runaway_runs": runaways,
            "why": c.why,
            "runs": len(screened[c.label]),
            "refined": c.label in refined,
            "source": sources.get(c.covariate, "area"),
        }
        if split is not None:
            rec.update(cross_validate(fam, baseline, failure_ids, split))
        else:
            rec.update(cv_gain=None, significant=False)
        records.append(rec)
    records.sort(
        key=lambda r: (
            not r["significant"],
            -(
                r["cv_gain"]
                if r["cv_gain"] is not None
                else (r["in_sample_gain"] or 0.0) - 1e3
            ),
        )
    )
    verdict = _verdict(records, signals)
    return Diagnosis(
        area=area,
        baseline=baseline,
        best=best,
        emap=emap,
        signals=signals,
        candidates=records,
        verdict=verdict,
        runs=runner.runs,
        cached=runner.cached,
        ran=runner.ran,
        folds=len(split[0]) if split else 0,
        seconds=time.perf_counter() - t0,
        families=families,
        notes=notes,
    )


def _verdict(candidates, signals):
    """The missing effect (a significant candidate) or an unexplained signal."""
    sig = [c for c in candidates if c["significant"]]
    strong = [s for s in signals if s["strong"]]
    if sig:
        top = sig[0]
        explained = set(top["covariates"])
        left = [s for s in strong if s["covariate"] not in explained]
        return {
            "missing_effect": top["effect"],
            "covariate": top["covariates"][0],
            "spec": top["spec"],
            "cv_gain": top["cv_gain"],
            "text": (
                f"{top['effect']} on {top['covariates'][0]} helps on failures it "
                f"was not fitted to: +{top['cv_gain']:.1f} accuracy points "
                "cross-validated over failures"
            ),
            "unexplained_signals": [s["covariate"] for s in left],
        }
    # no candidate: a strong signal is a cue to write a new effect
    helped = {c["covariates"][0] for c in candidates if (c["cv_gain"] or 0) > 0}
    for s in strong:
        if s["covariate"] in ("volume",):
            continue
        return {
            "missing_effect": None,
            "covariate": s["covariate"],
            "spec": None,
            "cv_gain": None,
            "text": (
                f"no built-in effect explains a strong signal on {s['covariate']}: "
                f"{s['direction']} (effect size {s['effect_size']:+.2f}, "
                f"{s['statistic']}); write an effect that acts on it"
                + (
                    " (a built-in on it helped a little, not significantly)"
                    if s["covariate"] in helped
                    else ""
                )
            ),
            "unexplained_signals": [x["covariate"] for x in strong],
        }
    return {
        "missing_effect": None,
        "covariate": None,
        "spec": None,
        "cv_gain": None,
        "text": "nothing found: no candidate helps on held-out failures and no "
        "covariate signal stands out from what a mis-set n or i_cr produces",
        "unexplained_signals": [],
    }
