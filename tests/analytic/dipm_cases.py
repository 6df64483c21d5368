"""DIPM runs of the five analytic cases, with their errors.

Shared by the tests in this folder and by ``benchmarks/bench_analytic.py``.
Each ``run_*`` function sets a case up after AvaFrame's ``ana1Tests`` (same
geometry and parameters where they are small enough to run in seconds, said
where scaled), runs the component and returns the errors in AvaFrame's norms
(see :mod:`analytic_solutions`).

Conventions of the formulation these runs are written against: the state
velocity ``(vx, vy)`` has the horizontal heading of the motion and the
along-bed speed as magnitude; positions are horizontal; ``h`` and the grid's
``landslide__flow_depth`` are vertical thicknesses (volume per horizontal
area). A bed-normal thickness is ``h_vertical cos(theta)``.

Coulomb friction ``mu``: ``manning_n = 1e-6`` (the component needs n > 0;
``g n**2 |v|**2 / h**(4/3)`` is then 1e-11 of gravity) and
``critical_angle_deg = atan(mu)``.

Pressure. The pair interaction is DIPM's pressure gradient: a horizontal
acceleration ``-g K0 grad_h(h_v)`` (docs/theory.md, Fig. 2), mapped onto the
bed by ``M^-1 a = a - G (G.a)/(1 + |G|**2)``. On a plane of slope
``tan(theta)`` this makes the down-slope acceleration
``-g K0 cos(theta) dh_v/dx``; with ``h_v = h/cos(theta)`` and
``dx = cos(theta) dxi`` that is ``-g (K0/cos(theta)) dh/dxi``. The
shallow-water term ``-g cos(theta) K dh/dxi`` is matched by
``K0 = K cos(theta)**2`` (:func:`k0_for_shallow_water`).
"""

import math

import numpy as np
from analytic_solutions import (
    SimilaritySolution,
    dam_break,
    dam_break_window_start,
    energy_line_errors,
    error_norms,
)
from landlab import RasterModelGrid

from landlab_dipm import DepthIntegratedParticleMethod
from landlab_dipm.kernels._config import GRAVITY
from landlab_dipm.kernels.gravity import node_gradient
from landlab_dipm.kernels.grid_fields import scatter_footprints
from landlab_dipm.kernels.interpolate import sample_bilinear
from landlab_dipm.seeding import column_area, hex_lattice

G = GRAVITY
COULOMB_N = 1e-6
#: The component's floor on column heights where it scatters them (m).
H_MIN = 1e-3

__all__ = [
    "k0_for_shallow_water",
    "run_dam_break",
    "run_energy_line",
    "run_flat_pile",
    "run_rotation",
    "run_similarity",
]


def k0_for_shallow_water(K, theta_deg):
    """DIPM's ``k0`` whose pressure term equals ``g cos(theta) K h`` on a plane.

    See the module docstring: ``K0 = K cos(theta)**2``.

    >>> round(k0_for_shallow_water(1.0, 60.0), 6)
    0.25
    """
    return K * math.cos(math.radians(theta_deg)) ** 2


def matched_spacing(n_ppk=20, kernel_radius=5.0):
    """DIPM's ``d0`` for AvaFrame's particle density.

    AvaFrame's ``MPPKR`` puts ``nPPK`` particles in a disc of radius
    ``sphKernelRadius``; a hexagonal lattice has one column per
    ``sqrt(3)/2 d0**2``. The same number of particles per area is
    ``d0 = R sqrt(2 pi / (sqrt(3) nPPK))``: 2.13 m for the suite's
    ``nPPK0 = 20``, ``R = 5 m`` (AvaFrame's dam-break and similarity
    configurations list nPPK0 = 10|20|30; the middle one is used).

    >>> round(matched_spacing(), 3)
    2.129
    """
    return kernel_radius * math.sqrt(2 * math.pi / (math.sqrt(3) * n_ppk))


#: Column spacing of every case: AvaFrame's particle density.
D0 = matched_spacing()


