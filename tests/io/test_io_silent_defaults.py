"""Nothing silent: defaults that change the answer are refused or warned about."""

import numpy as np
import pytest
from affine import Affine
from io_helpers import (
    AREA_TOML,
    DX,
    LEFT,
    NCOLS,
    NROWS,
    TOP,
    box_at,
    polygons,
    write_raster,
)

from landlab_dipm.io import AreaError, load_area

ONE_FAILURE = polygons([box_at(1, 1, 3, 3)], depth_m=[3.0])


def error_of(folder):
    with pytest.raises(AreaError) as info:
        load_area(folder)
    assert "\n" not in str(info.value)
    return str(info.value)


def sloping(drop_per_column):
    """Elevation changing along the columns only: 1000 + drop * column."""
    _, c = np.mgrid[0:NROWS, 0:NCOLS]
    return 1000.0 + drop_per_column * c


# --- failure depths -------------------------------------------------------------


def test_null_depths_without_default_are_refused(make_area):
    toml = AREA_TOML.replace("default_depth_m = 1.5\n", "")
    assert error_of(make_area(toml=toml)) == (
        "failures.gpkg: 1 of 2 failures have no depth in 'depth_m' (failure 1): "
        "fill them, or set failures.default_depth_m in area.toml to give them one"
    )


def test_null_depths_with_default_warn_naming_the_count(make_area):
    with pytest.warns(UserWarning) as caught:
        area = load_area(make_area())
    messages = [str(w.message) for w in caught]
    assert "failures.gpkg: 1 failures without depth use default_depth_m 1.5" in messages
    assert area.failures["depth_m"].tolist() == [3.0, 1.5]


def test_no_depth_attribute_nor_default_warns(make_area):
    toml = AREA_TOML.replace('depth_attribute = "depth_m"\n', "").replace(
        "default_depth_m = 1.5\n", ""
    )
    with pytest.warns(UserWarning, match="all 2 failures use default_depth_m 2"):
        area = load_area(make_area(toml=toml))
    assert area.failures["depth_m"].tolist() == [2.0, 2.0]


# --- duplicated failures --------------------------------------------------------


def test_duplicated_failure_is_refused(make_area):
    fails = polygons([box_at(1, 1, 3, 3), box_at(1, 1, 3, 3)], depth_m=[3.0, 3.0])
    message = error_of(make_area(failures=fails))
    assert message.startswith("failures.gpkg: failures 0 and 1 overlap (400 m2, 100 %")
    assert "released twice" in message


def test_failures_touching_at_an_edge_are_fine(make_area):
    fails = polygons([box_at(1, 1, 3, 3), box_at(3, 1, 5, 3)], depth_m=[3.0, 3.0])
    assert len(load_area(make_area(failures=fails)).failures) == 2


# --- layers ---------------------------------------------------------------------


def test_several_layers_refused_then_named_in_area_toml(make_area):
    folder = make_area(failures=ONE_FAILURE)
    other = polygons([box_at(5, 3, 7, 4)], depth_m=[1.0])
    other.to_file(folder / "failures.gpkg", layer="aaa_other", engine="pyogrio")
    message = error_of(folder)
    assert message.startswith("failures.gpkg: has 2 layers (")
    assert message.endswith(
        'name the one to read, e.g. inputs.failures_layer = "failures" in area.toml'
    )
    toml = AREA_TOML.replace(
        'failures = "failures.gpkg"',
        'failures = "failures.gpkg"\nfailures_layer = "aaa_other"',
    )
    (folder / "area.toml").write_text(toml)
    area = load_area(folder)
    assert area.failures["depth_m"].tolist() == [1.0]


def test_observed_layer_named_in_area_toml(make_area):
    folder = make_area(failures=ONE_FAILURE)
    polygons([box_at(0, 0, 2, 2)]).to_file(
        folder / "observed.gpkg", layer="zzz", engine="pyogrio"
    )
    assert "observed.gpkg: has 2 layers" in error_of(folder)
    toml = AREA_TOML.replace(
        'observed = "observed.gpkg"',
        'observed = "observed.gpkg"\nobserved_layer = "zzz"',
    )
    (folder / "area.toml").write_text(toml)
    assert int(load_area(folder).observed_mask.sum()) == 4


# --- covariates -----------------------------------------------------------------


def test_partial_covariate_coverage_warns_with_the_share(make_area):
    folder = make_area(failures=ONE_FAILURE)
    half = np.linspace(0.5, 2.0, NROWS * (NCOLS // 2)).reshape(NROWS, NCOLS // 2)
    write_raster(
        folder / "covariates" / "soil.tif",
        half,
        transform=Affine(DX, 0, LEFT, 0, -DX, TOP),
    )
    with pytest.warns(UserWarning) as caught:
        load_area(folder)
    messages = [str(w.message) for w in caught]
    assert (
        "covariates/soil.tif: no data on 24 of the DEM's 48 cells (50 %): error "
        "patches there get no 'soil' value" in messages
    )


# --- no-data inside the DEM -----------------------------------------------------


def _hole(dem):
    dem[2:4, 4:6] = -9999.0  # a 2 x 2 hole, not touching the border
    return dem


def test_hole_downhill_of_a_failure_is_refused_naming_cells(make_area):
    folder = make_area(dem=_hole(sloping(-10.0)), failures=ONE_FAILURE)
    message = error_of(folder)
    assert message.startswith(
        "dem.tif: 4 no-data cells inside the DEM lie downhill of the failures "
        f"(first at x, y = ({LEFT + 45:.0f}, {TOP - 25:.0f})"
    )
    assert '[dem] nodata = "wall"' in message and '"sink"' in message


@pytest.mark.parametrize("policy", ["wall", "sink"])
def test_hole_is_accepted_when_the_policy_is_chosen(make_area, policy):
    toml = AREA_TOML + f'\n[dem]\nnodata = "{policy}"\n'
    area = load_area(
        make_area(toml=toml, dem=_hole(sloping(-10.0)), failures=ONE_FAILURE)
    )
    assert area.config.nodata == policy
    assert np.isnan(area.grid.at_node["topographic__elevation"]).sum() == 4


def test_hole_uphill_of_every_failure_is_fine(make_area):
    area = load_area(make_area(dem=_hole(sloping(+10.0)), failures=ONE_FAILURE))
    assert area.config.nodata == "refuse"


def test_unknown_nodata_policy_is_refused(make_area):
    toml = AREA_TOML + '\n[dem]\nnodata = "ignore"\n'
    assert error_of(make_area(toml=toml)) == (
        "area.toml: 'dem.nodata' must be 'refuse', 'wall' or 'sink', got 'ignore'"
    )


def test_untagged_fill_value_is_refused_then_tagged(make_area):
    folder = make_area(failures=ONE_FAILURE)
    dem = sloping(+10.0)
    dem[4, 6] = -9999.0
    write_raster(folder / "dem.tif", dem)  # no nodata tag
    message = error_of(folder)
    assert message.startswith(
        "dem.tif: 1 cells hold elevations outside -1000..9000 m (most often -9999)"
    )
    assert "gdal_edit.py -a_nodata -9999" in message
    (folder / "area.toml").write_text(AREA_TOML + "\n[dem]\nnodata_value = -9999\n")
    area = load_area(folder)
    assert np.isnan(area.grid.at_node["topographic__elevation"]).sum() == 1
