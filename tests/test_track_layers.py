"""Track layers: time at every vertex, decimation bounds, GeoPackage M."""

import sqlite3

import numpy as np
import pyogrio
import pytest
import shapely

from landlab_dipm.io.writers import write_geopackage
from landlab_dipm.track_layers import (
    select_tracks,
    track_lines_m,
    track_positions,
)
from landlab_dipm.tracks import TRACK_DTYPE

CRS = "EPSG:6680"


def _records(n_particles, n_steps, step=1.0):
    """Particle p moves +step in x per second for n_steps records."""
    rec = np.zeros(n_particles * n_steps, dtype=TRACK_DTYPE)
    rec["pid"] = np.repeat(np.arange(n_particles), n_steps)
    rec["t"] = np.tile(np.arange(n_steps, dtype=float), n_particles)
    rec["x"] = rec["t"] * step
    rec["y"] = rec["pid"] * 10.0
    rec["speed"] = step
    return rec


def test_all_keeps_every_vertex_and_none_nothing():
    rec = _records(3, 5)
    assert select_tracks(rec, "all").size == 15
    assert select_tracks(rec, "none").size == 0
    with pytest.raises(ValueError, match="tracks mode"):
        select_tracks(rec, "some")


def test_decimated_bounds_tracks_and_vertices():
    """2000 particles x 100 records (200,000 vertices), moving 1 m per
    record, min_step 0.5: no vertex is dropped by distance. 1000 tracks are
    kept (every other one), 100,000 vertices; the cap of 10,000 asks for
    every k-th inner vertex, k = ceil((100000 - 2000) / (10000 - 2000)) = 13:
    of the 99 vertices before the last, indices 0, 13, ..., 91 (8) stay, and
    the last: 9 per track, 9000 in all."""
    rec = _records(2000, 100)
    out = select_tracks(rec, "decimated", min_step=0.5, max_vertices=10_000)
    pids = np.unique(out["pid"])
    assert pids.size == 1000
    assert out.size <= 10_000
    first = out[out["pid"] == pids[0]]
    assert first["t"].tolist() == [0, 13, 26, 39, 52, 65, 78, 91, 99]
    assert out.size == 1000 * 9


def test_resting_particle_adds_no_vertices():
    rec = _records(1, 10)
    rec["x"][4:] = 4.0  # at rest from t = 4 on
    out = select_tracks(rec, "decimated", min_step=1.0)
    assert out["t"].tolist() == [0, 1, 2, 3, 4, 9]


def test_lines_carry_time_as_m():
    rec = _records(2, 4)
    lines = track_lines_m(rec, CRS, source_of_pid=np.array([7, 8]))
    assert lines["source"].tolist() == [7, 8]
    m = shapely.get_coordinates(lines.geometry.values, include_m=True)[:, 2]
    assert m.tolist() == [0, 1, 2, 3, 0, 1, 2, 3]
    assert lines["length_m"].tolist() == [3.0, 3.0]
    assert lines["t_end_s"].tolist() == [3.0, 3.0]


def test_positions_time_field():
    rec = _records(1, 3)
    pts = track_positions(rec, CRS)
    assert pts["t_s"].tolist() == [0.0, 1.0, 2.0]
    assert str(pts["time"].iloc[2]) == "1970-01-01 00:00:02"


def _gpkg_wkb(path, table):
    """The ISO WKB of every geometry of a GeoPackage table (sqlite3: a GPKG
    blob is 'GP', version, flags, srs id, an envelope sized by flags bits
    1-3 (0, 32, 48, 48 or 64 bytes), then the WKB)."""
    with sqlite3.connect(path) as db:
        blobs = [row[0] for row in db.execute(f"SELECT geom FROM {table}")]
    sizes = {0: 0, 1: 32, 2: 48, 3: 48, 4: 64}
    return [b[8 + sizes[(b[3] >> 1) & 7] :] for b in blobs]


def test_geopackage_stores_measured_lines(tmp_path):
    """The tracks layer holds LINESTRING M (WKB type 2002) with t as M."""
    lines = track_lines_m(_records(2, 4), CRS)
    pts = track_positions(_records(2, 4), CRS)
    out = write_geopackage(tmp_path / "r.gpkg", {"tracks": lines, "pos": pts})
    geoms = [shapely.from_wkb(w) for w in _gpkg_wkb(out, "tracks")]
    assert [shapely.get_type_id(g) for g in geoms] == [1, 1]
    assert all(shapely.has_m(g) for g in geoms)
    m = shapely.get_coordinates(geoms[1], include_m=True)
    assert m.tolist() == [[0, 10, 0], [1, 10, 1], [2, 10, 2], [3, 10, 3]]
    with pytest.warns(UserWarning, match="Measured"):  # pyogrio reads it 2D
        info = pyogrio.read_info(out, layer="tracks")
    assert info["features"] == 2 and info["fields"].tolist()[:2] == ["pid", "source"]
    pinfo = pyogrio.read_info(out, layer="pos")
    fields = pinfo["fields"].tolist()
    assert pinfo["geometry_type"] == "Point"
    assert pinfo["dtypes"][fields.index("time")].startswith("datetime64")