def matched_courant(c_max, d0, kernel_radius=5.0):
    """DIPM's ``courant`` for the step of AvaFrame's ``cMax``.

    AvaFrame (``sphKernelRadiusTimeStepping``) moves a particle at most
    ``cMax * sphKernelRadius`` per step; DIPM at most ``courant * d0``. The
    same largest displacement per step is ``courant = cMax * R / d0``.

    >>> matched_courant(0.02, 2.5)
    0.04
    """
    return c_max * kernel_radius / d0


def coulomb(mu):
    """Component keywords of Coulomb friction ``mu``."""
    return {"manning_n": COULOMB_N, "critical_angle_deg": math.degrees(math.atan(mu))}


def make_grid(x0, y0, nx, ny, dx, z_of_xy):
    """Grid with node 0 at ``(x0, y0)`` and elevation ``z_of_xy(x, y)``."""
    grid = RasterModelGrid((ny, nx), xy_spacing=dx, xy_of_lower_left=(x0, y0))
    z = z_of_xy(grid.x_of_node, grid.y_of_node)
    grid.add_field("topographic__elevation", np.asarray(z, float), at="node")
    return grid


def case_grid(extent, dx, z_of_xy):
    """Grid over ``extent = (xmin, ymin, xmax, ymax)`` (node positions)."""
    xmin, ymin, xmax, ymax = extent
    nx = int(round((xmax - xmin) / dx)) + 1
    ny = int(round((ymax - ymin) / dx)) + 1
    return make_grid(xmin, ymin, nx, ny, dx, z_of_xy)


def geometry(grid):
    """``(x0, y0, dx, nrows, ncols)`` of a grid."""
    return (
        float(grid.x_of_node[0]),
        float(grid.y_of_node[0]),
        float(grid.dx),
        int(grid.number_of_node_rows),
        int(grid.number_of_node_columns),
    )


def lattice(xmin, ymin, xmax, ymax, d0):
    """Hex lattice whose cells tile the box (points half a cell inside it)."""
    dy = math.sqrt(3.0) / 2.0 * d0
    return hex_lattice(
        xmin + d0 / 2, ymin + dy / 2, xmax - d0 / 2, ymax - dy / 2, d0,
        origin=(xmin + d0 / 2, ymin + dy / 2),
    )  # fmt: skip


def columns(x, y, h_vertical, d0):
    """The ``particles=`` mapping of columns of vertical height ``h_vertical``."""
    keep = h_vertical > 0
    hv = np.asarray(h_vertical, float)[keep]
    return {"x": x[keep], "y": y[keep], "volume": hv * column_area(d0), "h0": hv}


def bed_velocity(vx, vy, gx, gy):
    """3D velocity ``(ux, uy, uz)`` of along-bed state velocities.

    The heading ``e`` is horizontal and ``|v|`` the along-bed speed, so the
    horizontal velocity is ``v / sqrt(1 + (e.G)**2)`` and ``uz = G.u_h``.
    """
    speed = np.hypot(vx, vy)
    with np.errstate(invalid="ignore", divide="ignore"):
        slope = np.where(speed > 0, (vx * gx + vy * gy) / speed, 0.0)
    scale = 1.0 / np.sqrt(1.0 + slope**2)
    ux, uy = vx * scale, vy * scale
    return ux, uy, ux * gx + uy * gy


def momentum_fields(dipm, grid, gx, gy):
    """Node fields ``(h_v, h_v ux, h_v uy, h_v uz)`` as the component scatters.

    The component spreads each column over the square of the area it covers
    (:func:`~landlab_dipm.kernels.grid_fields.scatter_footprints`); the
    momentum uses the same squares with the weights ``V u``. As that
    function takes a volume and a height, the weights are made positive by
    a constant ``C``: spreading ``V (u + C)`` over the side
    ``sqrt(V (u + C) / (h (u + C)))`` (the column's own square) and
    subtracting ``C`` times the depth leaves ``sum V u w``.
    """
    p = dipm.particles
    geom = geometry(grid)
    side = dipm.parameters["d_lim_ratio"] * dipm.spacing
    h = np.maximum(p.h, H_MIN)

    def spread(weight, height):
        out = np.zeros(grid.number_of_nodes)
        scatter_footprints(p.x, p.y, weight, height, p.active, grid_geometry=geom,
                           depth=out, h_min=H_MIN, max_side=side)  # fmt: skip
        return out

    depth = spread(p.volume, h)
    out = [depth]
    for comp in bed_velocity(p.vx, p.vy, gx, gy):
        c = 1.0 + float(np.max(np.abs(comp), initial=0.0))
        out.append(spread(p.volume * (comp + c), h * (comp + c)) - c * depth)
    return out


