"""Tests of landlab_dipm.scoring against hand-counted tables."""

import json
import math

import numpy as np
import pytest

from landlab_dipm.scoring import (
    ERROR_CLASSES,
    NODATA_CLASS,
    Confusion,
    confusion,
    error_classes,
    per_failure_scores,
    runout_length,
    score_summary,
)

# 3x3 maps, written as rows; the order does not matter to the counts.
SIM = np.array([[1, 1, 0], [1, 0, 0], [0, 0, 1]], dtype=np.uint8).ravel()
OBS = np.array([[1, 0, 0], [1, 1, 0], [0, 0, 0]], dtype=np.uint8).ravel()


def test_confusion_hand_counted():
    c = confusion(SIM, OBS)
    assert c == Confusion(tp=2, fp=2, fn=1, tn=4)
    assert c.total == 9
    assert c.accuracy_index == pytest.approx(40.0)
    assert c.precision == pytest.approx(0.5)
    assert c.recall == pytest.approx(2 / 3)
    assert c.f1 == pytest.approx(4 / 7)


def test_kappa_hand_computed():
    # p_o = 6/9, p_e = (4*3 + 5*6)/81 = 42/81 -> kappa = 12/39
    assert confusion(SIM, OBS).cohen_kappa == pytest.approx(12 / 39)
    # textbook table: p_o = 0.8, p_e = 0.52 -> 0.28 / 0.48
    assert Confusion(6, 2, 2, 10).cohen_kappa == pytest.approx(0.28 / 0.48)


def test_bool_and_uint8_inputs_agree():
    assert confusion(SIM.astype(bool), OBS.astype(bool)) == confusion(SIM, OBS)


def test_perfect_match_is_100():
    c = confusion(OBS, OBS)
    assert c.accuracy_index == 100.0
    assert c.precision == c.recall == c.f1 == 1.0
    assert c.cohen_kappa == pytest.approx(1.0)


def test_disjoint_is_zero():
    sim = np.array([1, 1, 0, 0, 0])
    obs = np.array([0, 0, 1, 1, 0])
    c = confusion(sim, obs)
    assert c == Confusion(0, 2, 2, 1)
    assert c.accuracy_index == 0.0
    assert c.precision == 0.0 and c.recall == 0.0 and c.f1 == 0.0


def test_empty_is_nan_not_error():
    c = confusion(np.zeros(4, bool), np.zeros(4, bool))
    assert c == Confusion(0, 0, 0, 4)
    assert math.isnan(c.accuracy_index)
    assert math.isnan(c.precision) and math.isnan(c.recall) and math.isnan(c.f1)
    assert math.isnan(c.cohen_kappa)  # p_e == 1
    d = c.as_dict()
    assert d["accuracy_index"] is None and d["kappa"] is None
    json.dumps(d, allow_nan=False)


def test_valid_mask_excludes_nodes():
    valid = np.ones(9, bool)
    valid[8] = False  # the lone FP corner
    valid[5] = False  # a TN
    c = confusion(SIM, OBS, valid=valid)
    assert c == Confusion(tp=2, fp=1, fn=1, tn=3)
    assert c.accuracy_index == pytest.approx(50.0)


def test_shape_mismatch_raises():
    with pytest.raises(ValueError, match="observed"):
        confusion(np.zeros(4), np.zeros(5))
    with pytest.raises(ValueError, match="valid"):
        confusion(np.zeros(4), np.zeros(4), valid=np.ones(3))


def test_as_dict_plain_types():
    d = confusion(SIM, OBS).as_dict()
    assert list(d) == [
        "tp",
        "fp",
        "fn",
        "tn",
        "accuracy_index",
        "precision",
        "recall",
        "f1",
        "kappa",
        "csi",
        "hss",
        "d2pc",
        "foc",
    ]
    assert all(type(d[k]) is int for k in ("tp", "fp", "fn", "tn"))
    assert all(type(d[k]) is float for k in list(d)[4:])
    json.dumps(d, allow_nan=False)


