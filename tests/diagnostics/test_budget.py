"""Step 4 under a time budget, on a known accuracy surface (no simulation).

A runner that scores each candidate from a table over (strength, n, i_cr)
indices and a clock that counts runs instead of seconds: ``affordable`` is
the runs left of a fixed allowance. The numbers below are counted by hand
from the rules of :func:`~landlab_dipm.diagnostics.candidate_steps.
candidates_step`, not taken from its output.
"""

import pytest

from landlab_dipm.diagnostics import candidate_steps
from landlab_dipm.diagnostics.candidate_steps import SCREEN_ORDER, candidates_step
from landlab_dipm.diagnostics.candidates import (
    ICR_VALUES,
    N_VALUES,
    SCREEN_OFFSETS,
    Candidate,
)

BASE = (5, 5)  # (n, i_cr) indices of the calibrated baseline
BASE_ACC = 60.0


def _candidates():
    # lengthens +1: the screen moves n and i_cr up
    return [
        Candidate(
            "landcover_roughness",
            "landcover",
            {"covariate": "landcover", "classes": [k]},
            lengthens=1,
        )
        for k in (1, 2, 3)
    ]


class TableRunner:
    """Accuracy ``peak - 2 * L1 distance`` to a per-candidate peak."""

    def __init__(self, cands, peaks):
        self.where = {}
        for c, peak in zip(cands, peaks, strict=True):
            for s in range(len(c.levels)):
                self.where[c.spec(s)] = (c.label, s, peak)
        self.ran = 0
        self.run_times = []
        self.jobs = []

    def run(self, jobs):
        out = []
        for params, effects in jobs:
            label, s, (ps, pi, pj, top) = self.where[effects[0]]
            i = N_VALUES.index(params["manning_n"])
            j = ICR_VALUES.index(params["critical_angle_deg"])
            self.jobs.append((label, s, i, j))
            self.ran += 1
            self.run_times.append(1.0)
            acc = top - 2.0 * (abs(s - ps) + abs(i - pi) + abs(j - pj))
            out.append({"accuracy_index": acc, "at_rest": True})
        return out


class RunClock:
    """``affordable``: the runs left of ``allowance`` (None: no budget)."""

    def __init__(self, allowance):
        self.allowance = allowance
        self.deadline = None if allowance is None else 1.0
        self.workers = 1

    def affordable(self, runner):
        if self.allowance is None:
            return 10**9
        return max(0, self.allowance - runner.ran)


class Base:
    point = {"index": BASE, "manning_n": N_VALUES[5], "critical_angle_deg": 7.0}
    result = {
        "accuracy_index": BASE_ACC,
        "at_rest": True,
        "parameters": {"max_time": 1800.0},
        "simulated_time_s": 1000.0,
    }


@pytest.fixture
def cands(monkeypatch):
    made = _candidates()
    monkeypatch.setattr(candidate_steps, "_propose", lambda area, found: made)
    return made


# Peaks (strength, n, i_cr, accuracy): candidate 0 beats the baseline where the
# screen looks, candidates 1 and 2 peak far from every screen point (their
# screen runs score below the baseline).
PEAKS = [(2, 5, 9, 66.0), (4, 5, 5, 70.0), (0, 8, 5, 64.0)]


def _step(cands, allowance, **kw):
    runner = TableRunner(cands, PEAKS)
    step = candidates_step(
        runner, None, Base(), None, RunClock(allowance), min_refine=1, **kw
    )
    return runner, step


def test_without_a_budget_the_screen_is_whole_and_only_the_promising_are_refined(
    cands,
):
    runner, step = _step(cands, None, refine_budget=6)
    # the 5 screen points of each candidate, in the order of SCREEN_OFFSETS
    for c in cands:
        first = list(step.screened[c.label])[: len(SCREEN_OFFSETS)]
        assert [(i - BASE[0], j - BASE[1]) for _, i, j, _ in first] == list(
            SCREEN_OFFSETS
        )
    # candidate 0's screen point (0, 4) is its peak, 66 > 60: promising;
    # candidate 1's best, at (0, 1), scores 70 - 2 * (2 + 1) = 64: promising
    # too; candidate 2's best, at (2, 0) and (4, 0), is 64 - 2 * (2 + 1) = 58:
    # not promising, and with no budget it is never searched
    assert sorted(step.refined) == sorted(c.label for c in cands[:2])
    assert [r["step"] for r in step.phases][-1] == (
        "local search of the promising candidates"
    )


def test_a_budget_buys_the_farthest_screen_point_first_and_cuts_the_rest(cands):
    # 3 runs for the first round (always), then 3 + keep (1 x 6) must fit:
    # with 8 runs in all the second round does not
    runner, step = _step(cands, 8, refine_budget=6)
    assert [(i - BASE[0], j - BASE[1]) for _, _, i, j in runner.jobs[:3]] == [
        SCREEN_ORDER[0]
    ] * 3
    assert any("screened at 1 point(s)" in n for n in step.notes)
    assert runner.ran <= 8
    # the screen's row counts candidates served, the search's the one refined
    assert [(r["runs"], r["candidates"]) for r in step.phases] == [(3, 3), (5, 1)]


def test_time_left_goes_to_every_candidate_then_to_n(cands):
    # plenty of runs: the screen is whole, the promising ones are refined,
    # then candidate 2 (never promising) gets its local search from (2, 7, 5)
    # down to strength 0 (62 at n index 7), and the joint search with n free
    # finds its peak at n index 8, which no screen point has
    runner, step = _step(cands, 400, refine_budget=40)
    assert sorted(step.refined) == sorted(c.label for c in cands)
    steps = [r["step"] for r in step.phases]
    assert steps[-2:] == [
        "local search of the other candidates",
        "joint search with n free",
    ]
    pts = step.screened[cands[2].label]
    best = max(pts, key=lambda p: pts[p]["accuracy_index"])
    assert pts[best]["accuracy_index"] == 64.0
    assert best == (0, 8, 5, 0)
    # phases count every run the runner computed
    assert sum(r["runs"] for r in step.phases) == runner.ran <= 400


def test_a_budget_too_small_for_the_others_says_who_was_judged_on_its_screen(
    cands,
):
    runner, step = _step(cands, 30, refine_budget=10)
    # the screen is whole (15 runs: each round fits with keep = 10); candidate
    # 0's search takes its 10 runs (refine_budget // 2 = 5 spread points, then
    # its climb from the peak, which none of them beats, polls 5 of the 6
    # neighbours the spread did not visit); candidate 1's gets the last 5
    # (5 // 2 = 2 spread points, 3 climbing); candidate 2 is left
    assert runner.ran == 30
    assert sorted(step.refined) == sorted(c.label for c in cands[:2])
    assert step.phases[-1]["runs"] == 15
    assert any(
        "judged on their screen alone" in n and n.endswith(cands[2].label)
        for n in step.notes
    )


def test_a_budget_spent_on_the_first_search_says_how_many_were_refined(cands):
    # 15 screen runs, then candidate 0's search takes the last 10: candidate
    # 1, promising too, is not searched
    runner, step = _step(cands, 25, refine_budget=10)
    assert runner.ran == 25
    assert step.refined == [cands[0].label]
    assert "time budget spent: 1 of 2 promising candidates refined" in step.notes
