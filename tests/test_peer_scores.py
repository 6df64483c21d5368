"""The peers' scores (r.avaflow's CSI, HSS, D2PC, FoC, AUROC; AIMEC's runout
along the path) on hand-made tables, expected values computed by hand."""

import math

import numpy as np
import pytest

from landlab_dipm.flowpath import runout_along_path, travel_distance
from landlab_dipm.roc import auroc
from landlab_dipm.scoring import Confusion, per_failure_scores

# TP 30, FP 10, FN 20, TN 140 (200 cells)
TABLE = Confusion(tp=30, fp=10, fn=20, tn=140)


def test_csi_is_the_accuracy_index():
    """CSI = TP / (TP + FP + FN) = 30 / 60 = 0.5, the accuracy index / 100."""
    assert TABLE.csi == pytest.approx(0.5)
    assert TABLE.accuracy_index == pytest.approx(100 * TABLE.csi)


def test_hss_by_hand():
    """HSS = 2 (TP TN - FP FN) / ((TP+FN)(FN+TN) + (TP+FP)(FP+TN))
    = 2 (30*140 - 10*20) / (50*160 + 40*150) = 8000 / 14000 = 4/7.

    Kappa by its own formula: p_o = 170/200 = 0.85, p_e = (40*50 + 160*150)
    / 200**2 = 0.65, kappa = 0.20 / 0.35 = 4/7: the same on a 2x2 table.
    """
    assert TABLE.hss == pytest.approx(4 / 7)
    assert TABLE.cohen_kappa == pytest.approx(TABLE.hss)


def test_d2pc_by_hand():
    """rTP = 30/50 = 0.6, rFP = 10/150 = 1/15;
    D2PC = sqrt(0.4**2 + (1/15)**2) = sqrt(36/225 + 1/225) = sqrt(37)/15."""
    assert TABLE.d2pc == pytest.approx(math.sqrt(37) / 15)
    assert Confusion(5, 0, 0, 5).d2pc == 0.0  # perfect: the ROC corner


def test_foc_by_hand():
    """FoC = (TP + FP) / (TP + FN) = 40 / 50 = 0.8: the area is underestimated."""
    assert TABLE.foc == pytest.approx(0.8)
    assert Confusion(10, 10, 0, 0).foc == pytest.approx(2.0)


def test_scores_in_as_dict_and_nan_as_none():
    """Nothing observed: rTP, FoC undefined -> None in the report."""
    d = TABLE.as_dict()
    assert d["hss"] == pytest.approx(4 / 7) and d["foc"] == pytest.approx(0.8)
    empty = Confusion(0, 3, 0, 7).as_dict()
    assert empty["foc"] is None and empty["d2pc"] is None and empty["csi"] == 0.0


def test_auroc_by_hand():
    """Observed at 0.9, 0.8, 0.6, 0.3; unobserved at 0.7, 0.5, 0.4, 0.2.
    Pairs ordered right: 4 + 4 + 3 + 1 = 12 of 16 -> 0.75."""
    p = np.array([0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2])
    obs = np.array([1, 1, 0, 1, 0, 0, 1, 0])
    assert auroc(p, obs) == pytest.approx(0.75)
    assert auroc(1 - p, obs) == pytest.approx(0.25)


def test_auroc_ties_half_and_masks():
    """Observed at 1, 0.5; unobserved at 0.5, 0 (a NaN and an invalid cell
    dropped). Pairs: (1,0.5) 1, (1,0) 1, (0.5,0.5) tie 1/2, (0.5,0) 1
    -> 3.5 / 4 = 0.875."""
    p = np.array([1.0, 0.5, 0.5, 0.0, np.nan, 0.9])
    obs = np.array([1, 1, 0, 0, 1, 0])
    valid = np.array([1, 1, 1, 1, 1, 0], bool)
    assert auroc(p, obs, valid=valid) == pytest.approx(0.875)
    assert math.isnan(auroc([0.1, 0.2], [1, 1]))
    with pytest.raises(ValueError, match="observed"):
        auroc([0.1, 0.2], [1])


def test_travel_distance_around_a_corner():
    """2 x 3 cells of 10 m, corridor = bottom row and the top right cell:
    node 5 is reached by 0 -> 1 (10) then a diagonal to 5 (10 sqrt 2)."""
    d = travel_distance([1, 1, 1, 0, 0, 1], 0, (2, 3), 10.0)
    assert d[2] == pytest.approx(20.0)
    assert d[5] == pytest.approx(10 + 10 * math.sqrt(2))
    assert np.isinf(d[3]) and np.isinf(d[4])


def test_runout_along_a_u_turn_longer_than_straight():
    """A U on 3 x 3 cells of 10 m, crown at the top left (node 6): 6 -> 3
    (10), diagonal 3 -> 1 (10 sqrt 2), diagonal 1 -> 5 (10 sqrt 2), 5 -> 8
    (10): 20 + 20 sqrt 2 = 48.28 m; the straight line is 20 m."""
    z = np.array([1.0, 0.5, 1.0, 2.0, 9.0, 2.0, 3.0, 9.0, 3.0])
    u = np.array([1, 1, 1, 1, 0, 1, 1, 0, 1], bool)
    src = np.zeros(9, bool)
    src[6] = True
    geom = (0.0, 0.0, 10.0, 3, 3)
    assert runout_along_path(u, u, src, z, geom) == pytest.approx(
        20 + 20 * math.sqrt(2)
    )
    assert math.isnan(runout_along_path(np.zeros(9, bool), u, src, z, geom))


def test_per_failure_path_runouts():
    """One row of 5 cells of 10 m, source node 0 (highest), simulated zone
    nodes 0..3, observed 0..4: runouts along the path 30 and 40 m, error -10.
    Without along_path the keys are absent (the diagnostics' runs)."""
    z = np.array([5.0, 4.0, 3.0, 2.0, 1.0])
    sim = np.array([1, 1, 1, 1, 0])
    obs = np.array([1, 1, 1, 1, 1])
    ids = np.array([0, -1, -1, -1, -1])
    kw = {"dx": 10.0, "elevation": z}
    s = per_failure_scores(sim, obs, ids, {0: [1, 2, 3]}, (1, 5), along_path=True, **kw)
    assert s[0]["simulated_runout_path_m"] == pytest.approx(30.0)
    assert s[0]["observed_runout_path_m"] == pytest.approx(40.0)
    assert s[0]["runout_path_error_m"] == pytest.approx(-10.0)
    plain = per_failure_scores(sim, obs, ids, {0: [1, 2, 3]}, (1, 5), **kw)
    assert "runout_path_error_m" not in plain[0]
