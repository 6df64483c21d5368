"""The DIPM as a Landlab component.

About 1000 lines, over the project's 500, for a reason: it is one class, and
its step internals (neighbour search, interaction, motion, the grid fields)
are the kernels' callers, being reworked on their own (issue 17); its
parameters come from :mod:`landlab_dipm.parameters`.
"""

import math
import operator
from collections.abc import Mapping

import numba
import numpy as np
from landlab import Component, RasterModelGrid

from .effects.base import Effect
from .kernels.cell_list import (
    bin_particles,
    bounding_box,
    build_cell_list,
    gather,
)
from .kernels.gravity import node_gradient
from .kernels.grid_fields import (
    clear_held,
    count_status,
    held_layer,
    hold_footprints,
    mark_footprints,
    scatter_footprints,
    update_maxima,
)
from .kernels.interaction import hex_kernel_sum, pair_interaction
from .kernels.interpolate import nearest_node, sample_bilinear
from .kernels.motion import (
    NODATA_SINK,
    NODATA_WALL,
    STATUS_LEFT,
    STATUS_NODATA,
    advance,
    find_nonfinite,
)
from .kernels.neighbours import (
    build_pair_list,
    displacement_blocks,
    dormant_pairs,
    list_still_valid,
    resting_columns,
)
from .kernels.time_step import (
    max_acceleration,
    max_speed,
    stable_time_step,
)
from .parameters import MODEL, SOLVER, check
from .particles import ParticleState
from .seeding import column_area, default_spacing, seed_from_thickness
from .threads import numba_threads
from .tracks import TrackRecorder

__all__ = ["DepthIntegratedParticleMethod"]

#: The no-data policies: what a column does at ground with no elevation.
NODATA_POLICIES = {"sink": NODATA_SINK, "wall": NODATA_WALL}

#: Smallest fraction of a cell the flow must cover for the cell to read a
#: flow depth in ``landslide__max_flow_depth`` (and so be affected): one half,
#: as a cell counts inside a mapped outline when its centre is inside
#: (docs/theory.md, "Affected area").
AFFECTED_COVER = 0.5


def _positive(name, value, *, allow_zero=False):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return v


def _read_only(attribute, doc):
    """A read-only property giving ``self.<attribute>``, documented by ``doc``."""
    return property(operator.attrgetter(attribute), doc=doc)


