"""Statistics of axes: angles that are only defined modulo pi.

An object's long axis at +89 degrees and one at -89 degrees are 2 degrees apart, not 178. The
paper takes the plain median of the 15 per-frame orientations, which for an object lying near
the vertical mixes the two ends of the (-90, 90] range and can return a value near 0 -- the
perpendicular of the truth. These functions double the angles (axial -> circular data, Mardia &
Jupp, "Directional Statistics", ch. 9), work on the circle, and halve the result.
"""
from __future__ import annotations

import math
from typing import Iterable

import numpy as np

HALF_PI = math.pi / 2


def wrap_axial(angle):
    """Wrap an axis angle (or an array of them) into (-pi/2, pi/2].

    The project's one wrap of axis angles (MATLAB regionprops' Orientation convention): +pi/2 is
    kept, -pi/2 becomes +pi/2. ``a + pi * floor((pi/2 - a) / pi)``, then one half turn more when
    rounding put the result an ulp outside the range (e.g. just above -pi/2). The C++ servo
    module's ``wrap_axial`` computes exactly the same. Non-finite input gives NaN.

    Args:
        angle: radians, scalar or array.

    Returns:
        The same axis expressed in (-pi/2, pi/2]; a float for a scalar input.
    """
    if isinstance(angle, (float, int)):
        a = float(angle)
        if not math.isfinite(a):
            return math.nan
        wrapped = a + math.pi * math.floor((HALF_PI - a) / math.pi)
        if wrapped > HALF_PI:
            wrapped -= math.pi
        elif wrapped <= -HALF_PI:
            wrapped += math.pi
        return wrapped
    a = np.asarray(angle, dtype=float)
    with np.errstate(invalid="ignore"):
        wrapped = a + math.pi * np.floor((HALF_PI - a) / math.pi)
        wrapped = np.where(wrapped > HALF_PI, wrapped - math.pi, wrapped)
        wrapped = np.where(wrapped <= -HALF_PI, wrapped + math.pi, wrapped)
    if wrapped.ndim == 0:
        return float(wrapped)
    return wrapped


def axial_difference(a, b):
    """Signed smallest difference ``a - b`` between axes, in (-pi/2, pi/2]."""
    return wrap_axial(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))


def _angles(angles: Iterable[float]) -> np.ndarray:
    a = np.asarray(list(angles) if not isinstance(angles, np.ndarray) else angles, dtype=float)
    a = a.ravel()
    if a.size == 0:
        raise ValueError("expected at least one angle, got none")
    if not np.all(np.isfinite(a)):
        raise ValueError("expected finite angles (radians)")
    return a


def axial_median(angles: Iterable[float]) -> float:
    """Median of axes, robust across the +-pi/2 seam.

    The doubled angles are put on the circle; the reference is their circular medoid (the sample
    with the smallest summed arc distance to the others), the ordinary median is taken of the
    arc offsets from it, and the result is halved and wrapped.

    Args:
        angles: axis angles in radians (any range; only their value mod pi matters).

    Returns:
        The median axis in (-pi/2, pi/2].

    Raises:
        ValueError: no angles, or a non-finite one.
    """
    a = _angles(angles)
    doubled = 2.0 * a
    offsets = np.angle(np.exp(1j * (doubled[:, None] - doubled[None, :])))  # (-pi, pi]
    medoid = doubled[int(np.argmin(np.abs(offsets).sum(axis=0)))]
    rel = np.angle(np.exp(1j * (doubled - medoid)))
    return wrap_axial((medoid + float(np.median(rel))) / 2.0)


def axial_spread(angles: Iterable[float]) -> float:
    """Circular standard deviation of axes, in radians (0 when all agree).

    ``sqrt(-2 ln R) / 2`` where ``R`` is the mean resultant length of the doubled angles; for
    tightly clustered axes it is close to their ordinary standard deviation.

    Args:
        angles: axis angles in radians.

    Returns:
        The spread in radians (large, growing without bound, for axes uniformly spread).

    Raises:
        ValueError: no angles, or a non-finite one.
    """
    a = _angles(angles)
    r = float(np.abs(np.mean(np.exp(2j * a))))
    if r >= 1.0 - 1e-15:
        return 0.0
    if r <= 1e-12:
        return math.inf
    return math.sqrt(-2.0 * math.log(r)) / 2.0


def plain_median(angles: Iterable[float]) -> float:
    """The paper's median: the ordinary median of angles in (-pi/2, pi/2] (no axial care)."""
    return wrap_axial(float(np.median(wrap_axial(_angles(angles)))))


def plain_spread(angles: Iterable[float]) -> float:
    """The ordinary standard deviation of angles in (-pi/2, pi/2] (paper mode's spread)."""
    return float(np.std(wrap_axial(_angles(angles))))