# ------------------------------------------------------------- (a) dam break
DAM_BREAK = {
    "theta_deg": 22.0,
    "delta_deg": 21.0,
    "h0": 1.0,
    "x_back": -120.0,
    "half_width": 80.0,
    "t": 5.0,
    "x_end": 220.0,
    "y_band": 50.0,
    "extent": (-252.5, -152.5, 297.5, 147.5),
}


def dam_break_bed(x, case=DAM_BREAK):
    """Elevation of the dam-break plane (m)."""
    return 500.0 - np.asarray(x, float) * math.tan(math.radians(case["theta_deg"]))


def dam_break_release(x, y, case=DAM_BREAK):
    """Bed-normal release thickness of the dam break (m)."""
    inside = (x >= case["x_back"]) & (x <= 0) & (np.abs(y) <= case["half_width"])
    return np.where(inside, case["h0"], 0.0)


def run_dam_break(*, dx=5.0, d0=None, k0=None, courant=None, case=DAM_BREAK):
    """Dam break on a 22 degree plane, Coulomb friction 21 degrees (AvaFrame).

    AvaFrame's ``avaDamBreak``: 1 m (bed-normal) in ``-120 <= x <= 0``,
    ``|y| <= 80`` (horizontal metres), compared at ``t = 5 s`` with
    :func:`~analytic_solutions.dam_break` on the cells ``x_mid <= x < 220``,
    ``|y| < 50`` (``x_mid`` from :func:`dam_break_window_start`): relative
    L2 and Lmax of the bed-normal thickness ``h`` and of the down-slope
    momentum ``h u``. ``k0`` defaults to the shallow-water match of ``K = 1``,
    ``courant`` to AvaFrame's step (:func:`matched_courant`, ``cMax = 0.01``).
    """
    c = case
    th = math.radians(c["theta_deg"])
    cos_t, tan_t = math.cos(th), math.tan(th)
    d0 = D0 if d0 is None else d0
    k0 = k0_for_shallow_water(1.0, c["theta_deg"]) if k0 is None else k0
    courant = matched_courant(0.01, d0) if courant is None else courant
    grid = case_grid(c["extent"], dx, lambda x, y: dam_break_bed(x, c))
    w = c["half_width"]
    x, y = lattice(c["x_back"], -w, 0.0, w, d0)
    parts = columns(x, y, np.full(x.size, c["h0"] / cos_t), d0)
    dipm = DepthIntegratedParticleMethod(
        grid, spacing=d0, k0=k0, particles=parts, courant=courant,
        **coulomb(math.tan(math.radians(c["delta_deg"]))),
    )  # fmt: skip
    dipm.run_one_step(c["t"])
    hv, mx, _my, mz = momentum_fields(dipm, grid, -tan_t, 0.0)
    # down-slope component of the momentum: (ux, uz) . (cos, -sin)
    hu = (mx * cos_t - mz * math.sin(th)) * cos_t
    h = hv * cos_t
    x_mid = dam_break_window_start(
        c["t"], theta_deg=c["theta_deg"], delta_deg=c["delta_deg"], h0=c["h0"],
        x_back=c["x_back"] / cos_t,
    ) * cos_t  # fmt: skip
    xs, ys = grid.x_of_node, grid.y_of_node
    win = (xs >= x_mid) & (xs < c["x_end"]) & (np.abs(ys) < c["y_band"])
    h_ref, u_ref = dam_break(
        xs[win] / cos_t, c["t"], theta_deg=c["theta_deg"],
        delta_deg=c["delta_deg"], h0=c["h0"], g=G,
    )  # fmt: skip
    eh = error_norms(h_ref, h[win], dx, cos_t)
    ehu = error_norms(h_ref * u_ref, hu[win], dx, cos_t)
    return {
        "h_l2_rel": eh["l2_rel"],
        "h_lmax_rel": eh["lmax_rel"],
        "hu_l2_rel": ehu["l2_rel"],
        "hu_lmax_rel": ehu["lmax_rel"],
        "volume_error": abs(dipm.particles.total_volume() - parts["volume"].sum())
        / parts["volume"].sum(),
        "n_columns": int(x.size),
        "k0": k0,
        "d0": d0,
        "dx": dx,
        "x_mid": x_mid,
    }


