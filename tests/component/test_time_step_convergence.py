"""The time-step limits are safe: halving dt changes the result less and less.

The step is the smallest of the advection limit (``courant * d0`` per step),
the pair-spring limit (``2 courant / omega``) and the cap ``dt_max``; there is
no ``sqrt(g h)`` wave term (kernels/time_step.py says why). Runs of the same
failure with ``courant`` 0.5, 0.25 (the default) and 0.125, and with the cap
lowered, must converge: the deposit's centre and reach move less from 0.25
to 0.125 than from 0.5 to 0.25, and the default is within a small fraction
of d0 of the finer run. A tall pile slumping on flat ground, where the
springs rather than the columns' speed set the pace (the case a wave term
was for), converges the same way.
"""

import numpy as np

from landlab_dipm import DepthIntegratedParticleMethod


def _deposit(make_plane, make_patch, **kw):
    grid = make_plane(shape=(30, 60), dx=10.0, slope_deg=25.0, flat_from=250.0)
    patch = make_patch(120.0, 150.0, 30.0, 5.0, 2.0, round_patch=True)
    dipm = DepthIntegratedParticleMethod(grid, particles=patch, **kw)
    dipm.run_until_rest(max_time=200.0)
    p = dipm.particles
    w = p.volume[p.active]
    cx = float(np.average(p.x[p.active], weights=w))
    reach = float(p.x[p.active].max())
    return np.array([cx, reach]), dipm.n_steps


def test_results_converge_as_the_courant_step_halves(make_plane, make_patch):
    coarse, n1 = _deposit(make_plane, make_patch, courant=0.5)
    default, n2 = _deposit(make_plane, make_patch, courant=0.25)
    fine, n3 = _deposit(make_plane, make_patch, courant=0.125)
    assert n1 < n2 < n3
    d_coarse = np.abs(coarse - default)
    d_fine = np.abs(default - fine)
    assert np.all(d_fine <= d_coarse + 1e-9), (d_coarse, d_fine)
    assert np.all(d_fine < 0.25 * 5.0), d_fine  # within a quarter of d0


def test_the_cap_is_not_what_sets_the_result(make_plane, make_patch):
    default, _ = _deposit(make_plane, make_patch)
    capped, _ = _deposit(make_plane, make_patch, dt_max=0.02)
    assert np.all(np.abs(default - capped) < 0.25 * 5.0)


def _slump(make_plane, make_patch, **kw):
    grid = make_plane(shape=(40, 40), dx=10.0)
    pile = make_patch(200.0, 200.0, 40.0, 5.0, 10.0, round_patch=True)
    dipm = DepthIntegratedParticleMethod(
        grid, particles=pile, critical_angle_deg=3.0, **kw
    )
    dipm.run_until_rest(max_time=300.0)
    p = dipm.particles
    r = np.hypot(p.x - 200.0, p.y - 200.0)[p.active]
    w = p.volume[p.active]
    spread = float(np.sqrt(np.average(r**2, weights=w)))
    return np.array([spread, float(r.max())]), dipm.n_steps


def test_a_slumping_pile_converges_as_the_step_halves(make_plane, make_patch):
    """The springs set this step (the columns hardly move): each halving
    moves the spread and the reach by a few centimetres (measured 1.3-2.4 cm
    with the spring limit at ``2 C / omega``), where a monotone test reads
    noise; every halving must move them by less than 0.02 d0."""
    coarse, n1 = _slump(make_plane, make_patch, courant=0.5)
    default, n2 = _slump(make_plane, make_patch, courant=0.25)
    fine, n3 = _slump(make_plane, make_patch, courant=0.125)
    assert n1 < n2 < n3
    d_coarse = np.abs(coarse - default)
    d_fine = np.abs(default - fine)
    assert np.all(d_coarse < 0.02 * 5.0), d_coarse
    assert np.all(d_fine < 0.02 * 5.0), d_fine
