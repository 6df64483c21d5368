"""Steps 4 and 5 of the discovery loop: candidates, cross-validation, verdict.

:func:`candidates_step` proposes the candidate effects, screens each and
refines the most promising by a local search (:func:`~.local_search.
compass`); :func:`cross_validation_step` scores every candidate against the
baseline on held-out failures and gives the verdict. Each returns a
dataclass; :func:`~.diagnose.diagnose` chains them after steps 1 to 3.
"""

from dataclasses import dataclass, field

from .calibration import counted_accuracy, grid_job
from .candidates import (
    ICR_VALUES,
    N_VALUES,
    SCREEN_OFFSETS,
    SIGNIFICANCE,
    Family,
    cross_validate,
    make_folds,
    propose_candidates,
)
from .local_search import PhaseLog, compass, mark_runaway, spread, time_cap
from .runs import add_partition
from .terrain import DERIVED_UNITS

__all__ = [
    "CANDIDATE_DERIVED",
    "MIN_REFINE",
    "REPEATS",
    "SCREEN_ORDER",
    "CandidatesStep",
    "CrossValidationStep",
    "candidates_step",
    "cross_validation_step",
    "verdict",
]

#: DEM-derived covariates that also get candidates (effect names allowed).
CANDIDATE_DERIVED = {"twi": ("water_uptake",)}
#: The best screened candidates that get the local search even when their
#: screen points do not beat the calibrated baseline: the accuracy surface
#: can fall by several points in one degree of i_cr (columns that stop on a
#: footslope or run over it), so the baseline's best sits on a peak the two
#: screen points of a candidate may both miss.
MIN_REFINE = 2
#: Random splits of the cross-validation over failures.
REPEATS = 20
#: The screen's points in the order a time budget buys them, farthest from
#: the calibrated baseline first (it has bent its parameters towards what the
#: missing effect does).
SCREEN_ORDER = tuple(reversed(SCREEN_OFFSETS))


@dataclass
class CandidatesStep:
    """Step 4: the candidates, screened and refined (:func:`candidates_step`).

    ``phases`` says how the runs were spent: one dict per phase (``step``,
    ``runs`` computed, ``seconds`` of wall clock, ``candidates`` it served).
    """

    candidates: list
    screened: dict
    refined: list
    notes: list
    phases: list = field(default_factory=list)


def _propose(area, found):
    """Candidates on the area's covariates and the derived ones meant for them."""
    cand_values = {k: v for k, v in found.values.items() if found.sources[k] == "area"}
    cand_kinds = dict(found.kinds)
    for name in CANDIDATE_DERIVED:
        cand_values[name] = found.values[name]
    return [
        c
        for c in propose_candidates(
            found.emap,
            cand_values,
            cand_kinds,
            found.signals,
            labels=found.labels,
            units={**DERIVED_UNITS, **area.covariate_units},
        )
        if found.sources.get(c.covariate) == "area"
        or c.effect in CANDIDATE_DERIVED.get(c.covariate, ())
    ]


def _screen(runner, cands, base, clock, keep, cap, phases):
    """The screen of every candidate at the points of :data:`SCREEN_OFFSETS`,
    bought round by round, farthest point first (:data:`SCREEN_ORDER`): the
    first round always, each further one when it and ``keep`` runs for the
    local searches still fit the time budget (measured on the runs so far,
    the last round's candidate runs among them). Returns ``(screened,
    offsets done)``, each candidate's points in the order of
    :data:`SCREEN_OFFSETS`."""
    i0, j0 = base.point["index"]
    n_i, n_j = len(N_VALUES), len(ICR_VALUES)

    def index(c, off):
        di, dj = off
        i = min(max(i0 + di * c.lengthens, 0), n_i - 1)
        j = min(max(j0 + dj * c.lengthens, 0), n_j - 1)
        return (c.screen, i, j, c.variant)

    found, done = {}, []
    for r, off in enumerate(SCREEN_ORDER):
        jobs = {}
        for c in cands:
            idx = index(c, off)
            if (c.label, idx) not in found:
                jobs.setdefault((c.label, idx), (c, idx))
        if r and clock.affordable(runner) < len(jobs) + keep:
            break
        with phases.phase(f"screen at {off} (n, i_cr) steps") as served:
            served.extend(dict.fromkeys(label for label, _ in jobs))
            results = runner.run(
                [
                    grid_job(i, j, (c.spec(s, t),), cap)
                    for c, (s, i, j, t) in jobs.values()
                ]
            )
        for key, res in zip(jobs, results, strict=True):
            found[key] = mark_runaway(res, cap)
        done.append(off)
    screened = {}
    for c in cands:
        points = screened.setdefault(c.label, {})
        for off in SCREEN_OFFSETS:
            idx = index(c, off)
            if off in done and idx not in points:
                points[idx] = found[(c.label, idx)]
    return screened, tuple(off for off in SCREEN_OFFSETS if off in done)


