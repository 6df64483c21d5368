"""(c) The energy line: a release on a slope running onto flat ground.

AvaFrame's ``ana1Tests/energyLineTest``: without pressure gradients
(``sphOption = 0``; here ``k0 = 0``) and with Coulomb friction
``mu = 0.4``, a block that moves down its steepest descent loses
``mu m g ds`` per horizontal distance ``ds`` (the bed-normal load
``m g cos(theta)`` times the along-bed distance ``ds / cos(theta)``), so::

    z0 = z + v**2 / (2 g) + mu s          (AvaFrame docs, "Energy line test")

for every column (``s`` its horizontal travel) and for the mass averages.
The mass-averaged path stops where it meets the alpha line ``z0 - mu s``.
Profile: 30 degree plane, a 60 m parabolic bend (continuous slope), flat
ground beyond ``xi = 200 m``; 1 m released in ``20 <= xi <= 60``,
``|y| <= 20``: the centre of mass (``z0 = 75.2 m``) reaches 188 m of travel,
28 m onto the flat.

Norms: AvaFrame's four indicators (``getEnergyInfo``): runout errors in
``s`` and ``z``, runout-angle error, RMSE of the velocity altitude
``z + v**2/(2 g)`` against the alpha line; and per column the largest
``|z0 - z - mu s - v**2/(2 g)|``.

Tolerance. The formulation conserves speed through changes of slope, so the
only error is the time integration, a variable-step leapfrog (kick over
``(dt_prev + dt) / 2``, move over ``dt``): exact for a constant acceleration
whatever the steps (tests/component/test_leapfrog.py), so the error comes
only from where the acceleration changes, the bend and the stop. It is
bounded by that of semi-implicit Euler, whose positions lead by half a
step's travel at the peak speed of each phase; a step's travel is at most
``courant d0``. So ``|runout_s_error| <= 2 courant d0`` (0.2 m with
AvaFrame's step, ``courant d0 = 0.1 m``), ``|runout_z_error| <= tan(30) *`` that
(0 here: the end is on flat ground), the angle error the corresponding
``atan`` change, and the velocity-altitude errors at most ``(tan(30) + mu)
2 courant d0`` (the altitude equivalent of that travel). The release is a
slab of constant thickness: the volume weights are equal. The leapfrog's
own figure (about 0.0014 of that bound: -3.3e-4 m) is measured against AvaFrame's in
``benchmarks/bench_analytic.py`` and docs/theory.md.
"""

import math

from dipm_cases import ENERGY_LINE, run_energy_line


def test_energy_line_reach_and_speed():
    res = run_energy_line()
    c = ENERGY_LINE
    step = res["courant"] * res["d0"]
    travel_bound = 2 * step
    altitude_bound = (math.tan(math.radians(c["slope_deg"])) + c["mu"]) * travel_bound
    assert res["at_rest"]
    assert res["z_end"] == 0.0  # on the flat ground: the reach is measurable
    assert abs(res["runout_s_error"]) <= travel_bound, res["runout_s_error"]
    assert abs(res["runout_z_error"]) <= altitude_bound
    # the angle of the line from start to end: atan(drop / s) moves by at
    # most drop * ds / s**2 (radians)
    angle_bound = math.degrees(res["drop"] * travel_bound / res["s_end"] ** 2)
    assert abs(res["runout_angle_error"]) <= angle_bound
    assert res["rmse_velocity_altitude"] <= altitude_bound
    assert res["max_column_velocity_altitude_error"] <= altitude_bound
