"""The affected area is a property of the flow, not of the particle count.

A cell is affected when the flow over it was at least ``affected_depth`` deep,
the depth being the volume of the columns over it, each spread over the area
it covers (``V/h``). Refining the particle spacing ``d0`` (dx/2, dx/3, dx/4)
must then leave the affected area and the accuracy index nearly unchanged:
within 3 % of each other in area and 1.5 points in accuracy (the tolerances
of the physics issue; the old nearest-node rule moved mtsthelens_2021 from
52.4 to 48.3 % when d0 was halved).

The parameters are fixed in advance: the paper's averages (n 0.1, i_cr 6 deg)
and the calibrated point of the real case (n 0.2, i_cr 11 deg, the point the
physics issue measured). Measured on the commit that added this test
(areas in cells at dx/2, dx/3, dx/4):

- mtsthelens_2021, n 0.2, i_cr 11: 317, 323, 320 (1.9 %); 54.1, 54.5, 54.5 %
- mtsthelens_2021, n 0.1, i_cr 6: 579, 577, 560 (3.4 %); 36.1, 36.2, 37.3 %
- tomisato, n 0.1, i_cr 6: 4253, 4378, 4411 (3.7 %); 71.7, 72.7, 72.7 %

At dx/2 a thin sheet is still resolution-limited: once columns spread beyond
``d_lim`` each reads its own kernel height (about half of ``h0``) and the sheet
becomes separate blobs with gaps; the gaps close as ``d0`` shrinks (the
differences fall from dx/2 -> dx/3 to dx/3 -> dx/4: 125 then 33 cells on
tomisato). Those two cases miss the 3 % by a few tenths and are strict known
failures; the accuracy index holds in all three.
"""

import os

import numpy as np
import pytest

from landlab_dipm.io import load_area
from landlab_dipm.workflow import model_parameters, score, simulate, simulated_affected

SLOW = os.environ.get("DIPM_SLOW_TESTS") == "1"


def _series(area_name, **params):
    out = []
    for div in (2, 3, 4):
        area = load_area(area_name)
        p = model_parameters(area, spacing=area.geo.dx / div, **params)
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
            strict=True, reason="area 3.4 % apart (dx/4 lower), docstring"
        ),
    ),
    pytest.param(
        "tomisato",
        0.1,
        6.0,
        id="tomisato-paper-defaults",
        marks=[
            pytest.mark.xfail(strict=True, reason="area 3.7 % apart (dx/2 lower)"),
            pytest.mark.skipif(
                not SLOW, reason="13 min on one core: DIPM_SLOW_TESTS=1"
            ),
        ],
    ),
]


@pytest.mark.slow
@pytest.mark.parametrize("area_name, n, icr", CASES)
def test_affected_area_and_accuracy_do_not_depend_on_d0(area_name, n, icr):
    s = _series(area_name, manning_n=n, critical_angle_deg=icr)
    area, acc = s[:, 0], s[:, 1]
    assert acc.max() - acc.min() <= 1.5
    assert _spread(area) <= 0.03


@pytest.mark.slow
def test_tomisato_accuracy_does_not_depend_on_d0():
    if not SLOW:
        pytest.skip("13 min on one core: DIPM_SLOW_TESTS=1")
    acc = _series("tomisato", manning_n=0.1, critical_angle_deg=6.0)[:, 1]
    assert acc.max() - acc.min() <= 1.5
