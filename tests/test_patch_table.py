"""FP/FN patch tables: categorical covariates by majority class, continuous
by mean; the kind from area.toml, guessed from the values when not given."""

import numpy as np
import pytest
from affine import Affine

from landlab_dipm.io.config import parse_config
from landlab_dipm.io.raster import RasterGeo
from landlab_dipm.postprocess import (
    MAX_GUESSED_CLASSES,
    covariate_is_categorical,
    patch_table,
)

# 2 rows x 5 columns of 10 m; node order: bottom row first
GEO = RasterGeo("EPSG:6680", Affine(10, 0, 0, 0, -10, 20), (2, 5), 10.0)
# patch 1: nodes 0, 1, 5 (left); patch 2: nodes 3, 4, 8, 9 (right)
MASK = np.zeros(10, bool)
MASK[[0, 1, 5, 3, 4, 8, 9]] = True
LANDCOVER = np.array([1, 1, 0, 3, 3, 2, 0, 0, 3, 2], float)
DEPTH = np.array([1.0, 2.0, 0, 0.5, 0.5, 3.0, 0, 0, 1.5, np.nan])


def test_majority_and_share_by_hand():
    """Patch 1 holds landcover 1, 1, 2: majority 1 (forest), share 2/3.
    Patch 2 holds 3, 3, 3, 2: majority 3 (field), share 3/4.
    soil depth means: (1 + 2 + 3) / 3 = 2; (0.5 + 0.5 + 1.5) / 3 (NaN
    dropped) = 0.8333."""
    t = patch_table(
        MASK,
        GEO,
        {"landcover": LANDCOVER, "soil_depth": DEPTH},
        kinds={"landcover": "categorical", "soil_depth": "continuous"},
        classes={"landcover": {1: "forest", 2: "grass", 3: "field"}},
    )
    t = t.sort_values("cells").reset_index(drop=True)
    assert t["cells"].tolist() == [3, 4]
    assert t["landcover_majority"].tolist() == [1, 3]
    assert t["landcover_majority_label"].tolist() == ["forest", "field"]
    assert t["landcover_majority_share"].tolist() == pytest.approx([2 / 3, 3 / 4])
    assert t["soil_depth_mean"].tolist() == pytest.approx([2.0, 2.5 / 3])
    assert "landcover_mean" not in t.columns


def test_kind_not_given_is_guessed():
    """Integer values, 3 classes: categorical; 0.5 steps: continuous."""
    t = patch_table(MASK, GEO, {"lc": LANDCOVER, "d": DEPTH})
    assert {"lc_majority", "lc_majority_share", "d_mean"} <= set(t.columns)
    assert t["lc_majority_label"].tolist() == ["", ""]
    # too many integer classes is a continuous quantity (e.g. elevation in m)
    many = np.arange(MAX_GUESSED_CLASSES + 1, dtype=float)
    assert not covariate_is_categorical(many)
    assert covariate_is_categorical(many[:MAX_GUESSED_CLASSES])
    # a kind given wins over the guess
    assert not covariate_is_categorical(LANDCOVER, "continuous")


def test_empty_table_has_the_columns():
    t = patch_table(np.zeros(10, bool), GEO, {"lc": LANDCOVER}, kinds={"lc": None})
    assert list(t.columns)[:6] == [
        "patch",
        "cells",
        "area_m2",
        "lc_majority",
        "lc_majority_label",
        "lc_majority_share",
    ]


def test_config_records_whether_kind_is_given():
    inputs = {
        "dem": "dem.tif",
        "failures": "f.gpkg",
        "covariates": {"a": "a.tif", "b": "b.tif", "c": "c.tif"},
    }
    cfg = parse_config(
        {
            "name": "x",
            "inputs": inputs,
            "covariates": {"a": {"kind": "continuous"}, "b": {"units": "m"}},
        },
        "/data/x",
    )
    given = {n: (s.kind, s.kind_given) for n, s in cfg.covariates.items()}
    assert given == {
        "a": ("continuous", True),
        "b": ("continuous", False),
        "c": ("continuous", False),
    }
