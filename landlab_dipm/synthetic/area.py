"""An in-memory synthetic area (:class:`SyntheticArea`) and its truth run."""

from dataclasses import dataclass, field
from pathlib import Path

from .covariates import make_covariates
from .failures import make_failures
from .terrain import Terrain, make_terrain

__all__ = ["SyntheticArea", "make_synthetic_area", "truth_run"]


@dataclass
class SyntheticArea:
    """An in-memory synthetic area: terrain, failures and covariates.

    Attributes
    ----------
    terrain : Terrain
    failures : geopandas.GeoDataFrame
        With ``depth_m``.
    covariates : dict of str to ndarray
        Node order, shape ``terrain.shape``.
    name : str
    """

    terrain: Terrain
    failures: object
    covariates: dict = field(default_factory=dict)
    name: str = "synthetic"

    def to_grid(self):
        """A fresh grid with ``topographic__elevation`` and ``covariate__<name>``."""
        grid = self.terrain.to_grid()
        for cname, values in self.covariates.items():
            grid.add_field(
                f"covariate__{cname}", values.ravel().astype(float), at="node"
            )
        return grid


def make_synthetic_area(
    shape,
    dx,
    *,
    seed,
    n_failures,
    name="synthetic",
    covariate_options=None,
    **terrain_options,
):
    """Terrain, failures and covariates in one call (see the step functions).

    ``terrain_options`` (``kind``, ``river``, ``xy_of_lower_left``, ``crs``,
    ``base_elevation``) go to :func:`make_terrain`, with its defaults;
    ``covariate_options`` go to :func:`make_covariates`.

    Examples
    --------
    >>> area = make_synthetic_area((60, 60), 10.0, seed=3, n_failures=2)
    >>> grid = area.to_grid()
    >>> "covariate__landcover" in grid.at_node, len(area.failures)
    (True, 2)
    """
    terrain = make_terrain(shape, dx, seed=seed, **terrain_options)
    margin = min(30 * terrain.dx, 0.1 * min(terrain.shape) * terrain.dx)
    failures = make_failures(terrain, seed=seed, n=n_failures, margin=margin)
    covariates = make_covariates(terrain, seed=seed, **(covariate_options or {}))
    return SyntheticArea(terrain, failures, covariates, name)


def _grid_and_failures(area, failures):
    """(grid, failures GeoDataFrame with depth_m) from any form of area."""
    from landlab import RasterModelGrid

    if isinstance(area, SyntheticArea):
        return area.to_grid(), area.failures
    if isinstance(area, RasterModelGrid):
        if failures is None:
            raise ValueError(
                "truth_run on a grid needs failures= (polygons with depth_m)"
            )
        return area, failures
    if isinstance(area, (str, Path)):
        from ..io.area import load_area

        area = load_area(area)
    if hasattr(area, "grid") and hasattr(area, "failures"):
        return area.grid, area.failures
    raise TypeError(
        "area must be an area folder, an io.Area, a SyntheticArea or a "
        f"RasterModelGrid, got {type(area).__name__}"
    )


def truth_run(
    area,
    *,
    effects=(),
    manning_n=0.1,
    critical_angle_deg=6.0,
    spacing=5.0,
    failures=None,
    max_time=1800.0,
    return_model=False,
    **component_args,
):
    """Run the DIPM with the hidden effect(s); the affected area as a mask.

    Parameters
    ----------
    area : path-like, io.Area, SyntheticArea or RasterModelGrid
        An area folder (loaded with :func:`~landlab_dipm.io.area.load_area`),
        a loaded area, an in-memory synthetic area, or a grid with
        ``topographic__elevation`` and the covariates the effects need.
    effects : sequence of Effect or str
        The hidden physics: instances or specs (``NAME[:param=value,...]``).
    manning_n, critical_angle_deg, spacing : float
        Baseline parameters (paper: n = 0.1, i_cr = 6 degrees; d0 = 5 m).
    failures : geopandas.GeoDataFrame, optional
        Failure polygons with ``depth_m``; required with a bare grid.
    max_time : float
        Longest simulated time (s).
    return_model : bool
        Also return the component.
    **component_args
        Passed on to :class:`~landlab_dipm.DepthIntegratedParticleMethod`.

    Returns
    -------
    mask : ndarray of bool, (nrows, ncols)
        Node order; True where the flow has been (sources and runout).
    model : DepthIntegratedParticleMethod
        Only with ``return_model=True``.

    Examples
    --------
    >>> area = make_synthetic_area((60, 60), 10.0, seed=3, n_failures=2)
    >>> mask = truth_run(area, effects=["landcover_roughness:factor=2"])
    >>> mask.shape, bool(mask.sum() > 10)
    ((60, 60), True)
    """
    from ..component import DepthIntegratedParticleMethod
    from ..effects.registry import make_effect
    from ..seeding import seed_from_polygons

    grid, failures = _grid_and_failures(area, failures)
    effects = [make_effect(e) for e in effects]
    origin = (float(grid.x_of_node[0]), float(grid.y_of_node[0]))
    x, y, volume, h0, source = seed_from_polygons(
        list(failures.geometry),
        failures["depth_m"].to_numpy(float),
        spacing,
        origin=origin,
    )
    model = DepthIntegratedParticleMethod(
        grid,
        manning_n=manning_n,
        critical_angle_deg=critical_angle_deg,
        spacing=spacing,
        particles={"x": x, "y": y, "volume": volume, "h0": h0, "source": source},
        effects=effects,
        max_time=max_time,
        **component_args,
    )
    model.run_until_rest()
    shape = (grid.number_of_node_rows, grid.number_of_node_columns)
    mask = grid.at_node["landslide__affected"].reshape(shape) > 0
    return (mask, model) if return_model else mask
