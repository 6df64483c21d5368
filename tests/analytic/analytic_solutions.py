"""Closed forms and error norms of the peers' analytic suite.

Written from the papers and from AvaFrame's documentation of its ``ana1Tests``
(the norms), not from AvaFrame's code. Coordinates: ``xi`` is the distance
along the inclined plane (down-slope positive), ``x = xi cos(theta)`` its
horizontal projection; thicknesses ``h`` are measured normal to the bed, as
in the depth-averaged (Savage-Hutter) equations.

The depth-averaged momentum balance on a plane of inclination ``theta`` with
Coulomb friction ``tan(delta)`` and earth-pressure coefficient ``K`` is, along
``xi`` (Savage and Hutter 1989, 1991)::

    du/dt + u du/dxi = g sin(theta) - g cos(theta) tan(delta) u/|u|
                       - g cos(theta) K dh/dxi

so the pressure term of the shallow-water solutions is ``g cos(theta) K h``.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "dam_break",
    "dam_break_window_start",
    "energy_line_errors",
    "error_norms",
    "SimilaritySolution",
]


def error_norms(reference, numerical, cell_size, cos_angle=1.0, *, vector=False):
    """L2 and Lmax norms of ``numerical - reference``, absolute and relative.

    The definitions of AvaFrame's ``ana1Tests`` documentation (module
    ana1Tests, "Deviation/difference/error computation"): on cells of side
    ``cell_size`` of a plane inclined at ``acos(cos_angle)``, each cell has
    the bed area ``cell_size**2 / cos_angle``;

    - ``l2 = sqrt(sum(|e|**2) cell_size**2 / cos_angle)``,
      ``l2_rel = l2 / L2(reference)``;
    - ``lmax = max |e|``, ``lmax_rel = lmax / max |reference|``.

    ``reference`` and ``numerical`` are arrays of scalars, or with
    ``vector=True`` of vectors with the components on the last axis (``|e|``
    is then the Euclidean norm).

    Examples
    --------
    >>> e = error_norms(np.array([1.0, 2.0]), np.array([1.0, 1.0]), 1.0)
    >>> round(e["l2_rel"], 4), e["lmax_rel"]
    (0.4472, 0.5)
    """
    ref = np.asarray(reference, dtype=float)
    num = np.asarray(numerical, dtype=float)
    if ref.shape != num.shape:
        raise ValueError(f"shapes differ: {ref.shape} vs {num.shape}")
    err2 = (num - ref) ** 2
    ref2 = ref**2
    if vector:
        err2, ref2 = err2.sum(axis=-1), ref2.sum(axis=-1)
    area = cell_size * cell_size / cos_angle
    l2 = math.sqrt(area * float(np.nansum(err2)))
    l2_ref = math.sqrt(area * float(np.nansum(ref2)))
    lmax = math.sqrt(float(np.nanmax(np.append(err2.ravel(), 0.0))))
    lmax_ref = math.sqrt(float(np.nanmax(np.append(ref2.ravel(), 0.0))))
    return {
        "l2": l2,
        "l2_rel": l2 / l2_ref if l2_ref > 0 else l2,
        "lmax": lmax,
        "lmax_rel": lmax / lmax_ref if lmax_ref > 0 else lmax,
    }


# ---------------------------------------------------------------- dam break
def _dam_break_constants(theta_deg, delta_deg, h0, g):
    theta, delta = math.radians(theta_deg), math.radians(delta_deg)
    gz = g * math.cos(theta)
    m0 = gz * (math.tan(theta) - math.tan(delta))
    return m0, math.sqrt(gz * h0), gz


def dam_break(xi, t, *, theta_deg, delta_deg, h0, g=9.81):
    """Dam break on a rough incline (Mangeney et al. 2000), front wave.

    A layer of thickness ``h0`` fills ``xi <= 0`` at rest at ``t = 0`` on a
    plane of inclination ``theta`` with bed friction angle ``delta < theta``
    and ``K = 1``. In the frame falling with the constant acceleration
    ``m0 = g cos(theta) (tan(theta) - tan(delta))`` the equations are those of
    the frictionless dam break on a flat bed, whose solution is Ritter's
    centred rarefaction. Back in the plane's frame (``c0 = sqrt(g cos(theta)
    h0)``), Mangeney et al. (2000, J. Geophys. Res. 105(B9), eqs. 20-21;
    Faccanoni and Mangeney 2012, test 2)::

        xi <= (m0 t/2 - c0) t:            h = h0,  u = m0 t
        (m0 t/2 - c0) t < xi
                   <= (m0 t/2 + 2 c0) t:  h = (2 c0 - xi/t + m0 t/2)**2 / (9 g cos)
                                          u = 2/3 (c0 + xi/t + m0 t)
        beyond:                           h = 0,   u = 0

    Derivation: with ``X = xi - m0 t**2/2`` and ``U = u - m0 t`` the system
    becomes ``h_t + (hU)_X = 0``, ``U_t + U U_X + g cos h_X = 0``; the
    Riemann invariant ``U + 2c`` (``c = sqrt(g cos h)``) is ``2 c0`` on the
    rarefaction, whose C- characteristics are ``X/t = U - c``; hence
    ``c = (2 c0 - X/t)/3`` and ``U = 2 (c0 + X/t)/3``.

    Parameters
    ----------
    xi : ndarray
        Down-slope coordinates (m), the dam at 0.
    t : float
        Time (s), >= 0.
    theta_deg, delta_deg : float
        Plane inclination and bed friction angle (degrees).
    h0 : float
        Initial thickness normal to the bed (m).

    Returns
    -------
    h, u : ndarray
        Bed-normal thickness (m) and down-slope velocity (m/s).

    Examples
    --------
    >>> h, u = dam_break(np.array([-50.0, 0.0, 100.0]), 5.0, theta_deg=22.0,
    ...                  delta_deg=21.0, h0=1.0)
    >>> [round(float(v), 3) for v in h], [round(float(v), 3) for v in u]
    ([1.0, 0.515, 0.0], [0.917, 2.622, 0.0])
    """
    xi = np.asarray(xi, dtype=float)
    m0, c0, gz = _dam_break_constants(theta_deg, delta_deg, h0, g)
    h = np.zeros_like(xi)
    u = np.zeros_like(xi)
    if t <= 0:
        h[xi <= 0] = h0
        return h, u
    tail = (0.5 * m0 * t - c0) * t
    front = (0.5 * m0 * t + 2.0 * c0) * t
    fan = (xi > tail) & (xi <= front)
    h[fan] = (2.0 * c0 - xi[fan] / t + 0.5 * m0 * t) ** 2 / (9.0 * gz)
    u[fan] = 2.0 / 3.0 * (c0 + xi[fan] / t + m0 * t)
    rest = xi <= tail
    h[rest] = h0
    u[rest] = m0 * t
    return h, u


def dam_break_window_start(t, *, theta_deg, delta_deg, h0, x_back, g=9.81):
    """Down-slope start of the window the dam-break error is measured on.

    The closed form of :func:`dam_break` holds down-slope of the wave coming
    from the back wall of the release at ``x_back < 0`` (its head is at
    ``x_back + (m0 t/2 + c0) t``). AvaFrame's damBreak test measures from
    one third of the way from that head to the tail of the front fan
    ``(m0 t/2 - c0) t``; this returns that point (same units as ``x_back``).
    """
    m0, c0, _ = _dam_break_constants(theta_deg, delta_deg, h0, g)
    rear = x_back + (0.5 * m0 * t + c0) * t
    tail = (0.5 * m0 * t - c0) * t
    return (2.0 * rear + tail) / 3.0


# ------------------------------------------------------ similarity solution
class SimilaritySolution:
    """Savage and Hutter's similarity solution of a spreading cap on an incline.

    Hutter, Siegel, Savage and Nohguchi (1993), Acta Mech. 100, 37-68 (after
    Savage and Hutter 1991): a parabolic cap of bed-normal height ``H`` on
    the ellipse of half-axes ``Lx`` (along ``xi``) and ``Ly`` released from
    rest on a plane of inclination ``zeta`` with Coulomb friction
    ``tan(delta)`` and isotropic pressure coefficient ``K``. The ansatz::

        h = H/(f g) (1 - ((xi - xi_c)/(Lx g))**2 - (y/(Ly f))**2)
        u = u_c + (xi - xi_c) g'/g,   v = y f'/f,
        u_c = (A - C) G t,   xi_c = (A - C) G t**2/2

    (``G`` gravity, ``A = sin(zeta)``, ``C = cos(zeta) tan(delta)``, ``g(t)``
    and ``f(t)`` the stretches along and across the slope) satisfies mass
    conservation exactly. Following one column, ``(xi - xi_c)/g`` and ``y/f``
    are constant, so the momentum balances (friction along the centre's
    velocity: ``-C G`` along ``xi`` and ``-C G v/u_c`` across, to first order
    in ``v/u_c``) reduce to::

        g'' = 2 K G H cos(zeta) / (Lx**2 f g**2)
        f'' = 2 K G H cos(zeta) / (Ly**2 g f**2) - C G f' / u_c

    with ``g = f = 1``, ``g' = f' = 0`` at ``t = 0``. The last term is
    singular at ``t = 0``; near it ``f = 1 + a t**2`` with
    ``2a = 2 D - 2 a C/(A - C)`` (``D`` the first term at ``t = 0``), i.e.
    ``a = D (A - C)/A``; the ODE is integrated from ``t1 = 0.01 s`` with
    that series (RK45, rtol 1e-10).

    Parameters
    ----------
    zeta_deg, delta_deg : float
        Plane inclination and bed friction angle (degrees), ``delta < zeta``.
    H, Lx, Ly : float
        Initial cap height (bed-normal) and half-axes along the slope (m).
    K : float
        Earth-pressure coefficient (1: hydrostatic).
    t_end : float
        Last time the solution is needed (s).

    Examples
    --------
    >>> s = SimilaritySolution(35.0, 25.0, 4.0, 80.0, 80.0, t_end=5.0)
    >>> round(float(s.h(np.array([s.centre(0.0)]), np.array([0.0]), 0.0)[0]), 6)
    4.0
    """

    def __init__(self, zeta_deg, delta_deg, H, Lx, Ly, *, K=1.0, g=9.81, t_end=10.0):
        self.zeta = math.radians(zeta_deg)
        self.delta = math.radians(delta_deg)
        self.H, self.Lx, self.Ly, self.K, self.G = H, Lx, Ly, K, g
        self.A = math.sin(self.zeta)
        self.C = math.cos(self.zeta) * math.tan(self.delta)
        if self.A <= self.C:
            raise ValueError("the cap does not slide: zeta <= delta")
        self._bx = 2 * K * g * H * math.cos(self.zeta) / Lx**2
        self._by = 2 * K * g * H * math.cos(self.zeta) / Ly**2
        t1 = 0.01
        a_g = 0.5 * self._bx
        a_f = 0.5 * self._by * (self.A - self.C) / self.A
        y1 = [1 + a_g * t1**2, 2 * a_g * t1, 1 + a_f * t1**2, 2 * a_f * t1]
        self._t1, self._y1, self._a = t1, np.array(y1), (a_g, a_f)
        sol = solve_ivp(
            self._rhs,
            (t1, max(t_end, 2 * t1)),
            y1,
            method="RK45",
            rtol=1e-10,
            atol=1e-12,
            dense_output=True,
        )
        if not sol.success:
            raise RuntimeError(sol.message)
        self._sol = sol

    def _rhs(self, t, y):
        g, gp, f, fp = y
        uc = (self.A - self.C) * self.G * t
        return [
            gp,
            self._bx / (f * g * g),
            fp,
            self._by / (g * f * f) - self.C * self.G * fp / uc,
        ]

    def stretches(self, t):
        """``(g, g', f, f')`` at time ``t`` (s)."""
        if t <= self._t1:
            a_g, a_f = self._a
            return 1 + a_g * t * t, 2 * a_g * t, 1 + a_f * t * t, 2 * a_f * t
        return tuple(float(v) for v in self._sol.sol(t))

    def centre(self, t):
        """Down-slope position of the cap's centre ``xi_c`` (m)."""
        return 0.5 * (self.A - self.C) * self.G * t * t

    def h(self, xi, y, t):
        """Bed-normal thickness (m) at ``(xi, y)``, 0 outside the cap."""
        g, _, f, _ = self.stretches(t)
        q = ((xi - self.centre(t)) / (self.Lx * g)) ** 2 + (y / (self.Ly * f)) ** 2
        return np.maximum(self.H / (f * g) * (1.0 - q), 0.0)

    def velocity(self, xi, y, t):
        """Velocity ``(u, v)`` along ``xi`` and ``y`` (m/s), 0 outside the cap."""
        g, gp, f, fp = self.stretches(t)
        inside = self.h(xi, y, t) > 0
        u = (self.A - self.C) * self.G * t + (xi - self.centre(t)) * gp / g
        v = y * fp / f
        return np.where(inside, u, 0.0), np.where(inside, v, 0.0)


