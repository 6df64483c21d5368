"""The candidates' local search and the time budget of the discovery loop.

:func:`compass` is step 4's local search of a candidate (a hill climb,
:func:`~landlab_dipm.study_search.hill_climb`, over strength, i_cr and the
wet threshold); :func:`time_cap` and :func:`mark_runaway` stop the runs that
run away; :class:`Clock` says how many more runs fit in the time budget and
:class:`PhaseLog` what each step of the diagnosis spent of it.
"""

import math
import time
from contextlib import contextmanager

import numpy as np
from scipy.stats import qmc

from ..study_search import grid_neighbours, hill_climb
from .calibration import counted_accuracy, grid_job
from .candidates import ICR_VALUES, N_VALUES

__all__ = [
    "Clock",
    "PhaseLog",
    "MIN_CAP_S",
    "RUNAWAY_FACTOR",
    "SPREAD_ICR_STEPS",
    "compass",
    "mark_runaway",
    "spread",
    "spread_points",
    "time_cap",
]


def _steps(p, q):
    """Grid steps between two index tuples (L1 distance)."""
    return sum(abs(a - b) for a, b in zip(p, q, strict=True))


def compass(runner, cand, start, budget, known=None, max_time=None, *, free_n=False):
    """Local search over (strength, i_cr[, variant]) indices from ``start``
    (n fixed unless ``free_n``).

    Points are ``(strength, n, i_cr, variant)`` indices. Each round polls the
    8 neighbours of the best point in the (strength, i_cr) plane, diagonals
    included: a stronger effect needs a higher i_cr to keep the runout of the
    failures it does not touch, so the ridge of good fits runs diagonally.
    A candidate with variants of a setting (the wet threshold of a
    continuous covariate, :attr:`~.candidates.Candidate.variants`) is also
    polled one variant either side; one with a
    :class:`~.candidates.VariantGrid` (a factor for every class) one entry
    either side along each of its axes. It moves to the best of them if that is
    better and stops when none is or ``budget`` runs are spent. With
    ``free_n`` it also polls one step of ``n`` either side, so that the
    strength, i_cr and n are fitted together (the time budget's last phase,
    :func:`~.candidate_steps.candidates_step`). ``known`` points (already
    run) are not run again nor counted. Returns ``{index: result}`` of every
    point it ran or knew.
    """
    shape = (len(cand.levels), len(N_VALUES), len(ICR_VALUES), len(cand.variants))

    def job(idx):
        s, i, j, t = idx
        return grid_job(i, j, (cand.spec(s, t),), max_time)

    seen = dict(known or {})
    spent = 0

    def run(points):
        nonlocal spent
        new = [p for p in dict.fromkeys(points) if p not in seen]
        new = new[: max(0, budget - spent)]
        spent += len(new)
        for p, res in zip(new, runner.run([job(p) for p in new]), strict=True):
            seen[p] = mark_runaway(res, max_time)

    def neighbours(here):
        s, i, j, t = here
        plane = grid_neighbours(here, shape, dims=(0, 2), diagonal=True)
        polls = [(q, _steps(q, here)) for q in plane]
        polls += [((s, i, j, u), 1) for u in cand.variant_neighbours(t)]
        if free_n:
            polls += [(q, 1) for q in grid_neighbours(here, shape, dims=(1,))]
        # the axis moves first, so that a cut budget keeps them
        return [q for q, _ in sorted(polls, key=lambda qs: qs[1])]

    def better(here, polls):
        top = max(seen, key=lambda p: counted_accuracy(seen[p]))
        return (
            top if counted_accuracy(seen[top]) > counted_accuracy(seen[here]) else here
        )

    run([start])
    hill_climb(
        start,
        neighbours=neighbours,
        seen=seen,
        run=run,
        pick=better,
        stop=lambda: spent >= budget,
    )
    return seen


#: Steps of i_cr, against the effect from the calibrated baseline's, that
#: the spread start of a candidate covers (:func:`spread_points`): a
#: calibrated baseline may have bent i_cr by several degrees towards what a
#: strong missing effect does.
SPREAD_ICR_STEPS = 6


