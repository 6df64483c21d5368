"""The diagnosis report's patch tables: continuous and categorical covariates."""

import pandas as pd

from landlab_dipm.diagnostics.report import _patch_markdown


def test_patch_table_shows_means_and_majority_classes():
    gdf = pd.DataFrame(
        {
            "patch": [2, 1],
            "cells": [12, 3],
            "area_m2": [1200.0, 300.0],
            "wetness_mean": [0.6125, 0.25],
            "landcover_majority": [3.0, 1.0],
            "landcover_majority_label": ["forest", "field"],
        }
    )
    text = _patch_markdown(gdf, ["wetness", "landcover"], top=1)
    lines = text.splitlines()
    assert lines[0] == "| patch | cells | area_m2 | wetness | landcover |"
    assert lines[2] == "| 2 | 12 | 1.2e+03 | 0.613 | 3 |"
    assert "(1 smaller patches in `patches.gpkg`)" in text
