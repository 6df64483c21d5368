"""Accuracy of a simulated affected area against an observed one.

The paper scores a run on the *affected area* (collapsed plus inundated
cells): every valid cell falls in one of four classes (Table 1),

================  ==================  ==================
simulated \\ real  affected            not affected
================  ==================  ==================
affected          TP                  FP
not affected      FN                  TN
================  ==================  ==================

and the accuracy index is eq. (5), ``TP / (TP + FP + FN) * 100``. The same
ratio is known as the critical success index (CSI) or threat score; it ignores
TN, so the score does not grow with the size of the unaffected surroundings.

All masks are node arrays in Landlab order (row 0 at the bottom, see
``DEVELOPERS.md``); ``valid`` restricts the count to the nodes that carry an
elevation. Results meant for reports are plain Python values with NaN written
as ``None``, so ``json.dumps(..., allow_nan=False)`` accepts them.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

__all__ = [
    "ERROR_CLASSES",
    "NODATA_CLASS",
    "PEER_SCORES",
    "Confusion",
    "confusion",
    "error_classes",
    "jsonable",
    "runout_length",
    "per_failure_scores",
    "score_summary",
]

#: Codes of :func:`error_classes`: code -> (label, colour).
ERROR_CLASSES = {
    1: ("TP", "#1a9641"),
    2: ("FP", "#fdae61"),
    3: ("FN", "#2b83ba"),
    4: ("TN", "#f0f0f0"),
}
#: The scores r.avaflow reports (Mergili et al. 2017), in ``scores.json``
#: beside the paper's accuracy index: :attr:`Confusion.csi`,
#: :attr:`Confusion.hss`, :attr:`Confusion.d2pc`, :attr:`Confusion.foc`.
PEER_SCORES = ("csi", "hss", "d2pc", "foc")
#: Code of the nodes outside ``valid`` (no data) in :func:`error_classes`.
NODATA_CLASS = 0


def _ratio(num, den):
    return num / den if den else math.nan


def _none_if_nan(value):
    return None if isinstance(value, float) and math.isnan(value) else value


def jsonable(value):
    """Plain Python copy of ``value`` (numpy scalars unwrapped, NaN -> None)."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass(frozen=True)
