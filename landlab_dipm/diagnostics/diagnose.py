"""The discovery loop, steps 1 and 2: where the model fails, which effect is missing.

:func:`diagnose` runs these steps, in this order, each a function returning
a dataclass (every run through a :class:`~.runs.Runner`, so cached and on
Dask when it has a client):

1. **Baseline calibration** (:func:`calibrate_step` -> :class:`BaselineStep`):
   :func:`~.calibration.calibrate_with_effects` over the ``(n, i_cr)`` grid
   (:data:`~.candidates.N_VALUES` x :data:`~.candidates.ICR_VALUES`), the
   sweeps' successive refinement.
2. **Where it fails** and 3. **covariate signals** (:func:`signals_step` ->
   :class:`SignalsStep`): the error map of the best run, its FP and FN
   patches and per-failure scores; the signals (:mod:`.signals`) against the
   area's covariates and the DEM-derived ones (:mod:`.terrain`), with the
   null maps of the neighbouring grid points (:mod:`.error_maps`).
4. **Candidates** (:func:`~.candidate_steps.candidates_step` ->
   :class:`~.candidate_steps.CandidatesStep`, :mod:`.candidates`): every
   effect that describes itself on every compatible covariate, screened at
   its middle strength at the baseline's ``n`` and ``i_cr`` moved against
   what the effect does (the calibrated baseline has bent it towards the
   effect, see :data:`~.candidates.SCREEN_OFFSETS`); the most promising
   (those that beat the baseline in the screen, and the best
   :data:`~.candidate_steps.MIN_REFINE` screened in any case; at most
   ``refine``) get a local search by single steps
   (:func:`~.local_search.compass`): over (strength, i_cr), diagonals
   included, and one step of the wet threshold (a continuous covariate's)
   either side; ``n`` stays at the screen point's. Under a time budget
   (``minutes``) the screen is bought round by round, farthest point first,
   while the local searches keep their runs, and the time left after the
   promising candidates goes to the local search of every other candidate,
   then to a search of the refined ones with ``n`` free: the whole budget
   is spent, and ``Diagnosis.budget`` says on what.
5. **Cross-validation over failures** of every candidate against the
   baseline, and the verdict (:func:`~.candidate_steps.
   cross_validation_step` -> :class:`~.candidate_steps.CrossValidationStep`).
"""

import time
from dataclasses import dataclass, field

from ..study_search import at_rest
from .calibration import BASELINE_BUDGET, calibrate_baseline, calibrate_with_effects
from .candidate_steps import (
    CANDIDATE_DERIVED,
    MIN_REFINE,
    REPEATS,
    candidates_step,
    cross_validation_step,
)
from .candidates import Family
from .error_maps import (
    area_covariates,
    failure_volumes,
    null_maps,
    run_error_map,
)
from .local_search import Clock, PhaseLog
from .runs import load_for_run
from .signals import covariate_signals

__all__ = [
    "BaselineStep",
    "Diagnosis",
    "SignalsStep",
    "calibrate_step",
    "diagnose",
    "signals_step",
    "calibrate_baseline",
    "calibrate_with_effects",
    "CANDIDATE_DERIVED",
    "area_covariates",
    "run_error_map",
]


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
    #: How the runs and the time were spent: ``minutes`` (the budget, None
    #: without one), ``workers``, ``candidates``, ``refined`` and
    #: ``phases``, one row a phase (``step``, ``runs`` computed, ``seconds``,
    #: ``candidates`` it served).
    budget: dict = field(default_factory=dict)

    @property
    def baseline_result(self):
        return self.baseline.results[self.best]

    def as_dict(self):
        from ..scoring import jsonable

        b = self.baseline.points[self.best]
        return jsonable(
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
                "budget": self.budget,
            }
        )


def diagnose(
    area_path,
    runner,
    *,
    folds=5,
    repeats=REPEATS,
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
    clock = Clock(t0, minutes, workers)
    area, derived = load_for_run(area_path, allow_outside=allow_outside)
    base = calibrate_step(runner, area, clock, budget=baseline_budget)
    found = signals_step(area, derived, base, seed=seed)
    screen = candidates_step(
        runner,
        area,
        base,
        found,
        clock,
        refine=refine,
        min_refine=min_refine,
        refine_budget=refine_budget,
    )
    log = PhaseLog(runner)
    with log.phase("cross-validation and verdict", candidates=len(screen.candidates)):
        cv = cross_validation_step(
            area, base, found, screen, folds=folds, repeats=repeats, seed=seed
        )
    budget = {
        "minutes": minutes,
        "workers": clock.workers,
        "candidates": len(screen.candidates),
        "refined": len(screen.refined),
        "phases": [*base.phases, *screen.phases, *log.rows],
    }
    return Diagnosis(
        area=area,
        baseline=base.family,
        best=base.best,
        emap=found.emap,
        signals=found.signals,
        candidates=cv.records,
        verdict=cv.verdict,
        runs=runner.runs,
        cached=runner.cached,
        ran=runner.ran,
        folds=cv.folds,
        seconds=time.perf_counter() - t0,
        families=cv.families,
        notes=[*base.notes, *screen.notes, *cv.notes],
        budget=budget,
    )


@dataclass
class BaselineStep:
    """Step 1: the calibrated baseline (:func:`calibrate_step`)."""

    family: Family
    best: int
    notes: list
    #: Runs and seconds it took (rows of ``Diagnosis.budget["phases"]``).
    phases: list = field(default_factory=list)
    #: Whether the time budget stopped it before its own budget.
    cut: bool = False

    @property
    def point(self):
        """The best point (``manning_n``, ``critical_angle_deg``, ``index``)."""
        return self.family.points[self.best]

    @property
    def result(self):
        """The best run."""
        return self.family.results[self.best]


def calibrate_step(runner, area, clock, *, budget=BASELINE_BUDGET):
    """Step 1, the baseline calibration, stopped early when the time budget
    would leave no run for the screen of every candidate."""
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

    log = PhaseLog(runner)
    with log.phase("baseline calibration", always=True):
        family = calibrate_baseline(runner, budget=budget, stop=out_of_time)
    notes = []
    if stopped:
        notes.append(
            f"time budget: the baseline calibration stopped after "
            f"{len(family.points)} runs"
        )
    best = family.best()
    if not at_rest(family.results[best]):
        notes.append(
            f"no baseline run came to rest within max_time "
            f"({len(family.points)} runs): the baseline is a moving flow's map"
        )
    return BaselineStep(family, best, notes, log.rows, bool(stopped))


@dataclass
class SignalsStep:
    """Steps 2 and 3: the error map of the best run and the covariate signals
    (:func:`signals_step`)."""

    emap: object
    values: dict
    kinds: dict
    sources: dict
    labels: dict
    signals: list


def signals_step(area, derived, base, *, seed=0):
    """Steps 2 and 3: where the calibrated baseline fails (its error map) and
    the covariate signals, with the null maps of the neighbouring points."""
    emap = run_error_map(area, base.result)
    values, kinds, sources, labels = area_covariates(area, derived)
    nulls = null_maps(area, base.family, base.best)
    signals = covariate_signals(
        emap,
        values,
        kinds,
        sources=sources,
        labels=labels,
        volumes=failure_volumes(area),
        null_maps=nulls,
        seed=seed,
    )
    return SignalsStep(emap, values, kinds, sources, labels, signals)
