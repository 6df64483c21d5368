"""(e) Invariance under grid rotation.

AvaFrame's ``ana1Tests/rotationTest``: the same physical case on grids of
different orientation must give the same result. Here the energy-line case
of ``test_ana_energy_line`` (its profile, release and Coulomb friction 0.4,
no pressure) is laid along directions 0, 30 and 45 degrees from the grid's x
axis; the DEM is evaluated at the rotated node positions and the release
lattice rotated with it, so the only thing that changes is the grid.

Norms: AvaFrame's (``mainRotationTest``): the differences of the energy-line
end point ``s_end``, ``z_end`` and runout angle against the 0 degree run;
and the footprints (peak flow depth over 1 cm, AIMEC's areas) compared after
rotating the rasters back, as a critical success index TP/(TP+FP+FN).

Tolerance. Each run carries the energy-line test's time-integration error
(at most ``2 courant d0`` of travel); the orientation changes the steps'
sequence, not its bound, so ``|s_diff| <= 2 * 2 courant d0`` and the angle
difference correspondingly. On planes the bilinear gradient is exact in any
orientation; on the bend it is not, but its integral along a path across
one cell is (to O(dx**2 z''') = 0 on a parabola), which leaves the end
point within the same bound. The footprint comparison samples a rotated
raster at the nearest cell: each outline cell can flip, so the CSI is
bounded below by ``(A - B/2)/(A + B/2)`` with ``A`` the footprint's cells
and ``B`` its outline cells, computed from the reference run.
"""

import math

import numpy as np
import pytest
from dipm_cases import ENERGY_LINE, run_rotation

ANGLES = (0.0, 30.0, 45.0)

#: Three runs of the energy-line case: 13 s on an idle core, over 20 s loaded.
pytestmark = pytest.mark.slow


def outline_floor(peak, threshold=0.01):
    """``(A - B/2)/(A + B/2)`` of a footprint: the nearest-cell sampling floor."""
    fp = np.nan_to_num(peak) > threshold
    pad = np.pad(fp, 1)
    inner = pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    a = int(fp.sum())
    b = int((fp & ~inner).sum())
    return (a - b / 2) / (a + b / 2)


@pytest.fixture(scope="module")
def rotation():
    return run_rotation(angles=ANGLES, keep_peaks=True)


@pytest.mark.parametrize("angle", ANGLES[1:])
def test_end_point_does_not_depend_on_grid_orientation(rotation, angle):
    r = rotation[angle]
    step = r["courant"] * r["d0"]
    bound = 2 * 2 * step
    assert abs(r["s_diff"]) <= bound, r["s_diff"]
    assert abs(r["z_diff"]) <= math.tan(math.radians(ENERGY_LINE["slope_deg"])) * bound
    ref = rotation[ANGLES[0]]
    angle_bound = math.degrees(ref["drop"] * bound / ref["s_end"] ** 2)
    assert abs(r["angle_diff"]) <= angle_bound


@pytest.mark.parametrize("angle", ANGLES[1:])
def test_footprint_does_not_depend_on_grid_orientation(rotation, angle):
    floor = outline_floor(rotation[ANGLES[0]]["peak"][0])
    assert rotation[angle]["footprint_csi"] >= floor, (
        rotation[angle]["footprint_csi"],
        floor,
    )