def spread_points(cand, base, count, *, seed=0):
    """``count`` grid points spread over a candidate's space, for the start
    of its local search (:func:`spread`).

    A scrambled Sobol sequence (:class:`scipy.stats.qmc.Sobol`, seeded by
    ``seed``) over the strength levels, ``i_cr`` from the calibrated
    baseline's index up to :data:`SPREAD_ICR_STEPS` steps against the effect
    (up for one that lengthens the runout), and each axis of the candidate's
    settings (its wet thresholds, or every axis of a
    :class:`~.candidates.VariantGrid`); ``n`` stays at the baseline's.
    ``base`` is the baseline's ``(n, i_cr)`` index. Returns ``(strength, n,
    i_cr, variant)`` index tuples, distinct, in the sequence's order.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> cand = SimpleNamespace(levels=(0.2, 0.5, 0.8), lengthens=1,
    ...                        variants=({}, {}, {}, {}))
    >>> pts = spread_points(cand, (5, 1), 8)
    >>> len(pts), {p[1] for p in pts}
    (8, {5})
    >>> all(1 <= p[2] <= 7 and 0 <= p[0] < 3 and 0 <= p[3] < 4 for p in pts)
    True
    """
    from .candidates import VariantGrid

    i0, j0 = base
    variants = cand.variants
    if isinstance(variants, VariantGrid):
        shape = variants.shape
    else:
        shape = (len(variants),) if len(variants) > 1 else ()
    icr = [
        j
        for j in (j0 + cand.lengthens * k for k in range(SPREAD_ICR_STEPS + 1))
        if 0 <= j < len(ICR_VALUES)
    ]
    sizes = (len(cand.levels), len(icr), *shape)
    m = max(1, math.ceil(math.log2(max(1, count) * 2)))
    u = qmc.Sobol(len(sizes), scramble=True, seed=seed).random_base2(m)
    cells = np.minimum((u * np.array(sizes)).astype(int), np.array(sizes) - 1)
    out = []
    for row in cells:
        s, k, *axes = (int(v) for v in row)
        if isinstance(variants, VariantGrid):
            t = variants.index(axes)
        else:
            t = axes[0] if axes else 0
        point = (s, i0, icr[k], t)
        if point not in out:
            out.append(point)
        if len(out) == count:
            break
    return out


def spread(runner, cand, base, count, known=None, max_time=None, *, seed=0):
    """Run the spread start of a candidate (:func:`spread_points`); returns
    ``{index: result}`` of the points it ran, ``known`` ones not run again.

    The local search (:func:`compass`) then climbs from the best point found
    so far: a candidate whose fit lies far from the calibrated baseline (a
    strong effect with ``i_cr`` raised by several degrees, a threshold far
    from the one read from the errors) is not judged by the neighbourhood
    of its screen alone.
    """
    seen = dict(known or {})
    todo = [p for p in spread_points(cand, base, count, seed=seed) if p not in seen]

    def job(idx):
        s, i, j, t = idx
        return grid_job(i, j, (cand.spec(s, t),), max_time)

    results = runner.run([job(p) for p in todo]) if todo else []
    return {
        p: mark_runaway(res, max_time) for p, res in zip(todo, results, strict=True)
    }


#: A candidate run stops at this multiple of the calibrated baseline's
#: simulated time (at least :data:`MIN_CAP_S`); still moving then, it is a
#: runaway, left out of its family.
RUNAWAY_FACTOR = 3.0
MIN_CAP_S = 600.0


def time_cap(base_result):
    from ..workflow import MODEL_PARAMETERS

    full = float(
        base_result["parameters"].get("max_time", MODEL_PARAMETERS["max_time"])
    )
    cap = max(MIN_CAP_S, RUNAWAY_FACTOR * float(base_result["simulated_time_s"]))
    cap = 10.0 * math.ceil(cap / 10.0)
    return None if cap >= full else cap


def mark_runaway(result, cap):
    """Flag a capped run that had not come to rest (once, in place)."""
    if cap is not None and not result.get("at_rest", True):
        result["runaway"] = True
    return result


class Clock:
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


class PhaseLog:
    """What each phase of a diagnosis spent: runs the runner computed
    (its ``ran``), wall-clock seconds and the candidates it served.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> runner = SimpleNamespace(ran=0)
    >>> log = PhaseLog(runner)
    >>> with log.phase("screen") as served:
    ...     runner.ran += 3
    ...     served += ["a", "b"]
    >>> with log.phase("nothing"):
    ...     pass
    >>> [(r["step"], r["runs"], r["candidates"]) for r in log.rows]
    [('screen', 3, 2)]
    """

    def __init__(self, runner):
        self.runner = runner
        self.rows = []

    @contextmanager
    def phase(self, step, *, candidates=None, always=False):
        """Time the block as phase ``step``; it fills the list it is given
        with the labels of the candidates it served (or ``candidates`` counts
        them). A phase that ran nothing and served none is left out unless
        ``always``."""
        ran, t0, served = self.runner.ran, time.perf_counter(), []
        yield served
        runs = self.runner.ran - ran
        count = len(served) if candidates is None else candidates
        if runs or count or always:
            self.rows.append(
                {
                    "step": step,
                    "runs": runs,
                    "seconds": time.perf_counter() - t0,
                    "candidates": count,
                }
            )
