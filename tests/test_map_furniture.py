"""Scale bar, north arrow, CRS label and readable ticks on the maps."""

import numpy as np
import pytest
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from landlab_dipm.map_furniture import nice_length, true_north_angle
from landlab_dipm.plotting import plot_error_classes, plot_runout_map


def _narrow_map(path, crs="EPSG:32149"):
    """122 x 40 cells of 10 m at x = 361000 (7-digit labels, a narrow map)."""
    nrows, ncols, dx = 122, 40, 10.0
    z = np.tile(np.arange(nrows, dtype=float)[:, None], (1, ncols)).ravel()
    geom = (361005.0, 70005.0, dx, nrows, ncols)
    sim = np.zeros(nrows * ncols, bool)
    sim[: 10 * ncols] = True
    fig = plot_runout_map(
        path,
        elevation=z,
        shape=(nrows, ncols),
        grid_geometry=geom,
        source_mask=sim & (z < 2),
        simulated_mask=sim,
        crs=crs,
    )
    return fig


def test_narrow_map_ticks_do_not_touch(tmp_path):
    fig = _narrow_map(tmp_path / "m.png")
    ax = fig.axes[0]
    renderer = fig.canvas.get_renderer()
    boxes = [
        t.get_window_extent(renderer)
        for t in ax.get_xticklabels()
        if t.get_text() and ax.get_xlim()[0] <= t.get_position()[0] <= ax.get_xlim()[1]
    ]
    assert 2 <= len(boxes) <= 3
    for a, b in zip(boxes, boxes[1:], strict=False):
        assert a.x1 < b.x0, "x tick labels overlap"


def test_scale_bar_north_arrow_and_crs(tmp_path):
    fig = _narrow_map(tmp_path / "m.png")
    ax = fig.axes[0]
    bars = [a for a in ax.artists if isinstance(a, AnchoredSizeBar)]
    assert len(bars) == 1
    # 400 m wide map: a quarter is 100 m, the bar is 100 m
    assert bars[0].txt_label.get_text() == "100 m"
    assert "N" in [t.get_text() for t in ax.texts]
    assert fig.get_supxlabel() == "EPSG:32149 - NAD83 / Washington South"
    assert (tmp_path / "m.png").stat().st_size > 10_000


def test_error_classes_map_gets_them_too(tmp_path):
    fig = plot_error_classes(
        tmp_path / "c.png",
        [1, 2, 3, 4] * 25,
        shape=(10, 10),
        grid_geometry=(5.0, 5.0, 10.0, 10, 10),
        crs="EPSG:6680",
    )
    assert fig.get_supxlabel().startswith("EPSG:6680 - JGD2011")
    assert any(isinstance(a, AnchoredSizeBar) for a in fig.axes[0].artists)


def test_without_crs_says_so():
    from matplotlib.figure import Figure

    from landlab_dipm.map_furniture import add_map_furniture

    fig = Figure()
    out = add_map_furniture(fig.add_subplot(), (0, 50, 0, 50))
    assert out["crs"] == "CRS unknown" and out["north_deg"] == 0.0
    assert out["scale_m"] == 10.0


def test_nice_length_and_north():
    """span/4 = 2.5 -> 2; 25 -> 20; 4000 -> 2000 (1, 2, 5 x 10**k at most)."""
    assert [nice_length(s) for s in (10.0, 100.0, 16000.0)] == [2.0, 20.0, 2000.0]
    with pytest.raises(ValueError):
        nice_length(0.0)
    # west of the central meridian true north leans right (negative angle)
    from pyproj import Transformer

    t = Transformer.from_crs("EPSG:4326", "EPSG:32654", always_xy=True)
    # 1 degree west of 141 E at 43 N: about -sin(43 deg) = -0.68 degrees
    angle = true_north_angle("EPSG:32654", *t.transform(140.0, 43.0))
    assert angle == pytest.approx(-0.68, abs=0.02)
