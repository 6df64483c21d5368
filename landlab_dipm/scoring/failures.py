"""Scores of every failure on its own, and the runout length of a zone."""

import math

import numpy as np
from scipy import ndimage

from .values import _masks, _none_if_nan, accuracy_index

__all__ = ["runout_length", "per_failure_scores"]


def _node_ids(nodes, n_nodes, name):
    nodes = np.asarray(nodes)
    if nodes.dtype == bool:
        if nodes.shape != (n_nodes,):
            raise ValueError(
                f"{name} is a mask of shape {nodes.shape}, expected ({n_nodes},)"
            )
        return np.flatnonzero(nodes)
    if nodes.size and not np.issubdtype(nodes.dtype, np.integer):
        raise TypeError(f"{name} must hold node ids (integers) or be a bool mask")
    nodes = nodes.astype(np.int64).ravel()
    if nodes.size and (nodes.min() < 0 or nodes.max() >= n_nodes):
        raise ValueError(f"{name} holds node ids outside 0..{n_nodes - 1}")
    return nodes


def runout_length(mask_nodes, source_nodes, elevation, grid_geometry):
    """Horizontal travel distance of a zone from its highest source cell.

    The largest horizontal distance from the centre of the highest source
    cell (the crown) to the centre of any cell of the zone: a standard proxy
    of the runout ("horizontal travel distance from the crown"), measured in
    a straight line, not along the path.

    Parameters
    ----------
    mask_nodes, source_nodes : array_like
        The zone and the source (collapsed) cells, as node ids or as bool masks
        with one entry per node (a ``uint8`` mask must be cast to bool first,
        integers are read as node ids).
    elevation : array_like of float
        Elevation at node; NaN nodes cannot be the crown.
    grid_geometry : tuple
        ``(x0, y0, dx, nrows, ncols)``.

    Returns
    -------
    float
        Distance in map units; NaN when the zone is empty or no source cell
        has an elevation.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.array([3.0, 2.0, 1.0, 0.0])  # one row of four 10 m cells
    >>> float(runout_length([1, 2, 3], [0, 1], z, (0.0, 0.0, 10.0, 1, 4)))
    30.0
    """
    x0, y0, dx, nrows, ncols = grid_geometry
    n_nodes = int(nrows) * int(ncols)
    elevation = np.asarray(elevation, dtype=float)
    if elevation.shape != (n_nodes,):
        raise ValueError(
            f"elevation has shape {elevation.shape}, expected ({n_nodes},)"
        )
    zone = _node_ids(mask_nodes, n_nodes, "mask_nodes")
    sources = _node_ids(source_nodes, n_nodes, "source_nodes")
    sources = sources[np.isfinite(elevation[sources])]
    if zone.size == 0 or sources.size == 0:
        return math.nan
    crown = sources[np.argmax(elevation[sources])]
    rows, cols = np.divmod(zone, int(ncols))
    crow, ccol = divmod(int(crown), int(ncols))
    dist = np.hypot((cols - ccol) * dx, (rows - crow) * dx)
    return float(dist.max())


def _groups(keys):
    """Node ids of each non-negative key: ``{key: sorted node ids}``."""
    nodes = np.flatnonzero(keys >= 0)
    if nodes.size == 0:
        return {}
    order = nodes[np.argsort(keys[nodes], kind="stable")]
    values, starts = np.unique(keys[order], return_index=True)
    return dict(zip(values.tolist(), np.split(order, starts[1:]), strict=True))


def _difference(a, b):
    return None if a is None or b is None or math.isnan(a - b) else a - b