# --------------------------------------------------- (b) similarity solution
SIMILARITY = {
    "zeta_deg": 35.0,
    "delta_deg": 25.0,
    "H": 4.0,
    "Lx": 80.0,
    "Ly": 80.0,
    "t": 5.0,
    "extent": (-150.0, -150.0, 200.0, 150.0),
}


def run_similarity(*, dx=5.0, d0=None, k0=None, courant=None, case=SIMILARITY):
    """Savage-Hutter similarity solution (AvaFrame's ``avaSimilaritySol``).

    Cap of 4 m (bed-normal) on the ellipse ``xi**2/80**2 + y**2/80**2 <= 1``
    (``xi = x / cos(zeta)``) on a 35 degree plane, friction 25 degrees,
    ``K = 1``; compared at ``t = 5 s`` on every cell of the grid: relative L2
    and Lmax of ``h`` and of the momentum vector ``h u`` (3D). ``courant``
    defaults to AvaFrame's step (``cMax = 0.02``).
    """
    c = case
    ze = math.radians(c["zeta_deg"])
    cos_z, tan_z = math.cos(ze), math.tan(ze)
    d0 = D0 if d0 is None else d0
    k0 = k0_for_shallow_water(1.0, c["zeta_deg"]) if k0 is None else k0
    courant = matched_courant(0.02, d0) if courant is None else courant
    sol = SimilaritySolution(c["zeta_deg"], c["delta_deg"], c["H"], c["Lx"],
                             c["Ly"], K=1.0, g=G, t_end=c["t"] + 1)  # fmt: skip
    grid = case_grid(c["extent"], dx, lambda x, y: 500.0 - x * tan_z)
    lx = c["Lx"] * cos_z
    x, y = lattice(-lx, -c["Ly"], lx, c["Ly"], d0)
    h_n = sol.h(x / cos_z, y, 0.0)
    parts = columns(x, y, h_n / cos_z, d0)
    dipm = DepthIntegratedParticleMethod(
        grid, spacing=d0, k0=k0, particles=parts, courant=courant,
        **coulomb(math.tan(math.radians(c["delta_deg"]))),
    )  # fmt: skip
    dipm.run_one_step(c["t"])
    hv, mx, my, mz = momentum_fields(dipm, grid, -tan_z, 0.0)
    xs, ys = grid.x_of_node, grid.y_of_node
    h_ref = sol.h(xs / cos_z, ys, c["t"])
    u, v = sol.velocity(xs / cos_z, ys, c["t"])
    ref = np.stack([h_ref * u * cos_z, h_ref * v, -h_ref * u * math.sin(ze)], -1)
    num = np.stack([mx, my, mz], -1) * cos_z
    eh = error_norms(h_ref, hv * cos_z, dx, cos_z)
    ehu = error_norms(ref, num, dx, cos_z, vector=True)
    return {
        "h_l2_rel": eh["l2_rel"],
        "h_lmax_rel": eh["lmax_rel"],
        "hu_l2_rel": ehu["l2_rel"],
        "hu_lmax_rel": ehu["lmax_rel"],
        "n_columns": int(parts["x"].size),
        "k0": k0,
        "d0": d0,
        "dx": dx,
    }


# ---------------------------------------------------------- (c) energy line
ENERGY_LINE = {
    "slope_deg": 30.0,
    "x_flat": 200.0,
    "transition": 60.0,
    "mu": 0.4,
    "release": (20.0, 60.0, -20.0, 20.0),
    "h0": 1.0,
    "centre": 160.0,
    "strip": (-162.5, -57.5, 167.5, 57.5),
    "square": (-162.5, -162.5, 162.5, 162.5),
}


