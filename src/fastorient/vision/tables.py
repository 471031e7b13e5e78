"""The tables of the synthetic scenes (:mod:`fastorient.vision.synthetic`): the paper's
backgrounds as float32 images, deterministic from a random generator."""
from __future__ import annotations

import math
from typing import Sequence, Tuple

import cv2
import numpy as np

BACKGROUNDS = ("beige", "white", "dark", "desk", "wood", "cluttered")


def smooth_noise(rng: np.random.Generator, shape: Tuple[int, int], scale: float) -> np.ndarray:
    """Zero-mean, unit-ish smooth noise with features of about ``scale`` pixels."""
    h, w = shape
    sh, sw = max(2, int(h / scale) + 2), max(2, int(w / scale) + 2)
    coarse = rng.standard_normal((sh, sw)).astype(np.float32)
    return cv2.resize(coarse, (w, h), interpolation=cv2.INTER_CUBIC)


def _wood(rng: np.random.Generator, shape: Tuple[int, int], base: Sequence[float]) -> np.ndarray:
    h, w = shape
    theta = rng.uniform(0, math.pi)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    along = xx * math.cos(theta) + yy * math.sin(theta)
    warp = smooth_noise(rng, shape, 60) * 8
    grain = np.sin((along + warp) / rng.uniform(3.0, 6.0)) * 0.5 + 0.5
    rings = np.sin((along + warp * 3) / 25.0) * 0.5 + 0.5
    shade = 1.0 - 0.18 * grain ** 3 - 0.10 * rings
    return np.asarray(base, np.float32)[None, None, :] * shade[..., None]


def _crushed_black(rng: np.random.Generator, shape: Tuple[int, int],
                   texture: float = 0.0) -> np.ndarray:
    """A black surface as a camera with crushed blacks sees it: mostly exactly [0, 0, 0]."""
    v = np.maximum(rng.normal(-3.0, 3.0, shape).astype(np.float32) + texture, 0)
    return np.repeat(v[..., None], 3, axis=2)


def make_background(name: str, rng: np.random.Generator,
                    shape: Tuple[int, int] = (480, 640)) -> np.ndarray:
    """An HxWx3 float32 background image (0..255) of one of :data:`BACKGROUNDS`.

    ``"cluttered"`` only makes the floor; :func:`fastorient.vision.synthetic.random_scene` adds
    the clutter.
    """
    h, w = shape
    if name == "beige":
        base = np.array([214, 192, 152], np.float32) * rng.uniform(0.92, 1.04)
        img = np.broadcast_to(base, (h, w, 3)).copy()
        img *= (1 + 0.03 * smooth_noise(rng, shape, 40))[..., None]
    elif name == "white":
        base = np.array([236, 236, 232], np.float32) * rng.uniform(0.95, 1.02)
        img = np.broadcast_to(base, (h, w, 3)).copy()
    elif name == "dark":
        img = _crushed_black(rng, shape, 4.0 * np.abs(smooth_noise(rng, shape, 30)))
    elif name == "wood":
        img = _wood(rng, shape, np.array([176, 124, 78]) * rng.uniform(0.9, 1.1))
    elif name == "desk":
        img = _wood(rng, shape, np.array([150, 105, 68]) * rng.uniform(0.9, 1.1))
        # a black desk mat under the centre, covering well over a third of the frame
        mat = np.zeros(shape, np.uint8)
        x0, x1 = int(w * rng.uniform(0.05, 0.2)), int(w * rng.uniform(0.8, 1.0))
        y0, y1 = int(h * rng.uniform(0.12, 0.25)), h
        mat[y0:y1, x0:x1] = 1
        black = _crushed_black(rng, shape)
        img = np.where(mat[..., None] > 0, black, img)
    elif name == "cluttered":
        base = np.array([168, 172, 178], np.float32) * rng.uniform(0.9, 1.05)
        img = np.broadcast_to(base, (h, w, 3)).copy()
        img *= (1 + 0.05 * smooth_noise(rng, shape, 12))[..., None]
    else:
        raise ValueError(f"unknown background {name!r}; expected one of {BACKGROUNDS}")
    return img
