"""calibrate_with_effects on a known accuracy surface (no simulation).

A runner that looks the accuracy up in a table over the (n, i_cr) grid: a
broad hill the coarse search finds and, away from it, a narrow higher peak
it misses. A climb from a start point next to the peak must reach it.
"""

import numpy as np
import pytest

from landlab_dipm.diagnostics.calibration import calibrate_with_effects
from landlab_dipm.diagnostics.candidates import ICR_VALUES, N_VALUES

PEAK = (2, 3)


def _surface():
    i, j = np.meshgrid(range(len(N_VALUES)), range(len(ICR_VALUES)), indexing="ij")
    hill = 62.0 - 1.5 * np.hypot(i - 8, j - 8)
    spike = 70.0 - 10.0 * np.maximum(abs(i - PEAK[0]), abs(j - PEAK[1]))
    return np.maximum(hill, spike)


class TableRunner:
    """``run(jobs)`` with the accuracy read from a table; counts the calls."""

    def __init__(self, table):
        self.table = table
        self.asked = []

    def run(self, jobs):
        out = []
        for params, _effects in jobs:
            i = N_VALUES.index(params["manning_n"])
            j = ICR_VALUES.index(params["critical_angle_deg"])
            self.asked.append((i, j))
            out.append({"accuracy_index": float(self.table[i, j])})
        return out


def test_the_coarse_search_alone_settles_on_the_broad_hill():
    runner = TableRunner(_surface())
    fam = calibrate_with_effects(runner, budget=16)
    best = fam.points[fam.best()]["index"]
    assert best != PEAK
    assert fam.results[fam.best()]["accuracy_index"] < 70.0
    assert len(set(runner.asked)) == len(fam.points)


@pytest.mark.parametrize("start", [(2, 1), (4, 4), PEAK])
def test_a_climb_from_a_start_reaches_the_peak_next_to_it(start):
    runner = TableRunner(_surface())
    plain = len(calibrate_with_effects(TableRunner(_surface()), budget=16).points)
    fam = calibrate_with_effects(runner, budget=16, starts=[start], climb=4)
    assert fam.points[fam.best()]["index"] == PEAK
    assert fam.results[fam.best()]["accuracy_index"] == pytest.approx(70.0)
    # each climb round polls at most the 8 neighbours: a bounded extra cost
    assert len(fam.points) - plain <= 1 + 8 * 4
    assert len(set(runner.asked)) == len(fam.points)  # no point run twice


def test_a_climb_stops_at_its_round_limit():
    runner = TableRunner(_surface())
    fam = calibrate_with_effects(runner, budget=16, starts=[(2, 5)], climb=1)
    # one round moves one step towards the peak, two columns away: not there
    seen = {p["index"] for p in fam.points}
    assert (2, 4) in seen and PEAK not in seen
    assert fam.points[fam.best()]["index"] == (8, 8)