class Confusion:
    """Counts of the 2x2 table of simulated against observed affected cells.

    Attributes
    ----------
    tp, fp, fn, tn : int
        True positives (simulated and observed), false positives (simulated
        only), false negatives (observed only), true negatives (neither).

    Examples
    --------
    >>> c = Confusion(tp=6, fp=2, fn=2, tn=10)
    >>> round(c.accuracy_index, 2), c.precision, c.recall, round(c.cohen_kappa, 4)
    (60.0, 0.75, 0.75, 0.5833)
    """

    tp: int
    fp: int
    fn: int
    tn: int

    @property
    def total(self):
        """Number of counted cells, ``tp + fp + fn + tn``."""
        return self.tp + self.fp + self.fn + self.tn

    @property
    def accuracy_index(self):
        """Eq. (5) of the paper, ``TP / (TP + FP + FN) * 100`` (%).

        This is the critical success index (CSI, threat score) times 100, the
        measure r.avaflow reports. NaN when ``TP + FP + FN == 0`` (nothing
        simulated nor observed).
        """
        return 100.0 * _ratio(self.tp, self.tp + self.fp + self.fn)

    @property
    def precision(self):
        """``TP / (TP + FP)``: the share of the simulated area that is real."""
        return _ratio(self.tp, self.tp + self.fp)

    @property
    def recall(self):
        """``TP / (TP + FN)``: the share of the observed area simulated."""
        return _ratio(self.tp, self.tp + self.fn)

    @property
    def f1(self):
        """Harmonic mean of precision and recall, ``2TP / (2TP + FP + FN)``."""
        return _ratio(2 * self.tp, 2 * self.tp + self.fp + self.fn)

    @property
    def cohen_kappa(self):
        """Cohen's kappa, ``(p_o - p_e) / (1 - p_e)``, of the 2x2 table.

        ``p_o = (TP + TN) / N`` is the observed agreement and ``p_e`` the
        agreement expected by chance from the row and column totals,
        ``((TP + FP)(TP + FN) + (FN + TN)(FP + TN)) / N**2``. NaN when
        ``p_e == 1`` (both maps hold one class only) or the table is empty.
        """
        n = self.total
        if n == 0:
            return math.nan
        p_o = (self.tp + self.tn) / n
        p_e = (
            (self.tp + self.fp) * (self.tp + self.fn)
            + (self.fn + self.tn) * (self.fp + self.tn)
        ) / (n * n)
        return _ratio(p_o - p_e, 1.0 - p_e)

    @property
    def csi(self):
        """Critical success index ``TP / (TP + FP + FN)`` (0..1).

        The paper's accuracy index divided by 100; r.avaflow's CSI (Mergili
        et al. 2017).
        """
        return _ratio(self.tp, self.tp + self.fp + self.fn)

    @property
    def hss(self):
        """Heidke skill score of the 2x2 table (r.avaflow's HSS).

        ``2 (TP TN - FP FN) / ((TP + FN)(FN + TN) + (TP + FP)(FP + TN))``: 1 for
        a perfect map, 0 for one no better than chance, negative for worse.
        On a 2x2 table it equals Cohen's kappa. It counts TN, so it grows
        with the unaffected box around the landslide.
        """
        den = (self.tp + self.fn) * (self.fn + self.tn) + (self.tp + self.fp) * (
            self.fp + self.tn
        )
        return _ratio(2.0 * (self.tp * self.tn - self.fp * self.fn), den)

    @property
    def d2pc(self):
        """Distance to perfect classification (r.avaflow's D2PC), 0..sqrt(2).

        ``sqrt((1 - rTP)**2 + rFP**2)`` with the true positive rate
        ``rTP = TP / (TP + FN)`` and the false positive rate
        ``rFP = FP / (FP + TN)``: the distance of the run's point from the
        perfect corner (0, 1) of ROC space; 0 is perfect. NaN without
        observed or without unobserved cells.
        """
        rtp = _ratio(self.tp, self.tp + self.fn)
        rfp = _ratio(self.fp, self.fp + self.tn)
        return math.hypot(1.0 - rtp, rfp)

    @property
    def foc(self):
        """Factor of conservativeness ``(TP + FP) / (TP + FN)`` (r.avaflow's FoC).

        The simulated affected area over the observed one: above 1 the model
        overestimates the area (conservative), below 1 it underestimates it.
        """
        return _ratio(self.tp + self.fp, self.tp + self.fn)

    def as_dict(self):
        """The counts and scores as plain Python values, NaN as ``None``.

        Returns
        -------
        dict
            Keys ``tp, fp, fn, tn, accuracy_index, precision, recall, f1,
            kappa, csi, hss, d2pc, foc``.

        Examples
        --------
        >>> Confusion(0, 0, 0, 4).as_dict()["accuracy_index"] is None
        True
        """
        scores = {
            "accuracy_index": self.accuracy_index,
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
            "kappa": self.cohen_kappa,
            "csi": self.csi,
            "hss": self.hss,
            "d2pc": self.d2pc,
            "foc": self.foc,
        }
        out = {k: int(getattr(self, k)) for k in ("tp", "fp", "fn", "tn")}
        out.update({k: _none_if_nan(float(v)) for k, v in scores.items()})
        return out


def _masks(simulated, observed, valid):
    simulated = np.asarray(simulated)
    observed = np.asarray(observed)
    valid = np.ones(simulated.shape, bool) if valid is None else np.asarray(valid)
    for name, arr in (("observed", observed), ("valid", valid)):
        if arr.shape != simulated.shape:
            raise ValueError(
                f"{name} has shape {arr.shape} but simulated has shape "
                f"{simulated.shape}"
            )
    valid = valid.astype(bool)
    return simulated.astype(bool) & valid, observed.astype(bool) & valid, valid


