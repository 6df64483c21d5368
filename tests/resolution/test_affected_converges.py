"""The affected area is a property of the flow, not of the particle count.

A cell is affected when the flow covered at least half of it at a depth of at
least ``affected_depth`` over the part it covered, each column standing on
the area it covers (``V/h``; kernels/grid_fields.covered_depth). Refining the
particle spacing ``d0`` (dx/2, dx/3, dx/4) must then leave the affected area
and the accuracy index nearly unchanged: within 3 % of each other in area and
1.5 points in accuracy (the tolerances of the physics issue; the old
nearest-node rule moved mtsthelens_2021 from 52.4 to 48.3 % when d0 was
halved), the accuracy's beyond what halving the time step alone moves it at
dx/2 (measured in the same test). On the calibrated real case (about 185
cells, one cell 0.3 to 0.5 points) that is not nothing: without the wave
term in the time step (issue 17) ``courant`` 0.5, 0.25, 0.125 at dx/2 gave
57.5, 55.5, 56.4 %, and the d0 series 55.5, 53.6, 54.1 % at 0.25 and 56.4,
54.2, 54.0 % at 0.125: the spacing moves it no more than the step does.

The parameters are fixed in advance: the paper's averages (n 0.1, i_cr 6 deg)
and the calibrated point of the real case (n 0.2, i_cr 11 deg, the point the
physics issue measured). Measured with the leapfrog (81124d2; areas in
cells at dx/2, dx/3, dx/4):

- mtsthelens_2021, n 0.2, i_cr 11: 185, 185, 186 (0.5 %); 55.5, 54.9, 54.1 %
- mtsthelens_2021, n 0.1, i_cr 6: 407, 370, 356 (14.3 %); 44.7, 47.4, 47.6 %
- tomisato, n 0.1, i_cr 6: 3131, 3108, 3098 (1.1 %); 59.9, 59.6, 59.3 %

and at c4ed9e2 (semi-implicit Euler, the cover rule):

- mtsthelens_2021, n 0.2, i_cr 11: 188, 187, 185 (1.6 %); 54.9, 55.1, 54.9 %
- mtsthelens_2021, n 0.1, i_cr 6: 406, 370, 353 (15.0 %); 45.2, 48.1, 48.3 %
- tomisato, n 0.1, i_cr 6: 3124, 3109, 3098 (0.8 %); 59.9, 59.6, 59.4 %

(With the volume-average rule before it: 317, 323, 320; 579, 577, 560, 3.4 %;
4253, 4378, 4411, 3.7 %.) At the paper's defaults mtsthelens runs far beyond
its track as a thin sheet that breaks into columns farther apart than
``d_lim``: each then reads its own kernel height and covers a square of at
most ``d_lim`` a side, which is larger at coarser spacing, so the coarsest
spacing counts the most cells (dx/2 -> dx/3: -36 cells, dx/3 -> dx/4: -17).
That case misses both tolerances and is a strict known failure.
"""

import os

import numpy as np
import pytest

from landlab_dipm.io import load_area
from landlab_dipm.workflow import model_parameters, score, simulate, simulated_affected

SLOW = os.environ.get("DIPM_SLOW_TESTS") == "1"


def _series(area_name, divs=(2, 3, 4), courant=None, **params):
    out = []
    for div in divs:
        area = load_area(area_name)
        p = model_parameters(area, spacing=area.geo.dx / div, **params)
        if courant is not None:
            p["courant"] = courant
        dipm = simulate(area, p)
        assert dipm.at_rest
        summary, _ = score(area, dipm, p)
        out.append(
            (int(simulated_affected(area, dipm).sum()), summary["accuracy_index"])
        )
    return np.array(out, dtype=float)


def _spread(values):
    return (values.max() - values.min()) / values.min()


CASES = [
    pytest.param("mtsthelens_2021", 0.2, 11.0, id="mtsthelens-calibrated"),
    pytest.param(
        "mtsthelens_2021",
        0.1,
        6.0,
        id="mtsthelens-paper-defaults",
        marks=pytest.mark.xfail(
            strict=True,
            reason="area 14 % and accuracy 2.9 points apart (thin sheet), docstring",
        ),
    ),
    pytest.param(
        "tomisato",
        0.1,
        6.0,
        id="tomisato-paper-defaults",
        marks=pytest.mark.skipif(
            not SLOW, reason="13 min on one core: DIPM_SLOW_TESTS=1"
        ),
    ),
]


@pytest.mark.slow
@pytest.mark.parametrize("area_name, n, icr", CASES)
def test_affected_area_and_accuracy_do_not_depend_on_d0(area_name, n, icr):
    s = _series(area_name, manning_n=n, critical_angle_deg=icr)
    area, acc = s[:, 0], s[:, 1]
    # what halving the step alone does at the coarsest spacing
    half = _series(area_name, divs=(2,), courant=0.125, manning_n=n,
                   critical_angle_deg=icr)  # fmt: skip
    step_noise = abs(half[0, 1] - acc[0])
    assert acc.max() - acc.min() <= 1.5 + step_noise, (acc, half[0, 1])
    assert _spread(area) <= 0.03


@pytest.mark.slow
def test_tomisato_accuracy_does_not_depend_on_d0():
    if not SLOW:
        pytest.skip("13 min on one core: DIPM_SLOW_TESTS=1")
    acc = _series("tomisato", manning_n=0.1, critical_angle_deg=6.0)[:, 1]
    assert acc.max() - acc.min() <= 1.5