def per_failure_scores(
    simulated,
    observed,
    failure_ids_at_node,
    footprints,
    shape,
    *,
    dx,
    elevation=None,
    valid=None,
    along_path=False,
):
    """Scores of every failure (source polygon) taken on its own.

    Definitions, for failure ``k`` with source cells ``S_k`` (the nodes where
    ``failure_ids_at_node == k``):

    - observed zone ``O_k``: the 8-connected components of the observed mask
      (:func:`scipy.ndimage.label`) that hold at least one cell of ``S_k``;
    - simulated zone ``M_k``: the footprint of ``k`` (nodes its particles
      reached) together with ``S_k``;
    - ``TP_k = |M_k ∩ O_k|``; ``FP_k = |M_k \\ observed|`` (cells outside any
      observed area; cells in another failure's observed zone are not counted
      against ``k``); ``FN_k = |O_k \\ simulated_all|``, where
      ``simulated_all`` is the simulated mask together with every failure's
      ``M_k`` (a cell of ``O_k`` reached by another failure is not missed);
    - accuracy index ``TP_k / (TP_k + FP_k + FN_k) * 100``;
    - ``shares_zone_with``: the other failures with source cells in ``O_k``
      (an observed component fed by several failures).

    Parameters
    ----------
    simulated, observed : array_like of bool or uint8
        Affected nodes of the whole simulation and of the inventory.
    failure_ids_at_node : array_like of int
        Failure id of each node, -1 outside every source polygon.
    footprints : dict
        Failure id -> node ids reached by that failure's particles; footprints
        of different failures may overlap.
    shape : tuple of int
        ``(nrows, ncols)`` of the grid.
    dx : float
        Cell size (m), for the areas and runout lengths.
    elevation : array_like of float, optional
        Elevation at node; with it the runout lengths (:func:`runout_length`)
        of ``M_k`` and ``O_k`` from the highest cell of ``S_k`` are reported,
        otherwise they are ``None``.
    valid : array_like of bool, optional
        Nodes to count (those with an elevation); all by default.
    along_path : bool, optional
        With ``elevation``, also report the runouts along the flow path
        (:func:`~landlab_dipm.flowpath.runout_along_path`, AIMEC's runout
        ``s``), both measured on the corridor ``M_k ∪ O_k``:
        ``simulated_runout_path_m, observed_runout_path_m,
        runout_path_error_m`` (simulated minus observed).

    Returns
    -------
    list of dict
        One dict per failure id (sorted) with ``failure_id, tp, fp, fn,
        accuracy_index, source_cells, simulated_cells, observed_cells,
        area_error_m2`` (``(simulated_cells - observed_cells) * dx**2``),
        ``simulated_runout_m, observed_runout_m, runout_error_m`` (simulated
        minus observed) and ``shares_zone_with``; plain Python values, NaN as
        ``None``.

    Examples
    --------
    >>> import numpy as np
    >>> obs = np.array([1, 1, 1, 0, 0, 0])
    >>> ids = np.array([0, -1, -1, -1, -1, -1])
    >>> s = per_failure_scores(obs, obs, ids, {0: [1, 2]}, (1, 6), dx=2.0)
    >>> s[0]["tp"], s[0]["fp"], s[0]["fn"], s[0]["accuracy_index"]
    (3, 0, 0, 100.0)
    """
    nrows, ncols = (int(v) for v in shape)
    n_nodes = nrows * ncols
    sim_all, obs, valid = _masks(simulated, observed, valid)
    if sim_all.shape != (n_nodes,):
        raise ValueError(
            f"simulated has shape {sim_all.shape}, expected ({n_nodes},) for "
            f"shape {shape}"
        )
    ids = np.asarray(failure_ids_at_node)
    if ids.shape != (n_nodes,):
        raise ValueError(
            f"failure_ids_at_node has shape {ids.shape}, expected ({n_nodes},)"
        )
    ids = np.where(valid, ids, -1).astype(np.int64)
    if elevation is not None:
        elevation = np.asarray(elevation, dtype=float)
    geometry = (0.0, 0.0, float(dx), nrows, ncols)

    # Everything below works on node-id lists, so the cost grows with the
    # zones, not with (number of failures) x (number of nodes).
    sources = _groups(ids)
    zones = {}
    for k in footprints:
        if int(k) < 0:
            raise ValueError(f"footprints has a negative failure id {k}")
        zones[int(k)] = _node_ids(footprints[k], n_nodes, f"footprints[{k}]")
    failure_ids = sorted(set(sources) | set(zones))
    empty = np.zeros(0, dtype=np.int64)
    for k in failure_ids:
        zone = np.union1d(zones.get(k, empty), sources.get(k, empty))
        zones[k] = zone[valid[zone]]
        sim_all[zones[k]] = True

    structure = np.ones((3, 3), dtype=bool)
    labels = ndimage.label(obs.reshape(nrows, ncols), structure=structure)[0].ravel()
    components = _groups(np.where(labels > 0, labels, -1))

    scores = []
    for k in failure_ids:
        source = sources.get(k, empty)
        own = np.unique(labels[source])
        own = own[own > 0]
        obs_k = np.concatenate([empty] + [components[c] for c in own.tolist()])
        sim_k = zones[k]
        tp = int(np.count_nonzero(np.isin(labels[sim_k], own)))
        fp = int(np.count_nonzero(~obs[sim_k]))
        fn = int(np.count_nonzero(~sim_all[obs_k]))
        partners = np.unique(ids[obs_k])
        n_sim, n_obs = int(sim_k.size), int(obs_k.size)
        runs = {"simulated_runout_m": None, "observed_runout_m": None}
        if elevation is not None:
            for key, zone in (
                ("simulated_runout_m", sim_k),
                ("observed_runout_m", obs_k),
            ):
                runs[key] = _none_if_nan(
                    runout_length(zone, source, elevation, geometry)
                )
        if elevation is not None and along_path:
            runs.update(_path_runouts(sim_k, obs_k, source, elevation, geometry))
        scores.append(
            {
                "failure_id": int(k),
                "tp": tp,
                "fp": fp,
                "fn": fn,
                "accuracy_index": _none_if_nan(accuracy_index(tp, fp, fn)),
                "source_cells": int(source.size),
                "simulated_cells": n_sim,
                "observed_cells": n_obs,
                "area_error_m2": float((n_sim - n_obs) * dx * dx),
                **runs,
                "runout_error_m": _difference(
                    runs["simulated_runout_m"], runs["observed_runout_m"]
                ),
                "shares_zone_with": [int(j) for j in partners if j >= 0 and j != k],
            }
        )
        if "simulated_runout_path_m" in runs:
            scores[-1]["runout_path_error_m"] = _difference(
                runs["simulated_runout_path_m"], runs["observed_runout_path_m"]
            )
    return scores


def _path_runouts(sim_k, obs_k, source, elevation, geometry):
    """Simulated and observed runouts of one failure along its flow path."""
    from ..flowpath import runout_along_path

    n = elevation.size
    masks = {}
    for key, nodes in (("sim", sim_k), ("obs", obs_k), ("src", source)):
        masks[key] = np.zeros(n, dtype=bool)
        masks[key][nodes] = True
    corridor = masks["sim"] | masks["obs"]
    return {
        f"{name}_runout_path_m": _none_if_nan(
            runout_along_path(masks[key], corridor, masks["src"], elevation, geometry)
        )
        for name, key in (("simulated", "sim"), ("observed", "obs"))
    }
