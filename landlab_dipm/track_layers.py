"""Particle tracks as GIS layers with a time stamp at every vertex.

Two layers come out of the recorded tracks (:mod:`landlab_dipm.tracks`):

- ``particle_tracks``: one measured line (``LINESTRING M``) per particle, the
  M value of every vertex being its time since release (s). Tools that read
  measures (QGIS's identify tool and vertex editor, MovingPandas,
  Trajectools) get the time of every point of the path.
- ``particle_positions``: one point per vertex with ``t_s`` (s since release)
  and ``time``, the same instant as a date-time counted from a nominal
  origin, :data:`TIME_ORIGIN` (1970-01-01 00:00:00 UTC, so clocks read as
  elapsed time). QGIS's temporal controller animates this layer (Layer
  Properties > Temporal > Single field with date/time: ``time``).

How much of the record goes in is the ``mode`` of :func:`select_tracks`:
``"all"`` (every recorded vertex), ``"decimated"`` (the default: a bounded
number of vertices, see :data:`MAX_TRACKS` and :data:`MAX_VERTICES`) or
``"none"``.
"""

import math

import geopandas as gpd
import numpy as np
import shapely
from numba import njit

__all__ = [
    "TRACK_MODES",
    "MAX_TRACKS",
    "MAX_VERTICES",
    "TIME_ORIGIN",
    "select_tracks",
    "track_lines_m",
    "track_positions",
]

#: The values of ``run_area --tracks``.
TRACK_MODES = ("all", "decimated", "none")
#: ``decimated``: at most this many particles' tracks, evenly over the ids.
MAX_TRACKS = 1000
#: ``decimated``: at most this many vertices over all tracks.
MAX_VERTICES = 50_000
#: Date-time of t = 0 in the ``time`` field of ``particle_positions``.
TIME_ORIGIN = np.datetime64("1970-01-01T00:00:00", "ms")


def _runs(pids):
    """Start and stop index of each particle's records (sorted by pid)."""
    _, start = np.unique(pids, return_index=True)
    return start, np.append(start[1:], pids.size)


@njit(cache=True)
def _thin_indices(x, y, min_step):
    keep = np.empty(x.shape[0], dtype=np.int64)
    if x.shape[0] == 0:
        return keep[:0]
    keep[0] = 0
    n = 1
    last = 0
    for i in range(1, x.shape[0] - 1):
        if math.hypot(x[i] - x[last], y[i] - y[last]) >= min_step:
            keep[n] = i
            n += 1
            last = i
    if x.shape[0] > 1:
        keep[n] = x.shape[0] - 1
        n += 1
    return keep[:n]


def _thin(seg, min_step):
    """Indices of ``seg`` kept: the first, every vertex at least ``min_step``
    from the last kept one, and the last."""
    return _thin_indices(
        np.ascontiguousarray(seg["x"], dtype=float),
        np.ascontiguousarray(seg["y"], dtype=float),
        float(min_step),
    )


def select_tracks(
    tracks, mode="decimated", *, min_step=0.0, max_tracks=None, max_vertices=None
):
    """The records of ``tracks`` that go into the layers.

    Parameters
    ----------
    tracks : ndarray of TRACK_DTYPE
        Records sorted by particle then time.
    mode : {"all", "decimated", "none"}
        ``all``: every record. ``none``: none. ``decimated``: at most
        ``max_tracks`` particles (evenly over the ids), on each track the
        vertices that moved at least ``min_step`` from the last kept one (the
        first and last vertex always kept: a particle at rest adds no
        vertices), then, if more than ``max_vertices`` remain, every k-th
        vertex of each track (first and last kept) so that at most
        ``max_vertices`` do.
    min_step : float, optional
        Map units; half a cell is a sensible value (the tracks stay within a
        quarter cell or so of the recorded ones).
    max_tracks, max_vertices : int, optional
        Default :data:`MAX_TRACKS`, :data:`MAX_VERTICES`.

    Returns
    -------
    ndarray of TRACK_DTYPE
        Still sorted by particle then time.

    Examples
    --------
    A particle moving 1 m per record for 4 records, then resting for 5:

    >>> from landlab_dipm.tracks import TRACK_DTYPE
    >>> rec = np.zeros(9, dtype=TRACK_DTYPE)
    >>> rec["t"] = np.arange(9.0); rec["x"] = [0, 1, 2, 3, 4, 4, 4, 4, 4]
    >>> select_tracks(rec, "decimated", min_step=2.0)["t"].tolist()
    [0.0, 2.0, 4.0, 8.0]
    >>> select_tracks(rec, "all").size, select_tracks(rec, "none").size
    (9, 0)
    """
    if mode not in TRACK_MODES:
        raise ValueError(f"tracks mode must be one of {TRACK_MODES}, got {mode!r}")
    if mode == "all" or tracks.size == 0:
        return tracks
    if mode == "none":
        return tracks[:0]
    max_tracks = MAX_TRACKS if max_tracks is None else int(max_tracks)
    max_vertices = MAX_VERTICES if max_vertices is None else int(max_vertices)
    start, stop = _runs(tracks["pid"])
    pick = np.unique(np.linspace(0, start.size - 1, min(max_tracks, start.size)))
    pieces = []
    for k in pick.astype(int):
        seg = tracks[start[k] : stop[k]]
        pieces.append(seg[_thin(seg, float(min_step))])
    total = sum(p.size for p in pieces)
    if total > max_vertices:
        # keep the ends of every track, then every k-th vertex between them
        ends = 2 * len(pieces)
        k = int(np.ceil((total - ends) / max(1, max_vertices - ends)))
        pieces = [
            p if p.size <= 2 else np.concatenate([p[:-1][::k], p[-1:]]) for p in pieces
        ]
    return np.concatenate(pieces) if pieces else tracks[:0]


