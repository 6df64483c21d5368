"""(d) A pile at rest on a flat plane.

AvaFrame's flat-plane test (``ana1Tests/FPtest``, ``avaFPtest``): a pile of
4 m on a plateau of radius 20 m whose flanks fall at slope 0.1 to zero at
r = 60 m, on flat ground. The depth-averaged balance of a column at rest is
``|g K grad h| <= mu g`` (pressure gradient against Coulomb friction); with
``K = 1`` (on flat ground DIPM's matching ``k0 = K``, :mod:`dipm_cases`) and
``mu = 0.2`` the flanks' ``0.1 g`` is half the friction: the exact solution
is the initial state, for all time. (AvaFrame's configuration has
``mu = 0.1``, exactly the flank slope, where the solution is marginal; its
test plots but computes no error.)

Norms: relative L2 and Lmax of the flow thickness at the end (20 s) against
the initial one (AvaFrame's norms), the largest speed and displacement of a
column, the volume error.

Tolerance: nothing may move. A column at rest under friction stays at rest
exactly in the scheme (friction can stop but not reverse, and stops a column
whose trial speed is below ``dt g mu``), so: every speed below the rest
speed (0.01 m/s), displacements below 1 mm, the grid thickness unchanged to
1e-9 (the same volumes at the same positions scatter to the same depths),
volume to round-off.
"""

from dipm_cases import run_flat_pile

#: Measured at fccc2eb (arithmetic pair-mean weight): the outermost ring
#: (h0 of a few cm) was pushed out by its inner neighbours at up to 2.9 m/s
#: and travelled up to 10.6 m, the pair force per unit weight carrying the
#: unbounded factor (V_i + V_j) / (2 V_i). With the harmonic mean weight
#: (the push at most twice eq. 3) the pile stays at rest.


def test_gentle_pile_stays_at_rest():
    res = run_flat_pile()
    assert res["volume_error"] < 1e-12
    assert res["max_speed"] < 0.01, res["max_speed"]
    assert res["max_displacement"] < 1e-3, res["max_displacement"]
    assert res["h_l2_rel"] < 1e-9
    assert res["h_lmax_rel"] < 1e-9


def test_pile_interior_stays_at_rest():
    """The part of the pile away from its rim keeps its thickness.

    Whatever its rim does, the plateau and upper flanks (r < 40 m, h >= 2 m)
    are held by a pressure gradient of half the friction: their thickness
    must not change beyond 1 %.
    """
    res = run_flat_pile(report_inner=40.0)
    assert res["inner_h_lmax_rel"] < 0.01, res["inner_h_lmax_rel"]