def slope_to_flat(xi, case=ENERGY_LINE):
    """Elevation of the energy-line profile: plane, parabolic bend, flat.

    ``tan(beta) (x_f - L/2 - xi)`` above ``x_f - L``, ``tan(beta) (x_f -
    xi)**2 / (2 L)`` on the bend (continuous slope), 0 beyond ``x_f``.
    """
    t = math.tan(math.radians(case["slope_deg"]))
    xf, lt = case["x_flat"], case["transition"]
    xi = np.asarray(xi, float)
    return np.where(
        xi < xf - lt,
        t * (xf - 0.5 * lt - xi),
        np.where(xi < xf, t * (xf - xi) ** 2 / (2 * lt), 0.0),
    )


def _rotation(angle_deg):
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)


def run_energy_line(*, angle_deg=0.0, dx=5.0, d0=None, k0=0.0, chunk=0.1,
                    square=None, courant=None, case=ENERGY_LINE,
                    max_time=120.0):  # fmt: skip
    """Release on a 30 degree slope running onto flat ground, Coulomb 0.4.

    AvaFrame's energy-line test runs without pressure gradients
    (``sphOption = 0``), so does this one by default (``k0 = 0``): every
    column is then a point mass and obeys ``z0 = z + v**2/(2 g) + mu s``
    with ``s`` its horizontal travel. The profile (:func:`slope_to_flat`) is
    laid along the direction ``angle_deg`` from the x axis, about the centre
    ``(160, 0)`` of the path (the rotation case), on a strip of 335 m x 120 m
    when ``angle_deg`` is 0 and ``square`` is not True, else on a square of
    325 m. Returned: AvaFrame's four
    indicators of the mass-averaged path (:func:`energy_line_errors`), the
    largest per-column velocity-altitude error, the final particles in the
    path's frame and the peak flow depth ``peak = (values, x0, y0, dx)``
    (``landslide__max_flow_depth``, row 0 at the bottom). ``courant``
    defaults to AvaFrame's step (``cMax = 0.02``).
    """
    c = case
    d0 = D0 if d0 is None else d0
    courant = matched_courant(0.02, d0) if courant is None else courant
    ca, sa = _rotation(angle_deg)
    xc = c["centre"]
    if square is None:
        square = angle_deg != 0

    def to_path(x, y):
        return ca * x + sa * y + xc, -sa * x + ca * y

    extent = c["square"] if square else c["strip"]
    grid = case_grid(extent, dx, lambda x, y: slope_to_flat(to_path(x, y)[0], c))
    geom = geometry(grid)
    xa, xb, ya, yb = c["release"]
    xi, eta = lattice(xa, ya, xb, yb, d0)
    # bed-normal thickness h0 on the 30 degree plane, as vertical height
    hv = np.full(xi.size, c["h0"] / math.cos(math.radians(c["slope_deg"])))
    x = ca * (xi - xc) - sa * eta
    y = sa * (xi - xc) + ca * eta
    parts = columns(x, y, hv, d0)
    dipm = DepthIntegratedParticleMethod(
        grid, spacing=d0, k0=k0, particles=parts, max_time=max_time,
        courant=courant, **coulomb(c["mu"]),
    )  # fmt: skip
    z_node = grid.at_node["topographic__elevation"]
    gx, gy = node_gradient(z_node, (geom[3], geom[4]), geom[2])
    n = parts["x"].size
    vol = parts["volume"]
    px, py = parts["x"].copy(), parts["y"].copy()
    travel = np.zeros(n)
    z0 = sample_bilinear(z_node, px, py, grid_geometry=geom)
    rec = {"s": [0.0], "z": [float(np.sum(vol * z0) / vol.sum())], "u2": [0.0]}
    worst = 0.0
    while dipm.time < max_time - 1e-9:
        dipm.run_one_step(chunk)
        p = dipm.particles
        order = np.argsort(p.pid)
        x1, y1 = p.x[order], p.y[order]
        v2 = p.vx[order] ** 2 + p.vy[order] ** 2
        travel += np.hypot(x1 - px, y1 - py)
        px, py = x1, y1
        z = sample_bilinear(z_node, x1, y1, grid_geometry=geom)
        w = vol / vol.sum()
        rec["s"].append(float(np.sum(w * travel)))
        rec["z"].append(float(np.sum(w * z)))
        rec["u2"].append(float(np.sum(w * v2)))
        err = (z0 - z - c["mu"] * travel) - v2 / (2 * G)
        worst = max(worst, float(np.max(np.abs(err))))
        if dipm.at_rest:
            break
    res = energy_line_errors(rec["s"], rec["z"], rec["u2"], c["mu"], G, cell=dx)
    drop = float(rec["z"][0] - rec["z"][-1])
    xi_end, eta_end = to_path(px, py)
    peak = grid.at_node["landslide__max_flow_depth"].reshape(geom[3], geom[4])
    res.update(
        {
            "max_column_velocity_altitude_error": worst,
            "drop": drop,
            "time": dipm.time,
            "at_rest": dipm.at_rest,
            "xi_end": xi_end,
            "eta_end": eta_end,
            "volume": vol,
            "peak": (peak.copy(), geom[0], geom[1], geom[2]),
            "n_columns": n,
            "k0": k0,
            "d0": d0,
            "dx": dx,
            "courant": courant,
            "angle_deg": angle_deg,
        }
    )
    return res