def candidates_step(
    runner,
    area,
    base,
    found,
    clock,
    *,
    refine=None,
    min_refine=MIN_REFINE,
    refine_budget=16,
):
    """Step 4: propose the candidates, screen them and refine them by local
    searches (:func:`~.local_search.compass`) while the time budget lasts.

    In order:

    1. the screen (:func:`_screen`), its farthest point for every candidate
       whatever the budget, the nearer ones as they fit;
    2. the local search of every candidate that beat the calibrated baseline
       in the screen and of the best ``min_refine`` screened (at most
       ``refine``), best screened first, ``refine_budget`` runs each (times
       the axes of a candidate that searches several settings together,
       :attr:`~.candidates.Candidate.axes`): ``refine_budget // 2`` of them
       spread over its strengths, ``i_cr`` and settings
       (:func:`~.local_search.spread`), the rest climbing from the best
       point found
       (:func:`~.local_search.compass`);
    3. under a time budget, with time left: the local search of every other
       candidate, in the same order, so that none is dismissed on its screen
       alone;
    4. under a time budget, with time still left: the refined candidates
       again, best first, now with ``n`` free as well (strength, ``n`` and
       ``i_cr`` fitted together).

    Without a time budget (``clock.deadline`` None) only 1 and 2 run, all of
    them.
    """
    notes = []
    cands = _propose(area, found)
    # a candidate run whose flow is still moving long after the calibrated
    # baseline's has come to rest is running away: it is stopped and left out
    cap = time_cap(base.result)
    phases = PhaseLog(runner)
    # the screen leaves time for the local searches of ``min_refine``
    # candidates, or is cut to its farthest points
    keep = max(1, min_refine) * refine_budget
    screened, offsets = _screen(runner, cands, base, clock, keep, cap, phases)
    if offsets != SCREEN_OFFSETS:
        notes.append(
            f"time budget: every candidate screened at {len(offsets)} point(s) "
            "((n, i_cr) grid steps against the effect: "
            + ", ".join(f"({di}, {dj})" for di, dj in offsets)
            + ")"
        )

    def best_of(c):
        return max(counted_accuracy(r) for r in screened[c.label].values())

    order = sorted(cands, key=lambda c: -best_of(c))
    base_acc = counted_accuracy(base.result)
    promising = [
        c for k, c in enumerate(order) if k < min_refine or best_of(c) > base_acc
    ]
    if refine is not None:
        promising = promising[:refine]
    refined = []

    def search(c, **kw):
        left = clock.affordable(runner)
        if left < 2:
            return False
        pts = screened[c.label]
        budget = min(refine_budget * max(1, c.axes), left)
        if not kw.get("free_n"):
            # half a search spread over the candidate's space, then the
            # climb from the best point found
            k = min(refine_budget, budget) // 2
            new = spread(runner, c, base.point["index"], k, pts, cap)
            pts.update(new)
            budget -= len(new)
        top = max(pts, key=lambda p: counted_accuracy(pts[p]))
        pts.update(compass(runner, c, top, budget, pts, cap, **kw))
        return True

    with phases.phase("local search of the promising candidates") as served:
        for c in promising:
            if not search(c):
                notes.append(
                    f"time budget spent: {len(refined)} of {len(promising)} "
                    "promising candidates refined"
                )
                break
            refined.append(c.label)
            served.append(c.label)
    if clock.deadline is not None:
        limit = len(cands) if refine is None else refine
        with phases.phase("local search of the other candidates") as served:
            for c in order:
                if c.label in refined:
                    continue
                if len(refined) >= limit or not search(c):
                    break
                refined.append(c.label)
                served.append(c.label)
        with phases.phase("joint search with n free") as served:
            for c in sorted(
                (c for c in cands if c.label in refined), key=lambda c: -best_of(c)
            ):
                if not search(c, free_n=True):
                    break
                served.append(c.label)
        left = [c.label for c in cands if c.label not in refined]
        if left:
            notes.append(
                f"time budget: {len(left)} of {len(cands)} candidates judged on "
                "their screen alone (no local search): " + ", ".join(left)
            )
    return CandidatesStep(cands, screened, refined, notes, phases.rows)


