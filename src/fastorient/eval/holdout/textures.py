"""Table textures generated here for the tuning pool (source ids ``generated:<name>``).

The held-out pool's hardest tables are photographs of high-contrast surfaces: brick and gravel
for gray on gray, a printed page and text for white on white. The tuning pool had no surface like
them, and the detector, tuned and trained on it, was never shown one. These are drawn here from
a fixed seed, with OpenCV's shapes and Hershey fonts; no photograph is read, so the two pools
still share no source:

- ``page``: lines of black words on off-white paper, in columns, with headings;
- ``paving``: stones in a running bond, each of its own gray and grain, with mortar joints darker
  or lighter than the stones;
- ``gravel``: thousands of pebbles of many grays, shaded from one side, over dark gaps.
"""
from __future__ import annotations

import string

import cv2
import numpy as np

#: The generated textures (``generated:<name>``).
GENERATED = ("page", "paving", "gravel")
#: Side of a generated texture, pixels.
SIZE = 768


def generated_texture(name: str) -> np.ndarray:
    """The RGB uint8 texture ``name`` (one of :data:`GENERATED`), SIZE x SIZE, deterministic."""
    if name not in GENERATED:
        raise ValueError(f"generated texture must be one of {GENERATED}, got {name!r}")
    rng = np.random.default_rng(GENERATED.index(name) + 4242)
    gray = {"page": _page, "paving": _paving, "gravel": _gravel}[name](rng)
    grain = rng.normal(0, 2.0, gray.shape).astype(np.float32)
    img = np.clip(gray.astype(np.float32) + grain, 0, 255).astype(np.uint8)
    tint = np.array({"page": (1.0, 0.99, 0.96), "paving": (1.0, 0.98, 0.95),
                     "gravel": (1.0, 0.99, 0.97)}[name], np.float32)
    return np.clip(img[..., None].astype(np.float32) * tint, 0, 255).astype(np.uint8)


def _words(rng, n: int) -> str:
    letters = np.array(list(string.ascii_lowercase))
    return " ".join("".join(rng.choice(letters, int(rng.integers(2, 10)))) for _ in range(n))


def _page(rng) -> np.ndarray:
    img = np.full((SIZE, SIZE), 238, np.uint8)
    fonts = (cv2.FONT_HERSHEY_SIMPLEX, cv2.FONT_HERSHEY_COMPLEX, cv2.FONT_HERSHEY_TRIPLEX,
             cv2.FONT_HERSHEY_DUPLEX)
    columns = int(rng.integers(1, 3))
    width = SIZE // columns
    for c in range(columns):
        y = int(rng.integers(20, 40))
        while y < SIZE - 10:
            heading = rng.uniform() < 0.08
            scale = rng.uniform(0.8, 1.1) if heading else rng.uniform(0.4, 0.65)
            font = fonts[int(rng.integers(len(fonts)))]
            thick = 2 if heading else int(rng.integers(1, 3))
            text = _words(rng, 3 if heading else 12)
            cv2.putText(img, text, (c * width + 12, y), font, scale, int(rng.integers(20, 70)), thick,
                        cv2.LINE_AA)
            y += int(34 * scale) + int(rng.integers(2, 8)) + (16 if heading else 0)
    return img


def _paving(rng) -> np.ndarray:
    mortar = int(rng.choice([70, 205]))
    img = np.full((SIZE, SIZE), mortar, np.float32)
    h, w = 48, 104
    joint = 6
    for row, y in enumerate(range(-h, SIZE + h, h)):
        offset = (row % 2) * w // 2
        for x in range(-w - offset, SIZE + w, w):
            level = rng.uniform(95, 185)
            stone = np.full((h - joint, w - joint), level, np.float32)
            stone += rng.normal(0, rng.uniform(3, 12), stone.shape).astype(np.float32)
            stone += np.linspace(-1, 1, w - joint)[None, :] * rng.uniform(-10, 10)
            y0, x0 = max(0, y), max(0, x)
            y1, x1 = min(SIZE, y + h - joint), min(SIZE, x + w - joint)
            if y1 > y0 and x1 > x0:
                img[y0:y1, x0:x1] = stone[y0 - y:y1 - y, x0 - x:x1 - x]
    return np.clip(cv2.GaussianBlur(img, (3, 3), 0), 0, 255).astype(np.uint8)


def _gravel(rng) -> np.ndarray:
    img = np.full((SIZE, SIZE), 35, np.float32)
    light = np.array([-0.6, -0.8])
    yy, xx = np.mgrid[-17:17, -17:17].astype(np.float32)
    slope = 40 * (xx * light[0] + yy * light[1]) / 17.0   # lit from one side
    for _ in range(5200):
        cx, cy = rng.uniform(0, SIZE, 2)
        a, b = rng.uniform(4, 16), rng.uniform(3, 11)
        angle = rng.uniform(0, 180)
        level = rng.uniform(70, 215)
        mask = np.zeros((34, 34), np.uint8)
        cv2.ellipse(mask, (17, 17), (int(a), int(b)), angle, 0, 360, 255, -1)
        shade = level + slope
        x0, y0 = int(cx) - 17, int(cy) - 17
        sx0, sy0 = max(0, -x0), max(0, -y0)
        sx1, sy1 = min(34, SIZE - x0), min(34, SIZE - y0)
        if sx1 <= sx0 or sy1 <= sy0:
            continue
        region = img[y0 + sy0:y0 + sy1, x0 + sx0:x0 + sx1]
        m = mask[sy0:sy1, sx0:sx1] > 0
        region[m] = shade[sy0:sy1, sx0:sx1][m]
    return np.clip(img, 0, 255).astype(np.uint8)


__all__ = ["GENERATED", "SIZE", "generated_texture"]