def confusion(simulated, observed, *, valid=None):
    """Count TP, FP, FN and TN of two affected-area masks.

    Parameters
    ----------
    simulated, observed : array_like of bool or uint8
        Affected (non-zero) nodes of the simulation and of the inventory, one
        entry per node.
    valid : array_like of bool, optional
        Nodes to count (for example those with an elevation); all by default.

    Returns
    -------
    Confusion

    Raises
    ------
    ValueError
        If the arrays differ in shape.

    Examples
    --------
    >>> c = confusion([1, 1, 0, 0, 1], [1, 0, 1, 0, 1], valid=[1, 1, 1, 1, 0])
    >>> c
    Confusion(tp=1, fp=1, fn=1, tn=1)
    >>> round(c.accuracy_index, 2)
    33.33
    """
    sim, obs, valid = _masks(simulated, observed, valid)
    tp = int(np.count_nonzero(sim & obs))
    fp = int(np.count_nonzero(sim & ~obs))
    fn = int(np.count_nonzero(~sim & obs))
    tn = int(np.count_nonzero(valid)) - tp - fp - fn
    return Confusion(tp=tp, fp=fp, fn=fn, tn=tn)


def error_classes(simulated, observed, *, valid=None):
    """Classify every node as TP, FP, FN or TN (codes of :data:`ERROR_CLASSES`).

    Parameters
    ----------
    simulated, observed : array_like of bool or uint8
        Affected nodes of the simulation and of the inventory.
    valid : array_like of bool, optional
        Nodes to classify; the others get :data:`NODATA_CLASS` (0).

    Returns
    -------
    ndarray of uint8
        1 = TP, 2 = FP, 3 = FN, 4 = TN, 0 = no data.

    Examples
    --------
    >>> error_classes([1, 1, 0, 0, 1], [1, 0, 1, 0, 1],
    ...               valid=[1, 1, 1, 1, 0]).tolist()
    [1, 2, 3, 4, 0]
    """
    sim, obs, valid = _masks(simulated, observed, valid)
    out = np.full(sim.shape, NODATA_CLASS, dtype=np.uint8)
    out[valid & ~sim & ~obs] = 4
    out[~sim & obs] = 3
    out[sim & ~obs] = 2
    out[sim & obs] = 1
    return out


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
                "accuracy_index": _none_if_nan(100.0 * _ratio(tp, tp + fp + fn)),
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
    from .flowpath import runout_along_path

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


def score_summary(confusion, per_failure, parameters, area_name):
    """The score report of one run, ready for ``json.dumps``.

    Parameters
    ----------
    confusion : Confusion
        Counts over the whole area (:func:`confusion`).
    per_failure : list of dict
        :func:`per_failure_scores` of the run (may be empty).
    parameters : dict
        Parameters of the run under their project names (``manning_n``,
        ``critical_angle_deg``, ...).
    area_name : str
        Name of the study area.

    Returns
    -------
    dict
        ``{"area", "parameters", "confusion": {"tp", "fp", "fn", "tn"},
        "accuracy_index", "precision", "recall", "f1", "kappa", "csi", "hss",
        "d2pc", "foc", "per_failure"}`` in plain Python values, NaN as ``None``.

    Examples
    --------
    >>> import json
    >>> s = score_summary(Confusion(3, 1, 0, 5), [], {"manning_n": 0.1}, "demo")
    >>> s["confusion"], s["accuracy_index"]
    ({'tp': 3, 'fp': 1, 'fn': 0, 'tn': 5}, 75.0)
    >>> _ = json.dumps(s, allow_nan=False)
    """
    table = confusion.as_dict()
    return {
        "area": str(area_name),
        "parameters": jsonable(dict(parameters)),
        "confusion": {k: table[k] for k in ("tp", "fp", "fn", "tn")},
        **{
            k: table[k]
            for k in ("accuracy_index", "precision", "recall", "f1", "kappa")
        },
        **{k: table[k] for k in PEER_SCORES},
        "per_failure": jsonable(list(per_failure)),
    }
