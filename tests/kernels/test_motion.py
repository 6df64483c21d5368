import math

import numpy as np
import pytest

from landlab_dipm.kernels.gravity import bed_gravity, node_gradient
from landlab_dipm.kernels.motion import (
    NODATA_WALL,
    STATUS_BLOCKED,
    STATUS_LEFT,
    STATUS_NODATA,
    STATUS_OK,
    advance,
)

G = 9.80665


def test_bed_gravity_is_the_horizontal_part_of_g_sin_theta_along_the_bed():
    # On a plane of inclination theta the tangential gravity g sin(theta)
    # points down the slope line, which rises at theta from the horizontal:
    # its horizontal part is g sin(theta) cos(theta).
    for deg in (0, 10, 30, 60):
        r = math.radians(deg)
        ax, ay, cos_t = bed_gravity(math.tan(r), 0.0, G)
        assert -ax == pytest.approx(G * math.sin(r) * math.cos(r), abs=1e-12)
        assert ay == 0.0
        assert cos_t == pytest.approx(math.cos(r), rel=1e-12)


def test_along_bed_speed_gains_g_sin_theta_dt_on_a_plane():
    # Frictionless, from rest, one step on a 30 deg plane: the stored
    # (along-bed) speed is dt g sin(theta), the column moves dt times its
    # horizontal speed dt g sin(theta) cos(theta).
    r = math.radians(30.0)
    grad = _plane(sx=-math.tan(r))
    x, y, vx, vy = (np.array([v]) for v in (2.0, 2.0, 0.0, 0.0))
    one = np.ones(1)
    advance(
        x, y, vx, vy, accel=(0 * one, 0 * one), h=one, n=1e-12 * one,
        tan_icr=0 * one, active=np.ones(1, bool), bed_gradient=grad,
        grid_geometry=(0.0, 0.0, 1.0, 5, 5), dt=0.01, gravity=G,
    )  # fmt: skip
    assert vx[0] == pytest.approx(0.01 * G * math.sin(r), rel=1e-9)
    assert x[0] - 2.0 == pytest.approx(1e-4 * G * math.sin(r) * math.cos(r), rel=1e-9)


def test_speed_along_the_bed_carries_through_a_change_of_slope():
    # A column moving at S = 3 m/s along the bed of a 45 deg plane, stepped
    # onto flat ground without friction or gravity acting along its path
    # (it moves across a plane that slopes in y): its along-bed speed stays
    # 3 m/s, its heading stays +x.
    grad = (np.zeros(25), np.full(25, 0.0))
    x, y, vx, vy = (np.array([v]) for v in (2.0, 2.0, 3.0, 0.0))
    one = np.ones(1)
    advance(
        x, y, vx, vy, accel=(0 * one, 0 * one), h=one, n=1e-12 * one,
        tan_icr=0 * one, active=np.ones(1, bool), bed_gradient=grad,
        grid_geometry=(0.0, 0.0, 1.0, 5, 5), dt=0.01, gravity=G,
    )  # fmt: skip
    assert vx[0] == pytest.approx(3.0, rel=1e-9) and vy[0] == 0.0
    assert x[0] - 2.0 == pytest.approx(0.03, rel=1e-9)


def _plane(shape=(5, 5), dx=1.0, sx=-0.5):
    nr, nc = shape
    x = np.tile(np.arange(nc) * dx, nr)
    return node_gradient(sx * x, shape, dx)


def _two_columns(nodata=0):
    grad = _plane()
    grad[0][12] = np.nan  # NaN ground at the centre node (2, 2)
    # one about to leave over the right edge, one about to step next to NaN
    x = np.array([3.9, 0.95])
    y = np.array([2.0, 2.0])
    vx = np.array([5.0, 1.0])
    vy = np.zeros(2)
    active = np.ones(2, bool)
    one = np.ones(2)
    node, status = advance(
        x, y, vx, vy, accel=(0 * one, 0 * one), h=one, n=0.01 * one,
        tan_icr=0 * one, active=active, bed_gradient=grad,
        grid_geometry=(0.0, 0.0, 1.0, 5, 5), dt=0.1, nodata=nodata,
    )  # fmt: skip
    return x, vx, active, status


def test_leaving_the_grid_and_nan_ground_deactivate():
    x, _, active, status = _two_columns()
    assert status.tolist() == [STATUS_LEFT, STATUS_NODATA]
    assert active.tolist() == [False, False]


def test_a_wall_of_nan_ground_stops_a_column_where_it_was():
    x, vx, active, status = _two_columns(NODATA_WALL)
    assert status.tolist() == [STATUS_LEFT, STATUS_BLOCKED]
    assert active.tolist() == [False, True]
    assert x[1] == 0.95 and vx[1] == 0.0


def test_inactive_untouched():
    grad = _plane()
    x = np.array([2.0])
    y = np.array([2.0])
    vx = np.zeros(1)
    vy = np.zeros(1)
    one = np.ones(1)
    _, status = advance(
        x,
        y,
        vx,
        vy,
        accel=(one, one),
        h=one,
        n=one,
        tan_icr=0 * one,
        active=np.zeros(1, bool),
        bed_gradient=grad,
        grid_geometry=(0.0, 0.0, 1.0, 5, 5),
        dt=0.1,
    )
    assert status[0] == STATUS_OK and x[0] == 2.0 and vx[0] == 0.0


def test_skipping_the_ground_test_changes_nothing_where_there_is_no_nan():
    """``has_nodata=False`` drops a test that is false on ground without NaN."""
    out = []
    for has_nodata in (True, False):
        grad = _plane(sx=-0.8)
        x = np.array([0.3, 1.7, 3.2])
        y = np.array([0.4, 2.5, 3.9])
        vx = np.array([2.0, -1.0, 0.5])
        vy = np.array([0.5, 1.5, -2.0])
        one = np.ones(3)
        node, status = advance(
            x, y, vx, vy, accel=(0.3 * one, -0.2 * one), h=one, n=0.05 * one,
            tan_icr=0.1 * one, active=np.ones(3, bool), bed_gradient=grad,
            grid_geometry=(0.0, 0.0, 1.0, 5, 5), dt=0.1, has_nodata=has_nodata,
        )  # fmt: skip
        out.append(np.concatenate([x, y, vx, vy, node, status]))
    assert np.array_equal(out[0], out[1])
