"""Improved mode's background model: the colours of the image border (a ROS-free step).

Split out of :mod:`fastorient.vision.steps`, which re-exports these names.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import List, Tuple

import cv2
import numpy as np

from fastorient.vision.params import Params


@dataclass(frozen=True)
class BackgroundModel:
    """One background colour and the band of colours around it that count as background.

    ``frame`` is an orthonormal RGB basis whose first axis points along the background colour;
    along it a pixel's coordinate is its brightness (a shadow scales it down, a highlight up), the
    other two are its chromatic deviation (Horprasert, Harwood, Davis 1999).
    """

    colour: np.ndarray      # (3,) float, mean RGB of the cluster
    frame: np.ndarray       # (3, 3) rows e0 (along colour), e1, e2
    low: np.ndarray         # (3,) lower band edges in frame coordinates (shadows included)
    high: np.ndarray        # (3,) upper band edges (highlights included)
    share: float            # fraction of the border in this cluster
    texture_low: float = 0.0   # brightness band of the border's own texture, without the
    texture_high: float = 0.0  # shadow/highlight allowance
    spread: float = 0.0        # brightness range of the cluster's own border pixels (the
                               # border_percentile's two ends): shading, texture


@lru_cache(maxsize=16)
def band_index(h: int, w: int, b: int, edge: int = 0) -> np.ndarray:
    """Flat (row-major) indices of the band ``b`` pixels wide around an ``h`` x ``w`` image,
    without its outermost ``edge`` rows and columns: the top rows, the bottom rows, then the
    left and right strips between them (read-only; one array per size, reused), for
    ``2 * b <= min(h, w)``."""
    grid = np.arange(h * w).reshape(h, w)
    e = edge
    index = np.concatenate([grid[e:b, e:w - e].ravel(), grid[h - b:h - e, e:w - e].ravel(),
                            grid[b:h - b, e:b].ravel(), grid[b:h - b, w - b:w - e].ravel()])
    index.flags.writeable = False
    return index


def border_samples(rgb: np.ndarray, fraction: float, max_samples: int = 300) -> np.ndarray:
    """RGB samples (float32, Nx3) from a band around the image border.

    The band is ``fraction`` of the shorter side wide; samples are taken on a regular stride so
    the result is deterministic.
    """
    h, w = rgb.shape[:2]
    index = band_index(h, w, max(1, int(round(fraction * min(h, w)))))
    stride = max(1, index.size // max_samples)
    return rgb.reshape(-1, 3)[index[::stride]].astype(np.float32)


def column_median(a: np.ndarray) -> np.ndarray:
    """``np.median(a, axis=0)`` of an NxC array, the same values; for an odd N one partition
    (a quarter of numpy's time on the border's 301 samples)."""
    n = len(a)
    if n % 2 == 0:
        return np.median(a, axis=0)
    return np.partition(a, n // 2, axis=0)[n // 2]


def _kmeans(samples: np.ndarray, k: int, iterations: int = 10) -> Tuple[np.ndarray, np.ndarray]:
    """Deterministic k-means on Nx3 float32 samples: farthest-point start, then ``cv2.kmeans``.

    Starting from given labels (``KMEANS_USE_INITIAL_LABELS``) keeps OpenCV's k-means free of its
    random initialisation, so a frame always gives the same background model.
    """
    centres = [column_median(samples)]
    dists = [((samples - centres[0]) ** 2).sum(axis=1)]   # each sample's to each centre
    d = dists[0]
    for _ in range(1, min(k, len(samples))):
        centres.append(samples[int(np.argmax(d))])
        dists.append(((samples - centres[-1]) ** 2).sum(axis=1))
        d = np.minimum(d, dists[-1])
    centres = np.asarray(centres, np.float32)
    if len(centres) == 1:
        return centres, np.zeros(len(samples), np.int32)
    labels = np.argmin(np.stack(dists), axis=0).astype(np.int32).reshape(-1, 1)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, iterations, 0.5)
    _, labels, centres = cv2.kmeans(samples, len(centres), labels, criteria, 1,
                                    cv2.KMEANS_USE_INITIAL_LABELS)
    return centres, labels.ravel()


def _frame(colour: np.ndarray) -> np.ndarray:
    """Orthonormal basis with its first row along ``colour`` (grey if the colour is ~black)."""
    r, g, b = (float(v) for v in colour)
    n = math.sqrt(r * r + g * g + b * b)
    e0 = (r / n, g / n, b / n) if n > 1e-3 else (1 / math.sqrt(3),) * 3
    helper = (1.0, -1.0, 0.0) if abs(e0[2]) > 0.9 else (0.0, 0.0, 1.0)
    dot = sum(h * e for h, e in zip(helper, e0))
    e1 = [h - e * dot for h, e in zip(helper, e0)]
    n1 = math.sqrt(sum(v * v for v in e1))
    e1 = [v / n1 for v in e1]
    e2 = (e0[1] * e1[2] - e0[2] * e1[1], e0[2] * e1[0] - e0[0] * e1[2],
          e0[0] * e1[1] - e0[1] * e1[0])
    return np.array([e0, e1, e2])


def _fit_model(members: np.ndarray, share: float, params: Params) -> BackgroundModel:
    """One background colour and its band from the border pixels ``members`` (Nx3)."""
    # (OpenCV's mean, in double: numpy's axis-0 mean took a tenth of the frame's time here)
    colour = np.array(cv2.mean(np.ascontiguousarray(members).reshape(-1, 1, 3))[:3])
    frame = _frame(colour)
    coords = members @ frame.T.astype(np.float32)
    # the chroma coordinates' sizes (the band is symmetric); the brightness, along the mean
    # colour (whose components are >= 0, as the pixels' are), is never negative and stays as is
    np.abs(coords, out=coords)
    n = len(coords)
    k_lo = int((100 - params.border_percentile) / 100 * (n - 1))
    k_hi = int(params.border_percentile / 100 * (n - 1))
    part = np.partition(coords, [k_lo, k_hi], axis=0)
    low_a, high_a = float(part[k_lo, 0]), float(part[k_hi, 0])
    high_c = (float(part[k_hi, 1]), float(part[k_hi, 2]))
    bright = float(frame[0] @ colour)
    margin, tol = params.border_margin, params.chroma_tolerance
    lo_a = min(params.shadow_ratio * bright, bright - margin * (bright - low_a), bright - tol)
    hi_a = max(params.highlight_ratio * bright, bright + margin * (high_a - bright), bright + tol)
    # a cluster spread wide in chromaticity is a mixture (clutter, edges), not one colour:
    # its band is capped so it cannot swallow coloured objects
    half = [min(3 * tol, max(tol, margin * c)) for c in high_c]
    tex_lo = min(bright - margin * (bright - low_a), bright - tol)
    tex_hi = max(bright + margin * (high_a - bright), bright + tol)
    return BackgroundModel(colour=colour, frame=frame, low=np.array([lo_a, -half[0], -half[1]]),
                           high=np.array([hi_a, half[0], half[1]]), share=share,
                           texture_low=tex_lo, texture_high=tex_hi, spread=high_a - low_a)


def background_models(rgb: np.ndarray, params: Params) -> List[BackgroundModel]:
    """Estimate the background colours from the image border (improved mode).

    Improvement over the paper's dark-pixel rule: instead of guessing from a global count whether
    the background is dark (and then not painting grayscale objects, the paper's weak Desk case),
    the border -- which the target, chosen near the centre, rarely touches -- says what the
    background looks like. One colour is fitted first; when its chromatic band comes out wider
    than twice ``chroma_tolerance`` (tiles, a desk mat next to a desk, clutter) up to
    ``bg_clusters`` colours are fitted instead and clusters under ``bg_min_cluster_fraction`` of
    the border are ignored. Each colour gets a band: brightness from ``shadow_ratio`` to
    ``highlight_ratio`` of its own (shadows and highlights keep the chromaticity), chromatic
    deviation up to ``chroma_tolerance``, both widened to hold ``border_percentile`` of the
    border's own pixels (times ``border_margin``).

    Args:
        rgb: HxWx3 uint8 (the working-scale image).
        params: the improved-mode parameters.

    Returns:
        One :class:`BackgroundModel` per retained cluster (at least one).
    """
    samples = border_samples(rgb, params.border_fraction)
    single = _fit_model(samples, 1.0, params)
    # one colour is enough when the border's chromaticity is uniform and its brightness stays
    # within the shadow band and a little above (wood grain); a dark mat next to a light desk
    # stretches the band down and needs its own colour
    bright = float(single.frame[0] @ single.colour)
    tight = (max(float(single.high[1]), float(single.high[2])) <= 2 * params.chroma_tolerance
             and single.low[0] >= min(params.shadow_ratio * bright,
                                      bright - params.chroma_tolerance) - 1e-6
             and single.high[0] <= max(1.35 * bright, bright + 2 * params.chroma_tolerance))
    if tight or params.bg_clusters == 1:
        return [single]
    centres, labels = _kmeans(samples, params.bg_clusters)
    counts = np.bincount(labels, minlength=len(centres))
    models = []
    for j in np.argsort(-counts):
        share = counts[j] / len(samples)
        if models and share < params.bg_min_cluster_fraction:
            break
        models.append(_fit_model(samples[labels == j], share, params))
    return models