# -------------------------------------------------------------- energy line
def energy_line_errors(s, z, u2, mu, g=9.81, *, extrapolate_cells=4, cell=5.0):
    """Errors of a mass-averaged path against the energy (alpha) line.

    For Coulomb friction ``mu`` a block that moves down its steepest descent
    loses ``mu m g ds`` of energy per horizontal distance ``ds``, so
    ``z0 = z + u**2/(2 g) + mu s`` (AvaFrame, ana1Tests documentation,
    "Energy line test"); mass averages obey the same relation. The runout
    point is where the alpha line ``z0 - mu s`` meets the path profile
    ``(s, z)`` (extended by a straight line through its last points, over
    ``extrapolate_cells * cell`` metres, if it ends before). Returned, in the
    documentation's four indicators:

    - ``runout_s_error = s_end - s_alpha`` (m),
    - ``runout_z_error = z_end - z_alpha`` (m),
    - ``runout_angle_error = gamma - alpha`` (degrees), ``gamma`` the angle of
      the line from the first to the last point of the path,
    - ``rmse_velocity_altitude``: RMSE of ``z + u2/(2 g)`` against
      ``z0 - mu s`` over the path's points (m).

    Parameters
    ----------
    s, z, u2 : ndarray
        Mass-averaged horizontal travel distance (m), elevation (m) and
        squared speed (m2/s2) at successive times, ``s[0] = 0``.
    mu : float
        Friction coefficient.
    """
    s = np.asarray(s, float)
    z = np.asarray(z, float)
    u2 = np.asarray(u2, float)
    z0 = z[0]
    line = z0 - mu * s
    d = z - line
    cross = np.flatnonzero(np.diff(np.sign(d[1:])) != 0) + 1
    if cross.size:
        i = int(cross[-1])
        s0, s1, d0, d1 = s[i], s[i + 1], d[i], d[i + 1]
        s_a = s0 + (s1 - s0) * d0 / (d0 - d1) if d0 != d1 else s1
    else:
        tail = s[-1] - s < extrapolate_cells * cell
        slope = np.polyfit(s[tail], z[tail], 1)[0] if tail.sum() > 1 else 0.0
        # z[-1] + slope (s - s[-1]) = z0 - mu s
        s_a = (z0 - z[-1] + slope * s[-1]) / (slope + mu) if slope + mu else s[-1]
    z_a = z0 - mu * s_a
    gamma = math.degrees(math.atan(abs((z[-1] - z0) / s[-1]))) if s[-1] else 0.0
    alpha = math.degrees(math.atan(mu))
    return {
        "runout_s_error": float(s[-1] - s_a),
        "runout_z_error": float(z[-1] - z_a),
        "runout_angle_error": gamma - alpha,
        "rmse_velocity_altitude": float(
            np.sqrt(np.mean((z + u2 / (2 * g) - line) ** 2))
        ),
        "s_end": float(s[-1]),
        "z_end": float(z[-1]),
        "runout_angle": gamma,
        "s_alpha": float(s_a),
        "z_alpha": float(z_a),
    }