# ------------------------------------------------------ (d) pile at rest
FLAT_PILE = {
    "H0": 4.0,
    "plateau": 20.0,
    "slope": 0.1,
    "mu": 0.2,
    "t": 20.0,
    "extent": (-80.0, -80.0, 80.0, 80.0),
}


def pile_thickness(r, case=FLAT_PILE):
    """The pile of AvaFrame's flat-plane test: ``H0`` on ``r <= plateau``,
    then falling at ``slope`` to 0."""
    c = case
    return np.clip(c["H0"] - (np.asarray(r) - c["plateau"]) * c["slope"], 0.0,
                   c["H0"])  # fmt: skip


def run_flat_pile(*, dx=5.0, d0=None, k0=1.0, report_inner=40.0, case=FLAT_PILE):
    """A pile whose surface is gentler than the friction angle stays put.

    AvaFrame's ``avaFPtest`` pile (4 m plateau of radius 20 m, flanks of
    slope 0.1) on a flat plane; here with ``mu = 0.2`` so that the
    hydrostatic pressure gradient ``g K |grad h| = 0.1 g`` (``K = 1``, on flat
    ground ``k0 = K``) is half the friction: the static solution is exact,
    nothing moves. Returned after ``t``: relative L2 and Lmax of the flow
    thickness against the initial one (AvaFrame's norms), the largest speed
    and displacement of a column, the volume error, and the relative Lmax of
    the thickness change on the nodes within ``report_inner`` of the centre.
    """
    c = case
    d0 = D0 if d0 is None else d0
    r_max = c["plateau"] + c["H0"] / c["slope"]
    grid = case_grid(c["extent"], dx, lambda x, y: np.zeros_like(x))
    x, y = lattice(-r_max, -r_max, r_max, r_max, d0)
    parts = columns(x, y, pile_thickness(np.hypot(x, y), c), d0)
    dipm = DepthIntegratedParticleMethod(grid, spacing=d0, k0=k0, particles=parts,
                                         **coulomb(c["mu"]))  # fmt: skip
    h_start = grid.at_node["landslide__flow_depth"].copy()
    x_start, y_start = parts["x"], parts["y"]
    vmax = 0.0
    steps = 10
    for _ in range(steps):
        dipm.run_one_step(c["t"] / steps)
        p = dipm.particles
        vmax = max(vmax, float(np.max(np.hypot(p.vx, p.vy))))
    p = dipm.particles
    order = np.argsort(p.pid)
    disp = np.hypot(p.x[order] - x_start, p.y[order] - y_start)
    h_end = grid.at_node["landslide__flow_depth"]
    e = error_norms(h_start, h_end, dx)
    inner = np.hypot(grid.x_of_node, grid.y_of_node) < report_inner
    e_inner = error_norms(h_start[inner], h_end[inner], dx)
    v0 = parts["volume"].sum()
    return {
        "h_l2_rel": e["l2_rel"],
        "h_lmax_rel": e["lmax_rel"],
        "max_speed": vmax,
        "max_displacement": float(disp.max()),
        "inner_h_lmax_rel": e_inner["lmax_rel"],
        "volume_error": abs(p.total_volume() - v0) / v0,
        "n_columns": int(parts["x"].size),
        "k0": k0,
        "d0": d0,
        "dx": dx,
    }