@dataclass
class CrossValidationStep:
    """Step 5: every candidate cross-validated against the baseline, and the
    verdict (:func:`cross_validation_step`)."""

    records: list
    verdict: dict
    families: dict
    folds: int
    notes: list


def cross_validation_step(
    area, base, found, screen, *, folds=5, repeats=REPEATS, seed=0
):
    """Step 5: the candidates' families cross-validated over failures against
    the baseline's, ranked (significant first, then by gain), and the verdict
    (:func:`verdict`; a baseline calibration the time budget cut makes a
    signal alone inconclusive)."""
    notes = []
    baseline, best_pt, base_res = base.family, base.point, base.result
    for fam_results in [
        baseline.results,
        *[list(v.values()) for v in screen.screened.values()],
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
    base_acc = counted_accuracy(base_res)
    for c in screen.candidates:
        fam, runaways = _candidate_family(c, baseline, screen.screened[c.label])
        families[c.label] = fam
        nb = len(baseline.points)
        if len(fam.points) == nb:  # every run of the candidate ran away
            fam.add(
                {
                    "manning_n": best_pt["manning_n"],
                    "critical_angle_deg": best_pt["critical_angle_deg"],
                    "effects": [c.spec(c.screen)],
                    "settings": c.settings(c.screen),
                },
                {**base_res, "accuracy_index": None, "partition": []},
            )
        # the candidate's own best (effect on); the CV family also holds the
        # baseline's points (effect off)
        k = nb + Family(c.label, fam.points[nb:], fam.results[nb:]).best()
        own = fam.points[k]
        rec = {
            "effect": c.effect,
            "covariates": list(c.covariates),
            "label": c.label_of(own["settings"]),
            "spec": own["effects"][0],
            "parameters": {
                "manning_n": own["manning_n"],
                "critical_angle_deg": own["critical_angle_deg"],
                **{k: v for k, v in own["settings"].items() if k != "covariate"},
            },
            "accuracy_index": fam.results[k]["accuracy_index"],
            "in_sample_gain": (
                counted_accuracy(fam.results[k]) - base_acc
                if fam.results[k]["accuracy_index"] is not None
                else None
            ),
            "runaway_runs": runaways,
            "why": c.why,
            "runs": len(screen.screened[c.label]),
            "refined": c.label in screen.refined,
            "source": found.sources.get(c.covariate, "area"),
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
    found_verdict = verdict(records, found.signals, calibration_cut=base.cut)
    return CrossValidationStep(
        records, found_verdict, families, len(split[0]) if split else 0, notes
    )


def _candidate_family(c, baseline, screened):
    """The baseline's points and the candidate's runs that did not run away
    (the family cross-validated), and how many ran away."""
    fam = Family(c.label, list(baseline.points), list(baseline.results))
    runaways = 0
    for (s, i, j, t), res in sorted(screened.items()):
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
    return fam, runaways


def verdict(candidates, signals, *, calibration_cut=False):
    """The missing effect (a significant candidate) or an unexplained signal.

    A strong signal with no significant candidate is a cue to write an
    effect, unless the baseline calibration was cut short by the time budget
    (``calibration_cut``): its errors may then be those of a mis-set ``n`` or
    ``i_cr``, and the verdict is inconclusive (no covariate named).

    Examples
    --------
    >>> strong = [{"covariate": "wetness", "strong": True, "direction": "wet runs long",
    ...            "effect_size": 0.8, "statistic": "smd"}]
    >>> verdict([], strong)["covariate"]
    'wetness'
    >>> v = verdict([], strong, calibration_cut=True)
    >>> v["covariate"], v["unexplained_signals"], v["text"][:12]
    (None, ['wetness'], 'inconclusive')

    Other significant candidates are the verdict's rivals, named in its
    text: where two layers go together, the failures may not tell them apart.

    >>> two = [{"significant": True, "effect": "water_uptake", "cv_gain": 6.7,
    ...         "covariates": ["soil_depth"], "spec": "water_uptake:a",
    ...         "label": "water_uptake x soil_depth >= 2.2"},
    ...        {"significant": True, "effect": "water_uptake", "cv_gain": 5.4,
    ...         "covariates": ["wetness"], "spec": "water_uptake:b",
    ...         "label": "water_uptake x wetness >= 0.74"}]
    >>> v = verdict(two, [])
    >>> v["covariate"], [r["spec"] for r in v["rivals"]]
    ('soil_depth', ['water_uptake:b'])
    >>> v["text"][v["text"].index("; also"):]
    '; also significant: water_uptake on wetness (+5.4)'
    """
    sig = [c for c in candidates if c["significant"]]
    strong = [s for s in signals if s["strong"]]
    if sig:
        top = sig[0]
        explained = set(top["covariates"])
        left = [s for s in strong if s["covariate"] not in explained]
        keys = ("label", "effect", "covariates", "spec", "cv_gain")
        rivals = [{k: c[k] for k in keys if k in c} for c in sig[1:]]
        also = "; ".join(
            f"{c['effect']} on {' and '.join(c['covariates'])} (+{c['cv_gain']:.1f})"
            for c in sig[1:]
        )
        return {
            "missing_effect": top["effect"],
            "covariate": top["covariates"][0],
            "spec": top["spec"],
            "cv_gain": top["cv_gain"],
            "text": (
                f"{top['effect']} on {' and '.join(top['covariates'])} helps on "
                "failures it "
                f"was not fitted to: +{top['cv_gain']:.1f} accuracy points "
                "cross-validated over failures"
                + (f"; also significant: {also}" if also else "")
            ),
            "unexplained_signals": [s["covariate"] for s in left],
            "rivals": rivals,
        }
    # no candidate: a strong signal is a cue to write a new effect
    helped = {c["covariates"][0] for c in candidates if (c["cv_gain"] or 0) > 0}
    for s in strong:
        if s["covariate"] in ("volume",):
            continue
        if calibration_cut:
            return {
                "missing_effect": None,
                "covariate": None,
                "spec": None,
                "cv_gain": None,
                "text": (
                    f"inconclusive: a strong signal on {s['covariate']} "
                    f"({s['direction']}), but the time budget cut the baseline "
                    "calibration short, so a mis-set n or i_cr may be what it "
                    "shows; run again with more --minutes"
                ),
                "unexplained_signals": [x["covariate"] for x in strong],
            }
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
        "text": "nothing found: "
        + _near_miss(candidates)
        + " and no covariate signal stands out from what a mis-set n or i_cr "
        "produces",
        "unexplained_signals": [],
    }


def _near_miss(candidates):
    """What the best candidate that is not significant gained, against the
    bar it missed (:data:`~.candidates.SIGNIFICANCE`); or that none helped.

    Examples
    --------
    >>> _near_miss([{"label": "bed_entrainment x soil_depth", "cv_gain": 1.6,
    ...              "positive_folds": 0.74, "p_value": 0.08}])[:58]
    'no candidate passes on held-out failures (the best, bed_en'
    >>> _near_miss([{"label": "x", "cv_gain": -0.3}])
    'no candidate helps on held-out failures'
    """
    top = candidates[0] if candidates else None
    if top is None or not (top.get("cv_gain") or 0.0) > 0.0:
        return "no candidate helps on held-out failures"
    bar = SIGNIFICANCE
    folds = top.get("positive_folds")
    p = top.get("p_value")
    return (
        f"no candidate passes on held-out failures (the best, {top['label']}, "
        f"gains {top['cv_gain']:+.1f} points cross-validated over failures"
        + ("" if folds is None else f", in {folds:.0%} of folds")
        + ("" if p is None or p != p else f", p {p:.2g}")
        + f"; a candidate counts above +{bar['min_gain']:g} points, in "
        f"{bar['positive_folds']:.0%} of folds, p < {bar['p']:g})"
    )
