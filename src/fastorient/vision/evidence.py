"""What a frame and a target must show before FastOrient reports ``found=true``.

Two rules keep garbage from being taken for an object (issue 13):

- **A minimum frame size.** Below :data:`MIN_FRAME_SIDE` pixels on either side the area
  threshold (a fraction of the frame) falls to a few pixels and the morphology kernels are as
  large as the objects: :func:`check_frame_size` raises ``ValueError`` saying so.
- **The target must stand out from its surroundings more than the pixel noise does.** Random
  bytes segment into blobs (the background model fitted on a noisy border is wide, the blobs
  that survive the opening are chance clusters), but such a blob has the colour of what is
  around it: its mean (or median) colour differs from that of a ring around it by a fraction of
  the pixel-to-pixel noise. A real object differs by many times the noise, because camera pixels
  are correlated at the pixel scale, textures included. :func:`target_contrast` is that ratio and
  a target below :data:`MIN_CONTRAST` is not found.

Measured when the rule was set (issue 13), with this module's noise estimate: the correct
detections of 1,000 generated scenes (synthetic at 640x480 down to 64x48, held-out shapes and
floors, top and 60-degree views) stood out by 2.9 at the least (all but one above 4); the blobs
FastOrient found in 3,000 frames of pixel noise of eight kinds (fastorient.vision.noise_frames,
32x32 to 640x480) by 1.6 at the most (1.1 in improved mode). ``bench/holdout_check.py`` found
the same share before and after in improved mode (95.0 %); in paper mode the frames it no
longer counts were regions that were not the object (IoU <= 0.04) at a lucky angle.
"""
from __future__ import annotations

import math
from typing import Tuple

import cv2
import numpy as np

#: Smallest width and height (pixels) of a frame that FastOrient looks at.
MIN_FRAME_SIDE = 32

#: Smallest contrast (target against its ring, in units of the local pixel noise) of a target.
MIN_CONTRAST = 2.5

#: The ring around the target is this fraction of the square root of its area wide (>= 2 px).
RING_FRACTION = 0.15

# sigma of Gaussian noise from the median absolute difference of two neighbours: MAD / 0.6745,
# and the difference of two samples has sqrt(2) times the noise's sigma
_MAD_TO_SIGMA = 1.4826 / math.sqrt(2.0)
# ... and from their 75th percentile: |N(0, 2 sigma^2)| has it at 1.1503 * sqrt(2) sigma
_Q75_TO_SIGMA = 1.0 / (1.1503 * math.sqrt(2.0))
# pixel_noise reads about this many neighbour pairs of each direction at most
_NOISE_SAMPLES = 4096


def check_frame_size(shape) -> None:
    """Raise ``ValueError`` when a frame of ``shape`` (H, W, ...) is below the minimum size."""
    height, width = int(shape[0]), int(shape[1])
    if height < MIN_FRAME_SIDE or width < MIN_FRAME_SIDE:
        raise ValueError(f"frame of {width}x{height} pixels is too small: FastOrient needs at least "
                         f"{MIN_FRAME_SIDE}x{MIN_FRAME_SIDE} (its area thresholds and kernels are "
                         "relative to the frame)")


def _histograms(image: np.ndarray, mask=None) -> np.ndarray:
    """3x256 per-channel histograms of an HxWx3 uint8 image (``mask``: uint8, nonzero = counted)."""
    return np.stack([cv2.calcHist([image], [c], mask, [256], [0, 256]).ravel() for c in range(3)])


def _quantiles(hist: np.ndarray, qs) -> np.ndarray:
    """len(qs) x 3 per-channel quantiles (grey levels) from 3x256 histograms."""
    cum = np.cumsum(hist, axis=1)
    limits = np.asarray(qs, np.float64)[:, None, None] * cum[None, :, -1:]
    return np.count_nonzero(cum[None] < limits, axis=2).astype(np.float64)


def _medians(hist: np.ndarray) -> np.ndarray:
    """Per-channel medians from 3x256 histograms."""
    return _quantiles(hist, (0.5,))[0]


def pixel_noise(image: np.ndarray) -> float:
    """The pixel-scale noise of an HxWx3 uint8 image, grey levels (Euclidean over channels).

    From the absolute differences of horizontal and vertical neighbours (on every k-th row when
    the image has more than ``_NOISE_SAMPLES`` pixels), the largest of three estimates of the
    noise's sigma: from their median (robust to edges, Gaussian-consistent), from their 75th
    percentile (binary noise, where more than half the differences are 0) and half their mean
    (an image of flat blocks, whose differences are mostly 0 but for the jumps).
    """
    h, w = image.shape[:2]
    if h < 2 or w < 2:
        return 0.0
    k = max(1, int(math.sqrt(h * w / _NOISE_SAMPLES)))
    dx = cv2.absdiff(image[::k, 1:], image[::k, :-1]).reshape(-1, 1, 3)
    dy = cv2.absdiff(image[1::k], image[:h - 1:k]).reshape(-1, 1, 3)
    hist = _histograms(np.concatenate([dx, dy]))
    levels = np.arange(256, dtype=np.float64)
    mean = (hist @ levels) / np.maximum(hist.sum(axis=1), 1.0)
    median, upper = _quantiles(hist, (0.5, 0.75))
    return max(float(np.linalg.norm(_MAD_TO_SIGMA * median)), float(np.linalg.norm(_Q75_TO_SIGMA * upper)),
               0.5 * float(np.linalg.norm(mean)))