def test_error_classes_codes():
    valid = np.ones(9, bool)
    valid[4] = False  # the FN cell becomes no data
    classes = error_classes(SIM, OBS, valid=valid)
    assert classes.dtype == np.uint8
    assert classes.tolist() == [1, 2, 4, 1, 0, 4, 4, 4, 2]
    assert set(ERROR_CLASSES) == {1, 2, 3, 4}
    assert [ERROR_CLASSES[k][0] for k in (1, 2, 3, 4)] == ["TP", "FP", "FN", "TN"]
    assert NODATA_CLASS == 0
    counts = np.bincount(error_classes(SIM, OBS), minlength=5)
    c = confusion(SIM, OBS)
    assert counts.tolist() == [0, c.tp, c.fp, c.fn, c.tn]


# Per-failure grid: 5 rows x 8 columns, dx = 2 m, Landlab order.
NROWS, NCOLS, DX = 5, 8, 2.0


def _node(r, c):
    return r * NCOLS + c


def _mask(cells):
    m = np.zeros(NROWS * NCOLS, dtype=np.uint8)
    m[[_node(r, c) for r, c in cells]] = 1
    return m


# Observed component A (8 cells; (1, 3) joins it only diagonally) and B (4 cells).
ZONE_A = [(2, 0), (3, 0), (4, 0), (2, 1), (3, 1), (4, 1), (2, 2), (1, 3)]
ZONE_B = [(3, 6), (3, 7), (4, 6), (4, 7)]
SOURCES = {1: [(4, 0)], 2: [(4, 1)], 3: [(4, 7)]}
FOOTPRINTS = {
    1: [(3, 0), (2, 0), (1, 0), (0, 0)],  # two cells below A: FP
    2: [(3, 1), (2, 1), (2, 2)],
    3: [(3, 7), (2, 7)],  # (2, 7) is outside B: FP
}


def _per_failure_inputs():
    observed = _mask(ZONE_A + ZONE_B)
    ids = np.full(NROWS * NCOLS, -1)
    for k, cells in SOURCES.items():
        ids[[_node(r, c) for r, c in cells]] = k
    footprints = {k: [_node(r, c) for r, c in v] for k, v in FOOTPRINTS.items()}
    simulated = np.zeros(NROWS * NCOLS, dtype=np.uint8)
    for k in SOURCES:
        simulated |= _mask(SOURCES[k] + FOOTPRINTS[k])
    return simulated, observed, ids, footprints


def test_per_failure_hand_drawn():
    simulated, observed, ids, footprints = _per_failure_inputs()
    scores = per_failure_scores(
        simulated, observed, ids, footprints, (NROWS, NCOLS), dx=DX
    )
    by_id = {s["failure_id"]: s for s in scores}
    assert [s["failure_id"] for s in scores] == [1, 2, 3]
    # failure 1: sim {(4,0),(3,0),(2,0),(1,0),(0,0)}, obs = A; (1,3) missed
    f1 = by_id[1]
    assert (f1["tp"], f1["fp"], f1["fn"]) == (3, 2, 1)
    assert f1["accuracy_index"] == pytest.approx(50.0)
    assert (f1["source_cells"], f1["simulated_cells"], f1["observed_cells"]) == (
        1,
        5,
        8,
    )
    assert f1["area_error_m2"] == pytest.approx((5 - 8) * DX**2)
    assert f1["shares_zone_with"] == [2]
    # failure 2: all of its 4 cells in A, (1,3) still missed
    f2 = by_id[2]
    assert (f2["tp"], f2["fp"], f2["fn"]) == (4, 0, 1)
    assert f2["accuracy_index"] == pytest.approx(80.0)
    assert f2["shares_zone_with"] == [1]
    assert f2["area_error_m2"] == pytest.approx((4 - 8) * DX**2)
    # failure 3: own zone B, (3,6) and (4,6) missed, (2,7) in excess
    f3 = by_id[3]
    assert (f3["tp"], f3["fp"], f3["fn"]) == (2, 1, 2)
    assert f3["accuracy_index"] == pytest.approx(40.0)
    assert f3["observed_cells"] == 4
    assert f3["shares_zone_with"] == []
    assert f3["runout_error_m"] is None  # no elevation given
    json.dumps(scores, allow_nan=False)