def _line_m(x, y, m):
    """A shapely ``LINESTRING M`` (shapely builds M geometries from WKB only).

    ISO WKB: byte order 1 (little endian), type 2002 (LineString M), the
    number of points, then x, y, m of every point as float64.
    """
    head = np.array([1], "u1").tobytes() + np.array([2002, len(x)], "<u4").tobytes()
    body = np.column_stack([x, y, m]).astype("<f8").tobytes()
    return shapely.from_wkb(head + body)


def _source(source_of_pid, pid):
    return int(source_of_pid[pid]) if source_of_pid is not None else -1


def track_lines_m(tracks, crs, *, source_of_pid=None):
    """One ``LINESTRING M`` per particle, M = time since release (s).

    Parameters
    ----------
    tracks : ndarray of TRACK_DTYPE
        Records sorted by particle then time (:func:`select_tracks`).
    crs : CRS
    source_of_pid : ndarray of int, optional
        Failure id of every particle id.

    Returns
    -------
    geopandas.GeoDataFrame
        ``pid``, ``source``, ``max_speed`` (m/s), ``length_m``, ``t_start_s``,
        ``t_end_s``; tracks of fewer than two vertices are left out.

    Examples
    --------
    >>> from landlab_dipm.tracks import TRACK_DTYPE
    >>> rec = np.zeros(3, dtype=TRACK_DTYPE)
    >>> rec["t"] = [0.0, 2.0, 4.0]; rec["x"] = [0.0, 3.0, 3.0]; rec["y"] = [0, 0, 4]
    >>> lines = track_lines_m(rec, "EPSG:6680")
    >>> lines.geometry[0].wkt, float(lines["length_m"][0])
    ('LINESTRING M (0 0 0, 3 0 2, 3 4 4)', 7.0)
    """
    cols = ["pid", "source", "max_speed", "length_m", "t_start_s", "t_end_s"]
    rows, geoms = [], []
    if tracks.size:
        start, stop = _runs(tracks["pid"])
        for a, b in zip(start, stop, strict=True):
            seg = tracks[a:b]
            if seg.size < 2:
                continue
            xy = np.column_stack([seg["x"], seg["y"]])
            line = _line_m(seg["x"], seg["y"], seg["t"])
            pid = int(seg["pid"][0])
            rows.append(
                [
                    pid,
                    _source(source_of_pid, pid),
                    float(seg["speed"].max()),
                    float(np.hypot(*np.diff(xy, axis=0).T).sum()),
                    float(seg["t"][0]),
                    float(seg["t"][-1]),
                ]
            )
            geoms.append(line)
    frame = {c: [r[i] for r in rows] for i, c in enumerate(cols)}
    return gpd.GeoDataFrame(frame, geometry=geoms, crs=crs)


def track_positions(tracks, crs, *, source_of_pid=None):
    """One point per track vertex, with its time (for QGIS's temporal controller).

    Parameters
    ----------
    tracks : ndarray of TRACK_DTYPE
    crs : CRS
    source_of_pid : ndarray of int, optional

    Returns
    -------
    geopandas.GeoDataFrame
        ``pid``, ``source``, ``t_s``, ``time`` (:data:`TIME_ORIGIN` + ``t_s``),
        ``speed`` (m/s), ``depth_m`` (the particle's flow depth).

    Examples
    --------
    >>> from landlab_dipm.tracks import TRACK_DTYPE
    >>> rec = np.zeros(2, dtype=TRACK_DTYPE); rec["t"] = [0.0, 90.5]
    >>> pts = track_positions(rec, "EPSG:6680")
    >>> [str(t) for t in pts["time"]]
    ['1970-01-01 00:00:00', '1970-01-01 00:01:30.500000']
    """
    pid = tracks["pid"].astype(np.int64)
    if source_of_pid is None:
        source = np.full_like(pid, -1)
    else:
        source = np.asarray(source_of_pid)[pid]
    millis = np.round(tracks["t"] * 1000.0).astype("timedelta64[ms]")
    return gpd.GeoDataFrame(
        {
            "pid": pid,
            "source": source.astype(np.int64),
            "t_s": tracks["t"].astype(float),
            "time": TIME_ORIGIN + millis,
            "speed": tracks["speed"].astype(float),
            "depth_m": tracks["h"].astype(float),
        },
        geometry=shapely.points(tracks["x"], tracks["y"]),
        crs=crs,
    )