#: pixel_noise <= NOISE_BOUND * |mean |neighbour difference|| (see noise_bound)
NOISE_BOUND = 4.0 * 1.4826 / math.sqrt(2.0)


def noise_bound(image: np.ndarray) -> float:
    """An upper bound of :func:`pixel_noise` from the mean absolute neighbour differences.

    Each of pixel_noise's three estimates is at most 1.05 times the norm of the per-channel
    75th percentiles of the differences, or half the norm of their means; by Markov's inequality
    a 75th percentile is at most 4 times the mean.
    """
    h, w = image.shape[:2]
    if h < 2 or w < 2:
        return 0.0
    dx = cv2.mean(cv2.absdiff(image[:, 1:], image[:, :-1]))[:3]
    dy = cv2.mean(cv2.absdiff(image[1:], image[:-1]))[:3]
    n_x, n_y = h * (w - 1), (h - 1) * w
    mean = (np.asarray(dx) * n_x + np.asarray(dy) * n_y) / (n_x + n_y)
    return NOISE_BOUND * float(np.linalg.norm(mean))


def _target_and_ring(image: np.ndarray, region: np.ndarray, bbox):
    """``(roi, inside, ring)``: the target's neighbourhood in ``image`` and two uint8 masks of it,
    or None when the target is empty or fills its neighbourhood (no ring)."""
    height, width = image.shape[:2]
    x, y, w, h = (int(v) for v in bbox)
    area = int(cv2.countNonZero(region))
    if area == 0:
        return None
    r = max(2, int(round(RING_FRACTION * math.sqrt(area))))
    x0, y0, x1, y1 = max(0, x - r), max(0, y - r), min(width, x + w + r), min(height, y + h + r)
    inside = np.zeros((y1 - y0, x1 - x0), np.uint8)
    inside[y - y0:y - y0 + h, x - x0:x - x0 + w] = cv2.compare(region, 0, cv2.CMP_GT)
    # a square structuring element is separable (fast); the ring's exact shape does not matter
    grown = cv2.dilate(inside, cv2.getStructuringElement(cv2.MORPH_RECT, (2 * r + 1, 2 * r + 1)))
    ring = cv2.bitwise_and(grown, cv2.bitwise_not(inside))
    if cv2.countNonZero(ring) == 0:
        return None
    return np.ascontiguousarray(image[y0:y1, x0:x1]), inside, ring


def target_contrast(image: np.ndarray, region: np.ndarray, bbox: Tuple[int, int, int, int],
                    enough: float = math.inf) -> float:
    """How far a target stands out from its surroundings, in units of the local pixel noise.

    Args:
        image: HxWx3 uint8, the image the region was found in (working scale).
        region: h x w uint8 (nonzero = target) over ``bbox`` of ``image``.
        bbox: ``(x, y, w, h)`` of ``region`` in ``image``.
        enough: return as soon as the mean-colour contrast reaches this (the median is then
            not computed); the default computes both.

    Returns:
        The larger of the mean-colour and the median-colour distance between the target and a
        ring around it, divided by :func:`pixel_noise` of the target's neighbourhood (at least
        1 grey level). 0 when there is no ring (the target fills the frame) or no target pixel.
    """
    parts = _target_and_ring(image, region, bbox)
    if parts is None:
        return 0.0
    roi, inside, ring = parts
    if math.isfinite(enough):
        bounded = _bounded_contrast(roi, inside, ring)
        if bounded >= enough:
            return bounded
    noise = max(1.0, pixel_noise(roi))
    mean = float(np.linalg.norm(np.subtract(cv2.mean(roi, inside)[:3], cv2.mean(roi, ring)[:3]))) / noise
    if mean >= enough:
        return mean
    median = float(np.linalg.norm(_medians(_histograms(roi, inside)) - _medians(_histograms(roi, ring))))
    return max(mean, median / noise)


def _bounded_contrast(roi: np.ndarray, inside: np.ndarray, ring: np.ndarray) -> float:
    """The mean-colour contrast against :func:`noise_bound` instead of the noise: at most the
    contrast itself, and cheap. pixel_noise is at most NOISE_BOUND times the norm of the mean
    absolute neighbour difference (Markov: the 75th percentile of |d| is at most 4 times its
    mean), so a target that clears a level against the bound clears it against the noise."""
    dist = float(np.linalg.norm(np.subtract(cv2.mean(roi, inside)[:3], cv2.mean(roi, ring)[:3])))
    return dist / max(1.0, noise_bound(roi))


def clearly_stands_out(image: np.ndarray, region: np.ndarray, bbox: Tuple[int, int, int, int]) -> bool:
    """Whether the target reaches :data:`MIN_CONTRAST` against the noise's upper bound (then it
    stands out; when not, only :func:`stands_out` can tell)."""
    parts = _target_and_ring(image, region, bbox)
    return parts is not None and _bounded_contrast(*parts) >= MIN_CONTRAST


def stands_out(image: np.ndarray, region: np.ndarray, bbox: Tuple[int, int, int, int]) -> bool:
    """Whether :func:`target_contrast` reaches :data:`MIN_CONTRAST` (an object, not noise)."""
    return target_contrast(image, region, bbox, enough=MIN_CONTRAST) >= MIN_CONTRAST
