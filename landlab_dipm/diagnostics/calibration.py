"""Calibration of ``(n, i_cr)`` on the discovery loop's grid, with fixed effects.

Step 1 of the diagnosis (:func:`~.diagnose.diagnose`) and both sides of a
comparison (:func:`~.compare.compare`): :func:`calibrate_with_effects` runs
the sweeps' successive refinement (:func:`~landlab_dipm.study_search.
refine_steps`) over the :data:`~.candidates.N_VALUES` x
:data:`~.candidates.ICR_VALUES` grid, then hill climbs
(:func:`~landlab_dipm.study_search.hill_climb`) over the 8 grid neighbours.
"""

from ..study_search import grid_neighbours, hill_climb, refine_steps
from .candidates import ICR_VALUES, N_VALUES, Family
from .crossval import counted_accuracy

__all__ = [
    "BASELINE_BUDGET",
    "calibrate_baseline",
    "calibrate_with_effects",
    "counted_accuracy",
    "grid_job",
]

#: Runs of the baseline calibration (successive refinement, before the polish).
BASELINE_BUDGET = 16


def grid_job(n_idx, icr_idx, effects=(), max_time=None):
    """The ``(params, effects)`` job of a runner at grid indices ``(n, i_cr)``.

    Examples
    --------
    >>> grid_job(0, 4, ["water_uptake"])
    ({'manning_n': 0.03, 'critical_angle_deg': 6.0}, ('water_uptake',))
    """
    params = {"manning_n": N_VALUES[n_idx], "critical_angle_deg": ICR_VALUES[icr_idx]}
    if max_time is not None:
        params["max_time"] = max_time
    return params, tuple(effects)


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
        results = runner.run([grid_job(i, j, effects) for i, j in points])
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
            out.append(counted_accuracy(res))
        return out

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

    def neighbours(here):
        return grid_neighbours(here, shape, diagonal=True)

    def walk(start, rounds, pick, stop_when_visited):
        return hill_climb(
            start,
            neighbours=neighbours,
            seen=seen,
            run=objective,
            pick=pick,
            rounds=rounds,
            stop=stop,
            stop_when_visited=stop_when_visited,
        )

    def family_best(here, polls):
        return family.points[family.best()]["index"]

    def best_neighbour(here, polls):
        return max([here, *polls], key=lambda p: counted_accuracy(seen[p]))

    # polish: the 8 grid neighbours of the best, until none is better; this
    # also gives the signals their null maps (the neighbours' runs)
    walk(family_best(None, None), polish, family_best, True)
    for start in starts:
        start = tuple(int(v) for v in start)
        if start not in seen:
            if stop is not None and stop():
                break
            objective([start])
        # from each start: move to the best of the 8 grid neighbours while
        # one is better
        walk(start, climb, best_neighbour, False)
    return family


def calibrate_baseline(runner, *, budget=BASELINE_BUDGET, stop=None):
    """The baseline family (no effect), see :func:`calibrate_with_effects`."""
    return calibrate_with_effects(runner, (), budget=budget, name="baseline", stop=stop)
