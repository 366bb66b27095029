"""Helpers of the tests: directions and orientations."""

import numpy as np


def directions(count, seed=20261218):
    """Directions of assorted lengths (not normalised) in every octant, with six decimals: the
    calculator's JSON reader (serde_json's default float parsing) reads such numbers exactly,
    while it may miss a 17-digit number by an ulp."""
    rng = np.random.default_rng(seed)
    return np.round(rng.normal(size=(count, 3)) * rng.uniform(0.2, 5.0, size=(count, 1)), 6)


def unit(v):
    """Rows of v normalised as aniso_elastic::green::unit normalises the calculator's `normal`:
    n / sqrt(x² + y² + z²), the sum left to right, to the same bits."""
    v = np.asarray(v, dtype=np.float64)
    length = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
    return v / length[:, None]


def random_quaternions(rng, count):
    q = rng.normal(size=(count, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]