class DepthIntegratedParticleMethod(Component):
    """Landslide runout by the Depth-Integrated Particle Method (DIPM).

    The flowing mass is a set of soil columns, 2D particles moving over the
    DEM (``topographic__elevation``). Each column feels bed-parallel gravity,
    a linear repulsion from the columns within ``d_lim`` (paper eq. 3), and
    the bed shear of a Manning law with yield stress (eq. 4). Two material
    parameters govern the flow: Manning's coefficient ``n`` and the critical
    deposition angle ``i_cr``.

    Columns start either from the node field ``landslide__source_thickness``
    (so another component can decide where slopes fail), or from explicit
    positions and volumes (``particles=``). The component writes the flow
    depth and its running maxima to the grid as it runs, records particle
    tracks, and can apply the result to the topography (scar removed,
    deposit added) for the components that come after it.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with square cells and ``topographic__elevation`` at node.
    manning_n : float
        Manning's coefficient ``n`` (s m^-1/3), > 0.
    critical_angle_deg : float
        Critical deposition angle ``i_cr`` (degrees), in [0, 90).
    density : float
        Flow density ``rho`` (kg m-3). It cancels in the equations of motion
        (eq. 4 divided by ``rho h``) and scales the mass and energy reports.
    k0 : float
        Static earth pressure coefficient ``K0`` of eq. 3 (paper: "the static
        earth pressure"). The default 0.5 is Jaky's ``1 - sin(phi)`` for a
        soil friction angle ``phi = 30 deg``; 1 is the hydrostatic pressure
        of a fluid (docs/theory.md, "K0").
    alpha : float
        Pair coefficient ``alpha`` of eq. 3 (0.6, paper Fig. 2).
    d_lim_ratio : float
        Interaction range ``d_lim / d0`` (2.0, paper Fig. 2).
    smoothing_exponent : float
        Exponent ``m`` of the yield term of eq. 4; 0 is a plain yield stress.
    spacing : float, optional
        Particle spacing ``d0`` (m); default half the grid spacing.
    particles : mapping, optional
        Explicit columns: ``x``, ``y`` (m), ``volume`` (m3), and optionally
        ``h0`` (m, default ``volume / A0``) and ``source`` (failure id).
        Without it, columns are seeded from ``landslide__source_thickness``.
    effects : sequence of Effect
        Extra physics applied before every step (see
        :class:`~landlab_dipm.effects.base.Effect`).
    affected_depth : float
        A node is affected (``landslide__affected``) once its maximum flow
        depth reaches this depth (m), > 0. That depth is the flow's over the
        part of the cell it covers, counted while it covers at least half
        the cell (``AFFECTED_COVER``; a cell is inside a mapped outline when
        its centre is), not the cell's volume over its area
        (``landslide__flow_depth``).
    nodata : {"sink", "wall"}
        What a column does at ground with no elevation (NaN): "sink" removes
        it (its volume is counted as outflow into no-data), "wall" stops it
        at the edge of the no-data.
    max_time : float
        Longest simulated time of :meth:`run_until_rest` (s).
    rest_speed : float
        The flow rests when no column is faster than this (m/s).
    courant : float
        Fraction of ``d0`` a column may travel per step.
    dt_max : float
        Largest internal time step (s).
    update_topography : bool
        Apply the result to ``topographic__elevation`` (and ``soil__depth``
        where present) when the flow comes to rest.
    track_interval, track_stride, track_max_records, track_path
        Particle track recording, see :class:`~landlab_dipm.tracks.TrackRecorder`.
    gravity : float
        ``g`` (m s-2).
    reorder_interval : int
        Steps between compactions that drop the columns which left the grid
        (the particle state itself is put in cell order whenever the
        neighbour list is rebuilt, see ``VERLET_SKIN`` and
        :attr:`neighbour_rebuilds`).
    threads : int, optional
        Threads for the parallel kernels. By default one per
        ``PARTICLES_PER_THREAD`` active columns, at most numba's thread count:
        below that, thread start-up costs more than it saves (and on a busy
        machine idle threads wait far longer). Results do not depend on it.

    Examples
    --------
    A 2 m thick failure on a 30 degree slope above flat ground runs out and
    stops; its volume is conserved.

    >>> import numpy as np
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((20, 40), xy_spacing=10.0)
    >>> x = grid.x_of_node
    >>> z = grid.add_field(
    ...     "topographic__elevation", np.maximum(0.0, (200.0 - x)) * np.tan(np.pi / 6)
    ... )
    >>> src = grid.add_zeros("landslide__source_thickness", at="node")
    >>> src[(x > 40) & (x < 90) & (np.abs(grid.y_of_node - 95) < 25)] = 2.0
    >>> dipm = DepthIntegratedParticleMethod(grid, manning_n=0.1,
    ...                                      critical_angle_deg=6.0)
    >>> dipm.run_until_rest()
    >>> dipm.at_rest
    True
    >>> v0 = float(src.sum() * 100.0)
    >>> deposit = grid.at_node["landslide__deposit_thickness"]
    >>> bool(abs(deposit.sum() * 100.0 - v0) < 1e-9 * v0)
    True
    >>> bool(grid.x_of_node[grid.at_node["landslide__affected"] == 1].max() > 200)
    True
    """

    _name = "DepthIntegratedParticleMethod"

    _unit_agnostic = False

    _info = {
        "topographic__elevation": {
            "dtype": float,
            "intent": "inout",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Land surface topographic elevation",
        },
        "soil__depth": {
            "dtype": float,
            "intent": "inout",
            "optional": True,
            "units": "m",
            "mapping": "node",
            "doc": "Depth of soil or weathered bedrock",
        },
        "landslide__source_thickness": {
            "dtype": float,
            "intent": "in",
            "optional": True,
            "units": "m",
            "mapping": "node",
            "doc": "Thickness of soil that fails and is released at the start",
        },
        "landslide__flow_depth": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Current depth of the mass: column volume over the cell area, "
            "each column spread over the area it covers",
        },
        "landslide__max_flow_depth": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Largest depth of the flow over the part of the cell it "
            "covers, counted while it covers at least half the cell",
        },
        "landslide__max_speed": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m/s",
            "mapping": "node",
            "doc": "Largest along-bed speed of a column nearest to the node so far",
        },
        "landslide__deposit_thickness": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Thickness of the mass at rest (final deposit once the flow stops)",
        },
        "landslide__released_thickness": {
            "dtype": float,
            "intent": "out",
            "optional": False,
            "units": "m",
            "mapping": "node",
            "doc": "Thickness of the mass released at the start (the scar)",
        },
        "landslide__affected": {
            "dtype": np.uint8,
            "intent": "out",
            "optional": False,
            "units": "-",
            "mapping": "node",
            "doc": "1 where the maximum flow depth reached affected_depth, else 0",
        },
    }

    #: Neighbour search reach ``(kx, ky)``: cells are ``d_lim/kx`` wide and
    #: ``d_lim/ky`` high (see :mod:`~landlab_dipm.kernels.interaction`); where
    #: that makes more than about 4 cells per column (columns scattered over a
    #: wide area), (2, 1) and then (1, 1) are used instead.
    CELL_REACH = (4, 2)

    #: Skin of the neighbour list as a fraction of ``d_lim``: pairs closer
    #: than ``d_lim (1 + skin)`` are listed, and the list (with the cell
    #: sort and the reorder into cell order) is rebuilt once a column has
    #: moved more than half the skin relative to the flow's common drift,
    #: when columns leave the flow, and after a compaction.
    VERLET_SKIN = 0.25

    #: Skip the columns at rest whose listed neighbours are all at rest, in
    #: the interaction and the motion, until a moving column reaches them
    #: (:func:`~landlab_dipm.kernels.neighbours.resting_columns`), and until
    #: an effect changes what holds them (``Effect.changes_at_rest``; off
    #: with an effect that does not say).
    SKIP_RESTING = True

    #: Steps a column must have been skipped in a row before the grid passes
    #: hold it: its square is summed once in a held layer
    #: (:func:`~landlab_dipm.kernels.grid_fields.hold_footprints`) that every
    #: step's scatter starts from, until the column is woken.
    HOLD_AFTER = 10

    #: Per-column arrays the grid passes read of a column: an effect that may
    #: change one of them on a resting column keeps the held layer off.
    _FOOTPRINT_STATE = ("x", "y", "volume", "h", "vx", "vy", "node", "source")

    #: Active columns per thread when ``threads`` is not given.
    PARTICLES_PER_THREAD = 20_000

    _OUT = (
        "landslide__flow_depth",
        "landslide__max_flow_depth",
        "landslide__max_speed",
        "landslide__deposit_thickness",
        "landslide__released_thickness",
        "landslide__affected",
    )

    def __init__(
        self,
        grid,
        manning_n=MODEL["manning_n"].default,
        critical_angle_deg=MODEL["critical_angle_deg"].default,
        density=MODEL["density"].default,
        k0=MODEL["k0"].default,
        alpha=MODEL["alpha"].default,
        d_lim_ratio=MODEL["d_lim_ratio"].default,
        smoothing_exponent=MODEL["smoothing_exponent"].default,
        spacing=None,
        particles=None,
        effects=(),
        affected_depth=MODEL["affected_depth"].default,
        nodata="sink",
        max_time=MODEL["max_time"].default,
        rest_speed=MODEL["rest_speed"].default,
        courant=SOLVER["courant"].default,
        dt_max=SOLVER["dt_max"].default,
        update_topography=False,
        track_interval=1.0,
        track_stride=1,
        track_max_records=512,
        track_path=None,
        gravity=SOLVER["gravity"].default,
        reorder_interval=20,
        threads=None,
    ):
        # --- validate everything before touching the grid -----------------
        if not isinstance(grid, RasterModelGrid):
            raise TypeError(
                f"grid must be a RasterModelGrid, got {type(grid).__name__}"
            )
        if grid.dx != grid.dy:
            raise ValueError(
                f"grid cells must be square, got dx={grid.dx}, dy={grid.dy}"
            )
        if "topographic__elevation" not in grid.at_node:
            raise ValueError(
                "field 'topographic__elevation' at node is required and missing"
            )
        self._n = check("manning_n", manning_n)
        self._icr = icr = check("critical_angle_deg", critical_angle_deg)
        self._density = check("density", density)
        self._k0 = check("k0", k0)
        self._alpha = check("alpha", alpha)
        self._d_lim_ratio = check("d_lim_ratio", d_lim_ratio)
        self._m = check("smoothing_exponent", smoothing_exponent)
        dx = float(grid.dx)
        self._d0 = default_spacing(dx) if spacing is None else check("spacing", spacing)
        self._affected_depth = check("affected_depth", affected_depth)
        if nodata not in NODATA_POLICIES:
            raise ValueError(
                f"nodata must be one of {sorted(NODATA_POLICIES)}, got {nodata!r}"
            )
        self._nodata = nodata
        self._max_time = check("max_time", max_time)
        self._rest_speed = check("rest_speed", rest_speed)
        self._courant = check("courant", courant)
        self._dt_max = check("dt_max", dt_max)
        self._g = check("gravity", gravity)
        self._reorder_interval = max(1, int(reorder_interval))
        if threads is not None and not (isinstance(threads, int) and threads >= 1):
            raise ValueError(f"threads must be an integer >= 1, got {threads!r}")
        self._threads = threads
        self._effects = tuple(effects)
        for e in self._effects:
            if not isinstance(e, Effect):
                raise TypeError(f"effects must be Effect instances, got {e!r}")
            e.check(grid)

        self._geom = (
            float(grid.x_of_node[0]),
            float(grid.y_of_node[0]),
            dx,
            int(grid.number_of_node_rows),
            int(grid.number_of_node_columns),
        )
        z = np.asarray(grid.at_node["topographic__elevation"], dtype=float)
        state = self._initial_particles(grid, particles, z)

        # --- state changes from here on ----------------------------------
        super().__init__(grid)
        for name in self._OUT:
            if name not in grid.at_node:
                grid.add_zeros(name, at="node", dtype=self._info[name]["dtype"])
            else:
                grid.at_node[name][:] = 0
        self._p = state
        self._tan_icr = math.tan(math.radians(icr))
        self._d_lim = self._d_lim_ratio * self._d0
        self._kappa = hex_kernel_sum(self._d0, self._d_lim)
        self._grad = node_gradient(z, (self._geom[3], self._geom[4]), dx)
        self._grad_has_nan = bool(np.isnan(self._grad[0]).any())
        self._time = 0.0
        self._n_steps = 0
        #: length of the last internal step (s): the leapfrog's next kick is
        #: (dt_prev + dt) / 2 (kernels.motion)
        self._dt_prev = 0.0
        self._outflow = {"grid_edge": 0.0, "nodata": 0.0}
        self._removed = {"grid_edge": 0, "nodata": 0}
        self._gained = 0.0  # volume added (or taken, < 0) by effects
        self._at_rest = state.size == 0
        self._applied = False
        self._update_topography = bool(update_topography)
        self._initial_volume = float(state.volume.sum())
        self._tracks = TrackRecorder(
            track_interval, track_stride, track_max_records, track_path
        )
        self._n_rebuilds = 0
        self._skipped = 0
        self._n_released = 0  # held columns woken (taken out of the layer)
        changes = [e.changes_at_rest for e in self._effects]
        self._skip_resting = self.SKIP_RESTING and None not in changes
        #: per-particle arrays an effect may change on a resting column: a
        #: column where one changed in an update is not skipped next step
        self._watched = tuple(sorted({name for c in changes if c for name in c}))
        self._watch_copy = {}
        #: the grid passes reuse the squares of the skipped columns (a held
        #: layer) unless an effect may move, fill or drain a resting column
        self._hold = self._skip_resting and not (
            set(self._watched) & set(self._FOOTPRINT_STATE)
        )
        n_nodes = grid.number_of_nodes
        self._layer = held_layer(n_nodes if self._hold else 0)
        self._n_held = 0
        self._alloc_buffers()
        self._last_source = np.full(n_nodes, -1, dtype=np.int64)
        self._cover = np.zeros(n_nodes)
        self._covered_depth = np.zeros(n_nodes)
        self._codes = np.zeros(max(1024, 2 * state.size), dtype=np.int64)
        self._n_codes = 0
        for e in self._effects:
            e.setup(grid, self._p)
        self._p.node[:] = nearest_node(self._p.x, self._p.y, grid_geometry=self._geom)
        self._refresh_heights()
        self._scatter(grid.at_node["landslide__released_thickness"])
        self._written = np.empty(n_nodes, dtype=np.int64)
        self._n_written = None  # every node is cleared, the first time
        self._fetch_fields()
        self._record_grid()

    # ------------------------------------------------------------------
    def _initial_particles(self, grid, particles, z):
        a0 = column_area(self._d0)
        if particles is None:
            if "landslide__source_thickness" in grid.at_node:
                t = np.asarray(grid.at_node["landslide__source_thickness"], float)
                if not np.all(np.isfinite(t)):
                    raise ValueError(
                        "field 'landslide__source_thickness' holds NaN or inf"
                    )
                if np.any(t < 0):
                    raise ValueError(
                        "field 'landslide__source_thickness' must be >= 0, "
                        f"min is {t.min()}"
                    )
                x, y, vol, h0, _node = seed_from_thickness(t, self._geom, self._d0)
            else:
                x = y = vol = h0 = np.empty(0)
            source = None
        else:
            if not isinstance(particles, Mapping):
                raise TypeError("particles must be a mapping with x, y, volume")
            missing = {"x", "y", "volume"} - set(particles)
            if missing:
                raise ValueError(f"particles: missing {sorted(missing)}")
            x = np.asarray(particles["x"], dtype=float).ravel()
            y = np.asarray(particles["y"], dtype=float).ravel()
            vol = np.asarray(particles["volume"], dtype=float).ravel()
            if not (x.shape == y.shape == vol.shape):
                raise ValueError("particles: x, y and volume differ in length")
            if np.any(~np.isfinite(vol)) or np.any(vol <= 0):
                raise ValueError("particles: volume must be finite and > 0")
            h0 = (
                np.asarray(particles["h0"], dtype=float).ravel()
                if "h0" in particles
                else vol / a0
            )
            if h0.shape != x.shape or np.any(~np.isfinite(h0)) or np.any(h0 <= 0):
                raise ValueError("particles: h0 must be finite, > 0, one per particle")
            source = particles.get("source")
            if source is not None:
                source = np.asarray(source, dtype=np.int64).ravel()
                if source.shape != x.shape:
                    raise ValueError("particles: source must be one per particle")
        x0, y0, dx, nrows, ncols = self._geom
        outside = ~(
            (x >= x0)
            & (x <= x0 + (ncols - 1) * dx)
            & (y >= y0)
            & (y <= y0 + (nrows - 1) * dx)
        )
        if np.any(outside):
            k = int(np.flatnonzero(outside)[0])
            raise ValueError(
                f"particles: {int(outside.sum())} particle(s) outside the grid, "
                f"first at ({x[k]:.3f}, {y[k]:.3f})"
            )
        z_at = sample_bilinear(z, x, y, grid_geometry=self._geom)
        if np.any(np.isnan(z_at)):
            k = int(np.flatnonzero(np.isnan(z_at))[0])
            raise ValueError(
                f"field 'topographic__elevation' is NaN under "
                f"{int(np.isnan(z_at).sum())} particle(s), first at "
                f"({x[k]:.3f}, {y[k]:.3f})"
            )
        return ParticleState.create(
            x,
            y,
            vol,
            h0,
            manning_n=self._n,
            tan_icr=math.tan(math.radians(self._icr)),
            source=source,
        )

    def _alloc_buffers(self):
        n = self._p.size
        self._ax = np.zeros(n)
        self._ay = np.zeros(n)
        self._cell_of = np.full(n, -1, dtype=np.int64)
        self._cell_sorted = np.full(n, -1, dtype=np.int64)
        self._order = np.zeros(n, dtype=np.int64)
        self._status = np.zeros(n, dtype=np.int64)
        self._cell_start = np.zeros(1, dtype=np.int64)
        self._f_spare = np.zeros(n)
        self._frozen = np.zeros(n, dtype=np.bool_)
        self._moving = np.zeros(n, dtype=np.bool_)
        self._rested = np.zeros(n, dtype=np.bool_)  # at rest after the last step
        self._n_frozen = 0
        # columns whose squares the held layer sums (indices change here)
        self._held = np.zeros(n, dtype=np.bool_)
        self._streak = np.zeros(n, dtype=np.int32)  # steps skipped in a row
        self._streak_spare = np.zeros(n, dtype=np.int32)
        self._n_held = clear_held(self._layer, self._n_held)
        # the list's build left out the pairs of two columns held then
        # (_pruned); those of the held columns woken since are listed apart
        self._pruned = np.zeros(n, dtype=np.bool_)
        self._listed = np.zeros(n, dtype=np.bool_)
        self._extra = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        self._n_extra = 0
        self._pruning = False
        self._cells = None
        self._can_freeze = False  # until an advance has set the velocities
        self._x_ref = np.zeros(n)
        self._y_ref = np.zeros(n)
        self._halo = (np.zeros(0), np.zeros(0), np.zeros(0))
        self._pairs = None  # the neighbour list, rebuilt before it is used
        self._block_box = np.empty((0, 4))  # work array of its validity test

    def _sort_into_cells(self):
        """Bin particles into cells and store them in cell order.

        Cells are ``radius / kx`` wide and ``radius / ky`` high, ``radius``
        being the neighbour list's ``d_lim (1 + VERLET_SKIN)``.

        Every array of the particle state is gathered into cell order (active
        particles first), so the interaction reads neighbours contiguously.
        Returns the ``cells`` tuple of
        :func:`~landlab_dipm.kernels.interaction.pair_interaction` for sorted
        particles.
        """
        p = self._p
        xmin, ymin, xmax, ymax = bounding_box(p.x, p.y, p.active)
        if not math.isfinite(xmin):
            xmin = ymin = xmax = ymax = 0.0
        # Fine cells cut candidate pairs, but the counting sort scans every
        # cell: over a wide, sparsely covered area fall back to coarser ones.
        budget = 4 * p.size + 4096
        radius = self._list_radius()
        for kx, ky in (self.CELL_REACH, (2, 1), (1, 1)):
            size_x, size_y = radius / kx, radius / ky
            ncx = int((xmax - xmin) // size_x) + 1
            ncy = int((ymax - ymin) // size_y) + 1
            ncells = ncx * ncy
            if ncells <= budget:
                break
        if self._cell_start.shape[0] < ncells + 1:
            self._cell_start = np.zeros(2 * ncells + 1, dtype=np.int64)
        bin_particles(
            p.x,
            p.y,
            p.active,
            origin=(xmin, ymin),
            cell_size=(size_x, size_y),
            shape=(ncy, ncx),
            out=self._cell_of,
        )
        build_cell_list(self._cell_of, ncells, out=(self._cell_start, self._order))
        p.reorder(self._order)
        self._pairs = None  # its indices are those of before the reorder
        gather(self._cell_of, self._order, out=self._cell_sorted)
        # the accelerations follow their columns (resting ones keep theirs)
        gather(self._ax, self._order, out=self._f_spare)
        self._ax, self._f_spare = self._f_spare, self._ax
        gather(self._ay, self._order, out=self._f_spare)
        self._ay, self._f_spare = self._f_spare, self._ay
        gather(self._rested, self._order, out=self._moving)
        self._rested, self._moving = self._moving, self._rested
        gather(self._held, self._order, out=self._moving)
        self._held, self._moving = self._moving, self._held
        gather(self._streak, self._order, out=self._streak_spare)
        self._streak, self._streak_spare = self._streak_spare, self._streak
        return self._cell_sorted, self._cell_start, None, ncx, ncy, kx, ky

    def _list_radius(self):
        return self._d_lim * (1.0 + self.VERLET_SKIN)

    def _pairs_valid(self):
        """The neighbour list still holds every pair closer than ``d_lim``.

        Tested block by block
        (:func:`~landlab_dipm.kernels.neighbours.list_still_valid`), so
        failures sliding apart, each as a whole, keep their lists.
        """
        if self._pairs is None:
            return False
        p = self._p
        if self._blocks.n_blocks > self._block_box.shape[0]:
            self._block_box = np.empty((self._blocks.n_blocks, 4))
        return list_still_valid(
            p.x, p.y, self._x_ref, self._y_ref, blocks=self._blocks,
            skin=self.VERLET_SKIN * self._d_lim, d_lim=self._d_lim,
            work=self._block_box,
        )  # fmt: skip

    def _rebuild_pairs(self):
        """Sort into cells (reordering the state), then list the pairs."""
        old = self._pairs  # its arrays are reused
        cells = self._sort_into_cells()  # reorders the arrays: fetch them after
        p = self._p
        self._pruning = self._hold and bool(self._held.any())
        self._pairs = build_pair_list(
            p.x, p.y, cells=cells, radius=self._list_radius(),
            skip=self._held if self._pruning else None, out=old,
        )  # fmt: skip
        self._cells = cells
        self._pruned[:] = self._held if self._pruning else False
        self._listed[:] = False
        self._n_extra = 0
        self._x_ref[:] = p.x
        self._y_ref[:] = p.y
        self._blocks = displacement_blocks(
            p.x, p.y, p.active, radius=self._list_radius(),
            max_blocks=4 * p.size + 4096,
        )  # fmt: skip
        nhalo = int(self._pairs.halo_off[-1])
        if self._halo[0].shape[0] < nhalo:
            size = nhalo + nhalo // 4 + 16
            self._halo = (np.zeros(size), np.zeros(size), np.zeros(size))
        self._n_rebuilds += 1

    def _refresh_heights(self):
        """Interaction accelerations and column heights (list rebuilt if due)."""
        if not self._pairs_valid():
            self._rebuild_pairs()
        p = self._p
        extra = self._extra_pairs()
        if self._can_freeze and self._skip_resting:
            _, self._n_frozen = resting_columns(
                p.vx, p.vy, p.active, pairs=self._pairs, rested=self._rested,
                extra=extra, out=self._frozen,
            )  # fmt: skip
        elif self._n_frozen:
            self._frozen[:] = False
            self._n_frozen = 0
        if self._n_held or self._pruning:
            self._release_woken()
            extra = self._extra_pairs()
        pair_interaction(
            p.x,
            p.y,
            p.volume,
            p.h0,
            pairs=self._pairs,
            active=p.active,
            frozen=self._frozen,
            extra=extra,
            d0=self._d0,
            d_lim=self._d_lim,
            k0=self._k0,
            alpha=self._alpha,
            gravity=self._g,
            kappa=self._kappa,
            out=(self._ax, self._ay, p.h),
            work=self._halo,
        )

    def _scatter(self, depth, deposit=None, *, cover=False):
        """Depth (and deposit of the columns at rest) of the columns, in place.

        With ``cover``, the same pass fills ``self._cover`` and
        ``self._covered_depth`` (the depth over the part of each cell the
        flow covers, :func:`~landlab_dipm.kernels.grid_fields.covered_depth`)
        and only the nodes written by the previous such pass are cleared
        (``self._written``; the first clears every node). Returns the number
        of nodes written.
        """
        p = self._p
        hold = cover and self._hold
        return scatter_footprints(
            p.x, p.y, p.volume, p.h, p.active, grid_geometry=self._geom,
            depth=depth, deposit=deposit, vx=p.vx, vy=p.vy,
            rest_speed=self._rest_speed, max_side=self._d_lim,
            cover=self._cover if cover else None,
            covered=self._covered_depth if cover else None,
            min_cover=AFFECTED_COVER,
            written=self._written if cover else None,
            n_written=self._n_written if cover else None,
            held=self._held if hold else None,
            layer=self._layer if hold else None,
            n_held=self._n_held,
        )  # fmt: skip

    def _extra_pairs(self):
        """The pairs of woken columns that the list's build left out."""
        if not self._n_extra:
            return None
        return self._extra[0][: self._n_extra], self._extra[1][: self._n_extra]

    def _release_woken(self):
        """Take the held columns that are not skipped this step out of the
        held layer, before they move (their squares are still the held ones:
        a held column has been skipped every step since it was held)."""
        woken = np.greater(self._held, self._frozen, out=self._moving)
        if woken.any():
            if self._pruning:
                p = self._p
                self._extra, self._n_extra = dormant_pairs(
                    woken, p.x, p.y, cells=self._cells, radius=self._list_radius(),
                    skip=self._pruned, listed=self._listed, out=self._extra,
                    n_pairs=self._n_extra,
                )  # fmt: skip
            self._hold_squares(woken, release=True)
            np.logical_and(self._held, self._frozen, out=self._held)
            self._n_released += int(np.count_nonzero(woken))

    def _hold_still(self):
        """Hold the columns skipped for more than ``HOLD_AFTER`` steps in a row.

        A skipped column (``_frozen``) kept its position, volume, height and
        zero velocity through the step: its square is summed into the held
        layer once, and the grid passes take it from there until the column
        is woken (:meth:`_release_woken`).
        """
        streak = self._streak
        streak += 1
        streak *= self._frozen
        if not self._n_frozen:
            return
        take = np.greater(streak, self.HOLD_AFTER, out=self._moving)
        np.greater(take, self._held, out=take)
        if take.any():
            self._hold_squares(take)
            np.logical_or(self._held, take, out=self._held)

    def _hold_squares(self, take, release=False):
        """Put the squares of the columns ``take`` into the held layer (or
        take them out), as the scatter spreads them."""
        p = self._p
        self._n_held = hold_footprints(
            p.x, p.y, p.volume, p.h, take, grid_geometry=self._geom,
            layer=self._layer, n_held=self._n_held, vx=p.vx, vy=p.vy,
            rest_speed=self._rest_speed, max_side=self._d_lim, release=release,
        )  # fmt: skip

    def _fetch_fields(self):
        """The output fields, looked up once per ``run_one_step`` (not per step)."""
        self._fields = {name: self._grid.at_node[name] for name in self._OUT}

    def _record_grid(self):
        p = self._p
        at = self._fields
        depth = at["landslide__flow_depth"]
        if self._hold:
            self._hold_still()
        # Only the nodes the columns cover are cleared and visited by the
        # scatter and the maxima: the depths are zero elsewhere (the fields
        # are the same as with every node visited).
        self._n_written = self._scatter(
            depth, at["landslide__deposit_thickness"], cover=True
        )
        # the held columns stand still at zero speed on nodes they have
        # already marked: the speed maxima and the footprints pass them by
        live = np.greater(p.active, self._held, out=self._moving)
        update_maxima(
            self._covered_depth, p.vx, p.vy, p.node, live,
            affected_depth=self._affected_depth,
            max_depth=at["landslide__max_flow_depth"],
            max_speed=at["landslide__max_speed"],
            affected=at["landslide__affected"],
            nodes=self._written[: self._n_written],
        )  # fmt: skip
        if self._codes.shape[0] - self._n_codes < p.size:
            self._compact_codes()
        self._n_codes = mark_footprints(
            p.node,
            p.source,
            live,
            last_source=self._last_source,
            codes=self._codes,
            count=self._n_codes,
        )
        self._tracks.record(self._time, p.pid, p.x, p.y, p.vx, p.vy, p.h, p.active)

    def _compact_codes(self):
        u = np.unique(self._codes[: self._n_codes])
        need = u.shape[0] + self._p.size
        if self._codes.shape[0] < 2 * need:
            self._codes = np.zeros(2 * need, dtype=np.int64)
        self._codes[: u.shape[0]] = u
        self._n_codes = u.shape[0]

    # ------------------------------------------------------------------
    # read-only views of the state
    particles = _read_only(
        "_p", "The :class:`~landlab_dipm.particles.ParticleState` (live)."
    )
    tracks = _read_only("_tracks", "The :class:`~landlab_dipm.tracks.TrackRecorder`.")
    time = _read_only("_time", "Simulated time (s).")
    n_steps = _read_only("_n_steps", "Internal time steps taken.")
    neighbour_rebuilds = _read_only(
        "_n_rebuilds",
        """Times the neighbour list (and the cell order) has been rebuilt.

        ``neighbour_rebuilds / n_steps`` is the rebuild rate; the list is
        built once more at the start, before the first step.
        """,
    )
    skipped_column_steps = _read_only(
        "_skipped", "Column-steps skipped because the column and its neighbours rested."
    )
    released_held_columns = _read_only(
        "_n_released",
        "Times a column held still (its square summed in the held layer of the "
        "grid passes) was woken and taken out of it.",
    )
    at_rest = _read_only(
        "_at_rest", "True once no column moves faster than ``rest_speed``."
    )

    @property
    def held_columns(self):
        """Columns held still now: skipped for more than ``HOLD_AFTER`` steps
        in a row, their squares summed once in the held layer that the grid
        passes start from."""
        return int(np.count_nonzero(self._held))

    released_volume = _read_only(
        "_initial_volume", "Volume of all columns at the start (m3)."
    )
    spacing = _read_only("_d0", "Particle spacing ``d0`` (m).")
    effects = _read_only("_effects", "The effects applied before every step.")

    @property
    def outflow_volume(self):
        """Volume of the columns that left the flow, over every boundary (m3)."""
        return self._outflow["grid_edge"] + self._outflow["nodata"]

    @property
    def outflow_by_kind(self):
        """Outflow volume (m3) by boundary: ``{"grid_edge": .., "nodata": ..}``."""
        return dict(self._outflow)

    @property
    def n_removed(self):
        """Number of columns that left the flow, over every boundary."""
        return self._removed["grid_edge"] + self._removed["nodata"]

    @property
    def removed_by_kind(self):
        """Columns removed by boundary: ``{"grid_edge": .., "nodata": ..}``."""
        return dict(self._removed)

    def mass_balance(self):
        """Where the released volume is now (m3).

        ``released_m3 + entrained_m3 = deposited_m3 + in_motion_m3 +
        outflow_grid_edge_m3 + outflow_nodata_m3 + residual_m3``: columns
        still in the flow count as deposited when slower than ``rest_speed``,
        else in motion; ``entrained_m3`` is the volume effects added to the
        columns (bed entrainment); the residual is what the books do not
        explain (rounding only).

        Returns
        -------
        dict
            The terms above and ``relative_residual`` (residual / released).
        """
        p = self._p
        a = p.active
        speed2 = p.vx[a] ** 2 + p.vy[a] ** 2
        vol = p.volume[a]
        resting = speed2 < self._rest_speed**2
        deposited = float(np.sum(vol[resting]))
        moving = float(np.sum(vol[~resting]))
        released = self.released_volume
        residual = (
            released
            + self._gained
            - deposited
            - moving
            - self._outflow["grid_edge"]
            - self._outflow["nodata"]
        )
        return {
            "released_m3": released,
            "entrained_m3": self._gained,
            "deposited_m3": deposited,
            "in_motion_m3": moving,
            "outflow_grid_edge_m3": self._outflow["grid_edge"],
            "outflow_nodata_m3": self._outflow["nodata"],
            "residual_m3": residual,
            "relative_residual": (
                residual / (released + self._gained) if released > 0 else 0.0
            ),
        }

    @property
    def parameters(self):
        """Model parameters under their one project-wide name."""
        return {
            "manning_n": self._n,
            "critical_angle_deg": self._icr,
            "density": self._density,
            "k0": self._k0,
            "alpha": self._alpha,
            "d_lim_ratio": self._d_lim_ratio,
            "smoothing_exponent": self._m,
            "spacing": self._d0,
            "affected_depth": self._affected_depth,
            "nodata": self._nodata,
            "rest_speed": self._rest_speed,
            "max_time": self._max_time,
        }

    def footprints(self):
        """Nodes reached by each failure's columns: ``{source: node array}``."""
        codes = np.unique(self._codes[: self._n_codes])
        n_nodes = self._grid.number_of_nodes
        src, node = np.divmod(codes, n_nodes)
        cut = np.flatnonzero(np.diff(src)) + 1
        return {
            int(s[0]): n
            for s, n in zip(np.split(src, cut), np.split(node, cut), strict=True)
            if s.size
        }

    # ------------------------------------------------------------------
    def calc_time_step(self, amax=None):
        """Stable internal time step for the current state (s).

        ``amax`` bounds the acceleration over the step; by default gravity
        plus the largest interaction acceleration last computed.
        """
        p = self._p
        vmax = max_speed(p.vx, p.vy, p.active)
        if amax is None:
            amax = self._g + max_acceleration(self._ax, self._ay, p.active)
        h0max = float(p.h0.max()) if p.size else 0.0
        return stable_time_step(
            vmax,
            d0=self._d0,
            h0_max=h0max,
            k0=self._k0,
            alpha=self._alpha,
            gravity=self._g,
            courant=self._courant,
            dt_max=self._dt_max,
            amax=amax,
            dt_previous=self._dt_prev,
        )

    def _substep(self, dt_limit):
        """One internal step of at most ``dt_limit`` seconds; returns its length.

        The interaction is computed first, so the step length can bound the
        displacement of every column by ``courant * d0`` (see
        :mod:`~landlab_dipm.kernels.time_step`).
        """
        self._refresh_heights()
        p = self._p
        dt = min(self.calc_time_step(), dt_limit)
        moving = p.active
        if self._n_frozen:
            # resting columns stay as they are: advance the others only
            moving = np.greater(p.active, self._frozen, out=self._moving)
            self._skipped += self._n_frozen
        advance(
            p.x,
            p.y,
            p.vx,
            p.vy,
            accel=(self._ax, self._ay),
            h=p.h,
            n=p.manning_n,
            tan_icr=p.tan_icr,
            active=moving,
            bed_gradient=self._grad,
            grid_geometry=self._geom,
            dt=dt,
            dt_kick=0.5 * (self._dt_prev + dt),
            m=self._m,
            gravity=self._g,
            nodata=NODATA_POLICIES[self._nodata],
            has_nodata=self._grad_has_nan,
            node=p.node,
            status=self._status,
        )
        if self._n_frozen:
            np.logical_or(moving, self._frozen, out=p.active)
        self._can_freeze = True
        k = find_nonfinite(p.x, p.y, p.vx, p.vy, p.active, status=self._status)
        if k >= 0:
            raise FloatingPointError(
                f"non-finite state at step {self._n_steps + 1} (t={self._time:.4g} s)"
                f": particle {int(p.pid[k])} at ({p.x[k]:.3f}, {p.y[k]:.3f}), "
                f"velocity ({p.vx[k]:.4g}, {p.vy[k]:.4g})"
            )
        for kind, code in (("grid_edge", STATUS_LEFT), ("nodata", STATUS_NODATA)):
            n_left, v_left = count_status(self._status, p.volume, code)
            self._outflow[kind] += v_left
            self._removed[kind] += n_left
            if n_left:
                self._pairs = None  # the list must not hold columns that left
        if self._effects:
            before = p.total_volume()
            watch = self._skip_resting and self._watched
            if watch:
                self._copy_watched()
            for e in self._effects:
                e.update(self._grid, p, dt)
            if watch:
                self._stir_changed()
            self._gained += float(p.total_volume() - before)
        self._time += dt
        self._dt_prev = dt
        self._n_steps += 1
        if self._n_steps % self._reorder_interval == 0:
            self._compact()
            p = self._p
        vmax = max_speed(p.vx, p.vy, p.active)
        self._at_rest = bool(vmax < self._rest_speed)
        self._record_grid()
        return dt

    def _copy_watched(self):
        """Keep the arrays an effect may change on a resting column."""
        p = self._p
        for name in self._watched:
            values = getattr(p, name)
            copy = self._watch_copy.get(name)
            if copy is None or copy.shape != values.shape:
                copy = self._watch_copy[name] = np.empty_like(values)
            copy[:] = values

    def _stir_changed(self):
        """Columns where an effect changed a watched array count as moved:
        not skipped in the next step, nor are their listed neighbours."""
        p = self._p
        for name in self._watched:
            same = np.equal(getattr(p, name), self._watch_copy[name])
            np.logical_and(self._rested, same, out=self._rested)

    def _compact(self):
        """Drop the particles that left once they are a quarter of the state."""
        p = self._p
        n_active = int(np.count_nonzero(p.active))
        if p.size - n_active > max(0, p.size // 4):
            p.permute(np.flatnonzero(p.active))
            self._alloc_buffers()

    def _thread_count(self):
        limit = numba.config.NUMBA_NUM_THREADS
        if self._threads is not None:
            return min(self._threads, limit)
        n_active = int(np.count_nonzero(self._p.active))
        return max(1, min(limit, n_active // self.PARTICLES_PER_THREAD))

    def run_one_step(self, dt):
        """Advance the flow by ``dt`` seconds in stable internal sub-steps.

        Parameters
        ----------
        dt : float
            Time to advance (s), > 0.
        """
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be finite and > 0, got {dt!r}")
        remaining = dt
        self._fetch_fields()
        with numba_threads(self._thread_count()):
            while remaining > 1e-12 * dt:
                if not self._p.active.any():
                    self._time += remaining
                    self._at_rest = True
                    break
                remaining -= self._substep(remaining)
        if self._at_rest and self._update_topography and not self._applied:
            self.apply_to_topography()

    def run_until_rest(self, max_time=None, report_every=10.0, callback=None):
        """Run until the flow rests or ``max_time`` (s) has been simulated.

        Parameters
        ----------
        max_time : float, optional
            Longest simulated time (default: the component's ``max_time``).
        report_every : float
            Simulated seconds between calls of ``callback``.
        callback : callable, optional
            ``callback(component)`` after each chunk (e.g. a progress bar).
        """
        t_end = self._max_time if max_time is None else _positive("max_time", max_time)
        chunk = _positive("report_every", report_every)
        while self._time < t_end - 1e-9:
            self.run_one_step(min(chunk, t_end - self._time))
            if callback is not None:
                callback(self)
            if self._at_rest:
                break
        self._scatter(self._grid.at_node["landslide__deposit_thickness"])
        if self._update_topography and not self._applied:
            self.apply_to_topography()

    def apply_to_topography(self):
        """Remove the scar and add the deposit to the topography, in place.

        ``topographic__elevation += deposit - released``; where ``soil__depth``
        exists it becomes ``max(soil__depth - released, 0) + deposit``. The
        bed gradient used by the flow is refreshed. Applies once.
        """
        if self._applied:
            return
        at = self._grid.at_node
        deposit = at["landslide__deposit_thickness"]
        released = at["landslide__released_thickness"]
        z = at["topographic__elevation"]
        z[:] += deposit - released
        if "soil__depth" in at:
            soil = at["soil__depth"]
            soil[:] = np.maximum(soil - released, 0.0) + deposit
        self._grad = node_gradient(z, (self._geom[3], self._geom[4]), self._geom[2])
        self._grad_has_nan = bool(np.isnan(self._grad[0]).any())
        self._applied = True