def test_per_failure_runout_error():
    simulated, observed, ids, footprints = _per_failure_inputs()
    rows = np.arange(NROWS * NCOLS) // NCOLS
    elevation = 10.0 * rows  # the top row is the highest
    scores = per_failure_scores(
        simulated,
        observed,
        ids,
        footprints,
        (NROWS, NCOLS),
        dx=DX,
        elevation=elevation,
    )
    f1 = scores[0]
    # crown (4, 0): simulated reaches (0, 0), 4 rows down; observed (1, 3)
    assert f1["simulated_runout_m"] == pytest.approx(8.0)
    assert f1["observed_runout_m"] == pytest.approx(math.hypot(6.0, 6.0))
    assert f1["runout_error_m"] == pytest.approx(8.0 - math.hypot(6.0, 6.0))


def test_per_failure_source_outside_observed():
    n = NROWS * NCOLS
    ids = np.full(n, -1)
    ids[_node(0, 7)] = 5
    scores = per_failure_scores(
        np.zeros(n), np.zeros(n), ids, {}, (NROWS, NCOLS), dx=DX
    )
    (s,) = scores
    assert (s["tp"], s["fp"], s["fn"], s["observed_cells"]) == (0, 1, 0, 0)
    assert s["accuracy_index"] == 0.0
    assert s["simulated_cells"] == 1  # its source cell


def test_per_failure_valid_mask():
    simulated, observed, ids, footprints = _per_failure_inputs()
    valid = np.ones(NROWS * NCOLS, bool)
    valid[_node(0, 0)] = False
    scores = per_failure_scores(
        simulated, observed, ids, footprints, (NROWS, NCOLS), dx=DX, valid=valid
    )
    assert scores[0]["fp"] == 1
    assert scores[0]["simulated_cells"] == 4


def test_per_failure_bad_inputs():
    simulated, observed, ids, footprints = _per_failure_inputs()
    with pytest.raises(ValueError, match="footprints"):
        per_failure_scores(
            simulated, observed, ids, {1: [10_000]}, (NROWS, NCOLS), dx=DX
        )
    with pytest.raises(ValueError, match="failure_ids_at_node"):
        per_failure_scores(
            simulated, observed, ids[:-1], footprints, (NROWS, NCOLS), dx=DX
        )


def test_runout_length():
    geometry = (100.0, 200.0, 5.0, 3, 3)
    z = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 2.0, 5.0, np.nan])
    # crown is node 7 (row 2, col 1); node 8 has no elevation
    assert runout_length([0, 2], [7, 8], z, geometry) == pytest.approx(
        math.hypot(5.0, 10.0)
    )
    mask = np.zeros(9, bool)
    mask[1] = True
    assert runout_length(mask, np.array([7]), z, geometry) == pytest.approx(10.0)
    assert math.isnan(runout_length([], [7], z, geometry))
    assert math.isnan(runout_length([0], [8], z, geometry))
    with pytest.raises(ValueError, match="mask_nodes"):
        runout_length([9], [7], z, geometry)


def test_score_summary_contract():
    simulated, observed, ids, footprints = _per_failure_inputs()
    c = confusion(simulated, observed)
    pf = per_failure_scores(simulated, observed, ids, footprints, (NROWS, NCOLS), dx=DX)
    params = {"manning_n": np.float64(0.1), "critical_angle_deg": 6, "k0": math.nan}
    s = score_summary(c, pf, params, "tomisato")
    assert list(s) == [
        "area",
        "parameters",
        "confusion",
        "accuracy_index",
        "precision",
        "recall",
        "f1",
        "kappa",
        "csi",
        "hss",
        "d2pc",
        "foc",
        "per_failure",
    ]
    assert s["area"] == "tomisato"
    assert s["parameters"] == {"manning_n": 0.1, "critical_angle_deg": 6, "k0": None}
    assert type(s["parameters"]["manning_n"]) is float
    assert s["confusion"] == {"tp": c.tp, "fp": c.fp, "fn": c.fn, "tn": c.tn}
    assert s["accuracy_index"] == pytest.approx(c.accuracy_index)
    assert s["kappa"] == pytest.approx(c.cohen_kappa)
    assert s["per_failure"] == pf
    assert json.loads(json.dumps(s, allow_nan=False)) == s


def test_score_summary_empty_run():
    c = confusion(np.zeros(3), np.zeros(3))
    s = score_summary(c, [], {}, "empty")
    assert s["accuracy_index"] is None and s["per_failure"] == []
    json.dumps(s, allow_nan=False)
