"""(b) The similarity solution of Savage and Hutter (1991).

AvaFrame's ``ana1Tests/simiSolTest`` case (``avaSimilaritySol``), run by
DIPM with Coulomb friction: a parabolic cap of 4 m (bed-normal) on the
circle of radius 80 m (measured along the slope) on a 35 degree plane, bed
friction angle 25 degrees, ``K = 1``, released from rest.

Closed form (Hutter, Siegel, Savage and Nohguchi 1993, Acta Mech. 100, 37;
derived in :class:`analytic_solutions.SimilaritySolution`)::

    h = H/(f g) (1 - ((xi - xi_c)/(Lx g))**2 - (y/(Ly f))**2)
    u = (A - C) G t + (xi - xi_c) g'/g,   v = y f'/f,
    xi_c = (A - C) G t**2 / 2,  A = sin(zeta),  C = cos(zeta) tan(delta)
    g'' = 2 K G H cos(zeta) / (Lx**2 f g**2)
    f'' = 2 K G H cos(zeta) / (Ly**2 g f**2) - C f' / ((A - C) t)

with ``g = f = 1``, ``g' = f' = 0`` at ``t = 0`` (the ODE is integrated
numerically: a semi-analytic solution, as in AvaFrame). DIPM runs with the
matching ``k0 = K cos(zeta)**2 = 0.671``.

Norms: AvaFrame's (``postProcessSimiSol``, ``relativError = True``): at
``t = 5 s`` on every 5 m cell, relative L2 and Lmax of ``h`` and of the
momentum vector ``h u`` (3D).

Tolerance, as for the dam break: the error of the exact solution displaced
by one 5 m cell along the slope (h: 0.116 L2, 0.127 Lmax; h u: 0.119,
0.165), computed here from the closed form.
"""

import math

import numpy as np
import pytest
from analytic_solutions import SimilaritySolution, error_norms
from dipm_cases import SIMILARITY, run_similarity


def one_cell_shift_errors(case=SIMILARITY, dx=5.0):
    c = case
    cos_z = math.cos(math.radians(c["zeta_deg"]))
    sol = SimilaritySolution(c["zeta_deg"], c["delta_deg"], c["H"], c["Lx"],
                             c["Ly"], t_end=c["t"] + 1)  # fmt: skip
    xmin, ymin, xmax, ymax = c["extent"]
    X, Y = np.meshgrid(np.arange(xmin, xmax + dx / 2, dx),
                       np.arange(ymin, ymax + dx / 2, dx))  # fmt: skip
    out = {}
    fields = []
    for shift in (0.0, dx):
        xi = (X - shift) / cos_z
        h = sol.h(xi, Y, c["t"])
        u, v = sol.velocity(xi, Y, c["t"])
        fields.append((h, np.stack([h * u * cos_z, h * v, -h * u * math.sin(
            math.radians(c["zeta_deg"]))], -1)))  # fmt: skip
    (h0, m0), (h1, m1) = fields
    eh = error_norms(h0, h1, dx, cos_z)
    em = error_norms(m0, m1, dx, cos_z, vector=True)
    out.update(h_l2_rel=eh["l2_rel"], h_lmax_rel=eh["lmax_rel"],
               hu_l2_rel=em["l2_rel"], hu_lmax_rel=em["lmax_rel"])  # fmt: skip
    return out


NORMS = ("h_l2_rel", "h_lmax_rel", "hu_l2_rel", "hu_lmax_rel")


@pytest.fixture(scope="module")
def similarity_run():
    return run_similarity()


@pytest.mark.parametrize("norm", NORMS)
def test_similarity_solution_within_one_cell(similarity_run, norm):
    limit = one_cell_shift_errors()[norm]
    assert similarity_run[norm] <= limit, (norm, similarity_run[norm], limit)
