"""The volume account of a run: released = deposited + in motion + outflow.

The released volume and column count come from the seeding (what the
failures gave), not from the component after the run, so the account is
checked against an independent total. The rest comes from the component
(``DepthIntegratedParticleMethod.mass_balance()``), which splits the outflow
by boundary kind (over the grid edge, into no-data cells) and counts the
volume effects add (bed entrainment) apart.
"""

__all__ = ["mass_balance", "balance_line"]


def mass_balance(dipm, released_m3, n_columns):
    """The run's volume account, with its residual.

    Parameters
    ----------
    dipm : DepthIntegratedParticleMethod
        After the run (its ``mass_balance()`` gives where the volume is now).
    released_m3 : float
        Volume the failures released (sum of the seeded columns).
    n_columns : int
        Columns seeded.

    Returns
    -------
    dict
        ``released_m3, n_columns, entrained_m3`` (added by effects such as bed
        entrainment), ``deposited_m3, in_motion_m3, outflow_grid_edge_m3,
        outflow_nodata_m3, outflow_m3, residual_m3`` (released + entrained
        minus the rest) and ``relative_residual`` (over released + entrained).
    """
    mb = dipm.mass_balance()
    parts = {
        k: float(mb[k])
        for k in (
            "entrained_m3",
            "deposited_m3",
            "in_motion_m3",
            "outflow_grid_edge_m3",
            "outflow_nodata_m3",
        )
    }
    outflow = parts["outflow_grid_edge_m3"] + parts["outflow_nodata_m3"]
    total = float(released_m3) + parts["entrained_m3"]
    residual = total - parts["deposited_m3"] - parts["in_motion_m3"] - outflow
    return {
        "released_m3": float(released_m3),
        "n_columns": int(n_columns),
        **parts,
        "outflow_m3": outflow,
        "residual_m3": residual,
        "relative_residual": abs(residual) / total if total > 0 else 0.0,
    }


def balance_line(mb):
    """The account in one line for the console.

    Examples
    --------
    >>> line = balance_line({"released_m3": 100.0, "entrained_m3": 0.0,
    ...     "deposited_m3": 90.0,
    ...     "in_motion_m3": 0.0, "outflow_grid_edge_m3": 6.0,
    ...     "outflow_nodata_m3": 4.0, "relative_residual": 0.0})
    >>> line.split(" = ")[1].split(" (")[0]
    'deposited 90 + in motion 0 + outflow over the grid edge 6 + into no-data 4'
    """
    gained = mb.get("entrained_m3", 0.0)
    plus = f" + entrained {gained:.0f}" if gained else ""
    return (
        f"volume: released {mb['released_m3']:.0f}{plus} m3 = deposited "
        f"{mb['deposited_m3']:.0f} + in motion {mb['in_motion_m3']:.0f} + outflow "
        f"over the grid edge {mb['outflow_grid_edge_m3']:.0f} + into no-data "
        f"{mb['outflow_nodata_m3']:.0f} (residual {mb['relative_residual']:.2g} "
        "relative)"
    )
