"""Calibration and search over a parameter grid: best point, near-best ranges,
successive refinement and hill climbing.

:func:`calibrate` finds the best point and the near-best ranges of scored
points; :func:`refine_search` (and its generator :func:`refine_steps`) finds
a grid's best without running it all; :func:`hill_climb` moves from a point
to better grid neighbours (:func:`grid_neighbours`), the local search of the
discovery loop. Everything works on index tuples and plain numbers: nothing
here runs a model. :mod:`landlab_dipm.study` re-exports the public names.
"""

import itertools
import math

import numpy as np

__all__ = [
    "accuracy",
    "at_rest",
    "bracketing",
    "calibrate",
    "coarse_design",
    "counted",
    "default_budget",
    "grid_neighbours",
    "hill_climb",
    "refine_search",
    "refine_steps",
]


# ------------------------------------------------------------ calibration


def accuracy(result):
    """The accuracy index of a run result (NaN: none, or no result)."""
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


def counted(result):
    """The accuracy a calibration counts: NaN for a run not at rest."""
    return accuracy(result) if at_rest(result) else math.nan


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


def grid_neighbours(point, shape, *, dims=None, diagonal=False):
    """The grid points next to ``point`` inside the index grid ``shape``.

    One step of -1 or +1 along one of ``dims`` (all dimensions by default),
    dimension after dimension; with ``diagonal``, every combination of steps
    of -1, 0 or +1 over ``dims`` (not all 0), in lexicographic order of the
    steps. Other dimensions keep their index.

    Examples
    --------
    >>> grid_neighbours((0, 1), (3, 3))
    [(1, 1), (0, 0), (0, 2)]
    >>> grid_neighbours((0, 1), (3, 3), diagonal=True)
    [(0, 0), (0, 2), (1, 0), (1, 1), (1, 2)]
    >>> grid_neighbours((0, 1, 2), (2, 3, 4), dims=(2,))
    [(0, 1, 1), (0, 1, 3)]
    """
    dims = range(len(shape)) if dims is None else tuple(dims)
    if diagonal:
        steps = [s for s in itertools.product((-1, 0, 1), repeat=len(dims)) if any(s)]
    else:
        steps = []
        for k in range(len(dims)):
            for sign in (-1, 1):
                steps.append(tuple(sign if m == k else 0 for m in range(len(dims))))
    out = []
    for step in steps:
        q = list(point)
        for d, move in zip(dims, step, strict=True):
            q[d] += move
        if all(0 <= q[d] < shape[d] for d in dims):
            out.append(tuple(q))
    return out


def hill_climb(
    start,
    *,
    neighbours,
    seen,
    run,
    pick,
    rounds=None,
    stop=None,
    stop_when_visited=True,
):
    """Move from ``start`` to a better neighbour while there is one.

    Each round takes the ``neighbours(here)`` not in ``seen`` (the fresh
    ones); with none and ``stop_when_visited``, or when ``stop()`` says so
    (asked once per round, after that), it ends; else ``run(fresh)`` scores
    them (it adds them to ``seen``) and ``pick(here, polls)`` (``polls``
    every neighbour) gives the next point: ``here`` when none is better,
    which ends the climb. At most ``rounds`` rounds (no limit by default).

    Returns
    -------
    The point the climb ended at.

    Examples
    --------
    >>> f = {(i, j): -abs(i - 3) - abs(j - 1) for i in range(5) for j in range(4)}
    >>> seen = {(0, 0): f[(0, 0)]}
    >>> run = lambda pts: seen.update((p, f[p]) for p in pts)
    >>> best = lambda here, polls: max([here, *polls], key=seen.get)
    >>> hill_climb((0, 0), neighbours=lambda p: grid_neighbours(p, (5, 4)),
    ...            seen=seen, run=run, pick=best)
    (3, 1)
    """
    here = tuple(start)
    count = itertools.count() if rounds is None else range(rounds)
    for _ in count:
        polls = neighbours(here)
        fresh = [p for p in polls if p not in seen]
        if not fresh and stop_when_visited:
            break
        if stop is not None and stop():
            break
        if fresh:
            run(fresh)
        nxt = pick(here, polls)
        if nxt == here:
            break
        here = nxt
    return here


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
        settled = all(q in values for q in grid_neighbours(best, shape))
        if len(values) >= budget or (stale >= patience and settled):
            break
        rest = [
            p for p in itertools.product(*(range(k) for k in shape)) if p not in values
        ]
        pred = _predict(values, rest, shape) if rest else []
        order = np.argsort(-np.asarray(pred), kind="stable")
        stage = [rest[i] for i in order[: min(batch, budget - len(values))]]
    return best_point(), values