# ------------------------------------------------------ (e) grid rotation
def footprint_csi(rasters, angles, threshold=0.01):
    """Footprints of rotated runs against the first angle's, as a CSI.

    ``rasters[a] = (values, x0, y0, dx)`` is the peak flow thickness of the
    run whose path is turned by ``a`` degrees (row 0 at the bottom). Each is
    sampled (nearest cell) at the reference raster's cells turned by
    ``a - angles[0]`` (the raster rotation AvaFrame's rotation test does
    before its AIMEC comparison), and the footprints (``> threshold``)
    compared: ``TP / (TP + FP + FN)``. Nearest-cell sampling alone costs up
    to half a cell along the outline.
    """
    ref, x0, y0, dx = rasters[angles[0]]
    X, Y = np.meshgrid(x0 + dx * np.arange(ref.shape[1]),
                       y0 + dx * np.arange(ref.shape[0]))  # fmt: skip
    ref_fp = np.nan_to_num(ref) > threshold
    out = {}
    for a in angles:
        v, vx0, vy0, vdx = rasters[a]
        t = math.radians(a - angles[0])
        xr = math.cos(t) * X - math.sin(t) * Y
        yr = math.sin(t) * X + math.cos(t) * Y
        i = np.clip(np.rint((yr - vy0) / vdx).astype(int), 0, v.shape[0] - 1)
        j = np.clip(np.rint((xr - vx0) / vdx).astype(int), 0, v.shape[1] - 1)
        fp = np.nan_to_num(v[i, j]) > threshold
        out[a] = float((fp & ref_fp).sum() / (fp | ref_fp).sum())
    return out


def run_rotation(*, angles=(0.0, 30.0, 45.0), dx=5.0, d0=None, k0=0.0,
                 courant=None, keep_peaks=False):  # fmt: skip
    """The energy-line case on grids rotated by ``angles`` (degrees).

    AvaFrame's rotation test compares, against the reference orientation,
    the energy-line results (differences of ``s_end``, ``z_end`` and of the
    runout angle) and the peak fields (AIMEC). Returned per angle: the three
    differences, the footprint CSI of :func:`footprint_csi` against the
    first angle, and the runout difference (largest down-path coordinate of
    a final column); with ``keep_peaks`` also each run's ``peak`` raster,
    ``courant``, ``d0``, ``drop`` and ``s_end``.
    """
    runs = {
        a: run_energy_line(
            angle_deg=a, dx=dx, d0=d0, k0=k0, square=True, courant=courant
        )
        for a in angles
    }
    ref = runs[angles[0]]
    csi = footprint_csi({a: r["peak"] for a, r in runs.items()}, list(angles))
    out = {}
    for a, r in runs.items():
        out[a] = {
            "s_diff": r["s_end"] - ref["s_end"],
            "z_diff": r["z_end"] - ref["z_end"],
            "angle_diff": r["runout_angle"] - ref["runout_angle"],
            "runout_diff": float(r["xi_end"].max() - ref["xi_end"].max()),
            "footprint_csi": csi[a],
            "energy": {k: r[k] for k in ("runout_s_error", "runout_z_error",
                                         "runout_angle_error",
                                         "rmse_velocity_altitude")},
        }  # fmt: skip
        if keep_peaks:
            out[a].update({k: r[k] for k in ("peak", "courant", "d0", "drop",
                                             "s_end")})  # fmt: skip
    return out
