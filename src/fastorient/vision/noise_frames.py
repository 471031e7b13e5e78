"""Frames with no object in them: noise of many kinds, for fuzzing FastOrient (issue 13).

Every kind draws each pixel independently (no spatial structure), so none of them shows an
object and FastOrient must never report ``found=true`` on one, whatever the frame size:

==================  ==========================================================================
``uniform``         random bytes (what a corrupted or misread buffer looks like)
``range``           uniform in a random sub-range per channel
``binary``          each channel 0 or 255 (the eight saturated colours)
``gauss``           Gaussian around a random colour, sigma 1..80 (a blank table and sensor noise)
``grey``            random grey levels (a mono frame sent as rgb8)
``one channel``     one channel random, the others constant
``salt and pepper`` random pixels, 1..90 %, on a constant colour
``float bits``      the bytes of float32 NaN, inf, 0 and random values read as RGB
==================  ==========================================================================

:func:`noise_frame` is deterministic from its seed (tests and ``bench/fuzz_node.py`` use it).
"""
from __future__ import annotations

from typing import Tuple

import numpy as np

NOISE_KINDS = ("uniform", "range", "binary", "gauss", "grey", "one channel", "salt and pepper",
               "float bits")


def noise_frame(kind: str, shape: Tuple[int, int], seed: int) -> np.ndarray:
    """An HxWx3 uint8 frame of pixel-independent noise of ``kind`` (see the module's table).

    Raises:
        ValueError: an unknown kind, or a shape that is not two positive ints.
    """
    if kind not in NOISE_KINDS:
        raise ValueError(f"unknown noise kind {kind!r}; expected one of {NOISE_KINDS}")
    h, w = (int(v) for v in shape)
    if h <= 0 or w <= 0:
        raise ValueError(f"expected a positive (height, width), got {shape!r}")
    rng = np.random.default_rng(seed)
    if kind == "uniform":
        return rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    if kind == "range":
        lo = rng.integers(0, 256, 3)
        hi = np.minimum(255, lo + rng.integers(1, 256, 3))
        return rng.integers(lo, hi + 1, (h, w, 3)).astype(np.uint8)
    if kind == "binary":
        return (rng.integers(0, 2, (h, w, 3)) * 255).astype(np.uint8)
    if kind == "gauss":
        mean, sigma = rng.uniform(0, 255, 3), rng.uniform(1, 80)
        return np.clip(rng.normal(mean, sigma, (h, w, 3)), 0, 255).astype(np.uint8)
    if kind == "grey":
        return np.repeat(rng.integers(0, 256, (h, w, 1), dtype=np.uint8), 3, axis=2)
    img = np.empty((h, w, 3), np.uint8)
    img[:] = rng.integers(0, 256, 3)
    if kind == "one channel":
        img[..., rng.integers(0, 3)] = rng.integers(0, 256, (h, w))
    elif kind == "salt and pepper":
        hit = rng.random((h, w)) < rng.uniform(0.01, 0.9)
        img[hit] = rng.integers(0, 256, (int(hit.sum()), 3))
    else:  # float bits
        floats = rng.choice(np.array([np.nan, np.inf, -np.inf, 0.0], np.float32), (h, w))
        random = rng.random((h, w)) < 0.5
        floats[random] = rng.standard_normal(int(random.sum())).astype(np.float32)
        img = np.ascontiguousarray(floats.view(np.uint8).reshape(h, w, 4)[..., :3])
    return img


__all__ = ["NOISE_KINDS", "noise_frame"]
