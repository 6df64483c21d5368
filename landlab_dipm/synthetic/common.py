"""What every step of a synthetic area shares: codes, kinds, units, random streams."""

import math

import numpy as np

__all__ = [
    "DEFAULT_CRS",
    "LANDCOVER_CLASSES",
    "COVARIATE_KINDS",
    "COVARIATE_UNITS",
    "TRUTH_FILE",
    "smooth_random_field",
]

#: JGD2011 / Japan Plane Rectangular CS XII (Hokkaido, Iburi included), metres.
DEFAULT_CRS = "EPSG:6680"

#: Land-cover codes: code -> (label, colour).
LANDCOVER_CLASSES = {
    1: ("forest", "#2d6a2d"),
    2: ("grass", "#a6d96a"),
    3: ("field", "#e8cf7a"),
    4: ("water", "#2b83ba"),
}

#: Kind of each covariate :func:`make_covariates` returns.
COVARIATE_KINDS = {
    "landcover": "categorical",
    "soil_depth": "continuous",
    "wetness": "continuous",
    "geology_index": "continuous",
}

#: Units of the continuous covariates (``units`` in ``area.toml``).
COVARIATE_UNITS = {"soil_depth": "m", "wetness": "1", "geology_index": "1"}

#: Name of the file holding the hidden truth of an area.
TRUTH_FILE = "truth.json"


def _rng(seed, stream):
    """Independent generator ``stream`` of ``seed`` (terrain, failures, ...)."""
    return np.random.default_rng([int(seed), int(stream)])


def smooth_random_field(shape, dx, length, rng):
    """Gaussian random field of zero mean, unit variance, correlation ``length``.

    White noise filtered in Fourier space with a Gaussian of standard
    deviation ``length`` (m); periodic.

    Examples
    --------
    >>> import numpy as np
    >>> f = smooth_random_field((64, 64), 10.0, 50.0, np.random.default_rng(0))
    >>> round(float(f.mean()), 6) == 0.0, round(float(f.std()), 6)
    (True, 1.0)
    """
    noise = rng.standard_normal(shape)
    ky = np.fft.fftfreq(shape[0], d=dx)[:, None]
    kx = np.fft.rfftfreq(shape[1], d=dx)[None, :]
    kernel = np.exp(-2.0 * (math.pi * length) ** 2 * (kx**2 + ky**2))
    f = np.fft.irfft2(np.fft.rfft2(noise) * kernel, s=shape)
    f -= f.mean()
    return f / f.std()
