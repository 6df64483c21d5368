"""The confusion table of a run, its scores, error classes and report."""

import math
from dataclasses import dataclass

import numpy as np

from .values import _masks, _none_if_nan, _ratio, accuracy_index, jsonable

__all__ = [
    "ERROR_CLASSES",
    "NODATA_CLASS",
    "PEER_SCORES",
    "Confusion",
    "confusion",
    "error_classes",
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
        return accuracy_index(self.tp, self.fp, self.fn)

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
        et al. 2017). Computed as ``TP / (TP + FP + FN)``, not as
        :attr:`accuracy_index` / 100, which may differ in the last bit.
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
