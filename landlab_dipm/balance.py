"""The volume account of a run: released = deposited + in motion + outflow.

The released volume and column count come from the seeding (what the
failures gave), not from the component after the run, so the account is
checked against an independent total. The component's own account
(``DepthIntegratedParticleMethod.mass_balance()``) splits the outflow by
boundary kind: over the grid edge, and into no-data cells.
"""

import numpy as np

__all__ = ["mass_balance", "balance_line", "BOUNDARY_KINDS"]

BOUNDARY_KINDS = ("grid_edge", "nodata")


def _component_account(dipm):
    """``(deposited, in_motion, {kind: outflow})`` from the component."""
    if hasattr(dipm, "mass_balance"):
        mb = dipm.mass_balance()
        out = {
            "grid_edge": float(mb["outflow_grid_edge_m3"]),
            "nodata": float(mb["outflow_nodata_m3"]),
        }
        return float(mb["deposited_m3"]), float(mb["in_motion_m3"]), out
    # Component without mass_balance(): every outflow went over the grid edge
    # (no-data cells were closed nodes the columns left through).
    p = dipm.particles
    active = np.asarray(p.active, dtype=bool)
    speed = np.hypot(p.vx, p.vy)
    rest = float(dipm.parameters["rest_speed"])
    volume = np.asarray(p.volume, dtype=float)
    moving = active & (speed >= rest)
    deposited = float(volume[active & ~moving].sum())
    return (
        deposited,
        float(volume[moving].sum()),
        {"grid_edge": float(dipm.outflow_volume), "nodata": 0.0},
    )


def mass_balance(dipm, released_m3, n_columns):
    """The run's volume account, with its residual.

    Parameters
    ----------
    dipm : DepthIntegratedParticleMethod
        After the run.
    released_m3 : float
        Volume the failures released (sum of the seeded columns).
    n_columns : int
        Columns seeded.

    Returns
    -------
    dict
        ``released_m3, n_columns, deposited_m3, in_motion_m3,
        outflow_grid_edge_m3, outflow_nodata_m3, outflow_m3, residual_m3``
        (released minus the rest) and ``relative_residual`` (over released).
    """
    deposited, moving, out = _component_account(dipm)
    outflow = sum(out.values())
    residual = float(released_m3) - deposited - moving - outflow
    return {
        "released_m3": float(released_m3),
        "n_columns": int(n_columns),
        "deposited_m3": deposited,
        "in_motion_m3": moving,
        "outflow_grid_edge_m3": out["grid_edge"],
        "outflow_nodata_m3": out["nodata"],
        "outflow_m3": outflow,
        "residual_m3": residual,
        "relative_residual": abs(residual) / released_m3 if released_m3 > 0 else 0.0,
    }


def balance_line(mb):
    """The account in one line for the console.

    Examples
    --------
    >>> line = balance_line({"released_m3": 100.0, "deposited_m3": 90.0,
    ...     "in_motion_m3": 0.0, "outflow_grid_edge_m3": 6.0,
    ...     "outflow_nodata_m3": 4.0, "relative_residual": 0.0})
    >>> line.split(" = ")[1].split(" (")[0]
    'deposited 90 + in motion 0 + outflow over the grid edge 6 + into no-data 4'
    """
    return (
        f"volume: released {mb['released_m3']:.0f} m3 = deposited "
        f"{mb['deposited_m3']:.0f} + in motion {mb['in_motion_m3']:.0f} + outflow "
        f"over the grid edge {mb['outflow_grid_edge_m3']:.0f} + into no-data "
        f"{mb['outflow_nodata_m3']:.0f} (residual {mb['relative_residual']:.2g} "
        "relative)"
    )
