"""Step 3 of a synthetic area: land cover, soil depth, wetness and a decoy."""

import numpy as np
from scipy import ndimage

from .common import _rng, smooth_random_field

__all__ = ["make_covariates"]


def make_covariates(terrain, *, seed, wet_reach_m=150.0):
    """Land cover, soil depth, wetness and a decoy on the terrain's grid.

    - ``landcover`` (categorical, :data:`LANDCOVER_CLASSES`): forest (1) on
      most of the hills with grass (2) clearings; fields (3) on the valley
      floor with forest patches and windbreaks, grass at the hill foot;
      water (4) on the river.
    - ``soil_depth`` (m): 0.3-2.5 m on the hills, thinner on steep slopes;
      2.5-4 m of deposits on the floor.
    - ``wetness`` (0..1): highest at the river, high on the floor and in the
      tributary valleys, low on the hills. Its river term decays over
      ``wet_reach_m`` from the river: with the default 150 m, the floor is
      above 0.6 up to about 225 m from the river; a shorter reach confines
      the wet ground to a band along the river.
    - ``geology_index`` (0..1): a smooth random field, structured in space but
      tied to no physics: the decoy a diagnosis must not pick.

    Parameters
    ----------
    terrain : Terrain
    seed : int
    wet_reach_m : float
        Decay length of the wetness away from the river (m).

    Returns
    -------
    dict of str to ndarray
        float64, node order, shape ``terrain.shape``; kinds in
        :data:`COVARIATE_KINDS`.

    Examples
    --------
    >>> from landlab_dipm.synthetic import make_terrain
    >>> t = make_terrain((60, 60), 10.0, seed=3, kind="valley")
    >>> cov = make_covariates(t, seed=3)
    >>> sorted(cov), sorted(np.unique(cov["landcover"]).tolist())
    (['geology_index', 'landcover', 'soil_depth', 'wetness'], [1.0, 2.0, 3.0, 4.0])
    >>> bool((cov["wetness"][t.river] > 0.9).all())
    True
    """
    rng = _rng(seed, 2)
    dx = terrain.dx
    shape = terrain.shape
    floor, river, valleys = terrain.floor, terrain.river, terrain.valleys
    slope = terrain.slope_deg()
    x, y = terrain.xy

    def field_(length):
        return smooth_random_field(shape, dx, length, rng)

    clearing = field_(150.0) > 0.1
    floor_forest = field_(120.0) > 1.0
    belt_every = rng.uniform(300.0, 500.0)
    belt_dir = rng.integers(2)
    belt = np.abs(((x if belt_dir else y) - x.min()) % belt_every) < max(dx, 15.0)
    hill_dist = ndimage.distance_transform_edt(floor) * dx
    landcover = np.where(floor, 3.0, 1.0)
    landcover[~floor & clearing] = 2.0
    landcover[floor & (floor_forest | belt)] = 1.0
    landcover[floor & (hill_dist <= 20.0) & ~floor_forest] = 2.0
    landcover[river] = 4.0

    noise = field_(200.0)
    hill_soil = 2.4 * np.exp(-slope / 28.0) * (1.0 + 0.15 * noise)
    floor_soil = 3.2 + 0.4 * noise
    soil = np.where(floor, floor_soil, np.clip(hill_soil, 0.3, 2.5))
    soil[river] = 0.5

    if river.any():
        near_river = np.exp(
            -ndimage.distance_transform_edt(~river) * dx / float(wet_reach_m)
        )
    else:
        near_river = np.zeros(shape)
    if valleys.any():
        near_valley = np.exp(-ndimage.distance_transform_edt(~valleys) * dx / 25.0)
    else:
        near_valley = np.zeros(shape)
    near_floor = np.exp(-ndimage.distance_transform_edt(~floor) * dx / 40.0)
    wetness = (
        0.1
        + 0.25 * near_floor
        + 0.15 * floor
        + 0.45 * near_river
        + 0.2 * near_valley * ~floor
        + 0.04 * field_(100.0)
    )
    wetness[river] = 1.0
    wetness = np.clip(wetness, 0.0, 1.0)

    geology = np.clip(0.5 + 0.2 * field_(350.0), 0.0, 1.0)
    return {
        "landcover": landcover,
        "soil_depth": soil,
        "wetness": wetness,
        "geology_index": geology,
    }
