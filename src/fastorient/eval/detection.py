"""Detection and orientation categories, decided from the simulator's true masks, not by eye.

The paper classed each segmentation output by visual inspection as *complete* ("corresponds
exactly to the real shape"), *partial* because of *shadows* ("some parts are added"),
*illumination* ("some parts are missing") or *gray parts* ("all the parts are detected except
for the grayscale parts"), or *none*. Here the same classes come from pixel counts, per frame:

- ``A`` the detected target's mask, ``T`` the object's true mask (segmentation buffer), ``S``
  the table pixels in the object's cast shadow, ``G`` the object's pixels on grayscale parts;
- a boundary tolerance of :data:`TOLERANCE_PX` pixels: *extra* pixels are those of ``A`` farther
  than it from ``T``, *missing* ones those of ``T`` farther than it from ``A``;
- extra pixels within the tolerance of ``S`` are *shadow* pixels, the other extra ones
  *background*; missing pixels in ``G`` are *gray-part* pixels, the other missing ones
  *illumination* (highlights and dark sides of coloured parts);
- **none**: no target; **incorrect**: the target is not the object -- fewer than
  :data:`MIN_PRECISION` of its pixels (leaving out cast-shadow pixels) are the object's;
- **complete**: each of the four counts is at most :data:`PARTIAL_FRACTION` of the object's
  area (or fewer than :data:`MIN_PIXELS` pixels);
- otherwise **partial**, its cause the largest of the four: ``shadows``, ``illumination``,
  ``gray_parts`` or ``background`` (extra pixels of the surface or clutter, which the paper's
  classes do not have).

A trial's detection category is *none* when no frame found a target, else the most frequent
one over the frames that found one (a tie goes to the worse, in :data:`SEVERITY` order): what
the 15-frame estimate was made of. Round objects count like all others.

Orientation (the paper's classes): *aligned* within :data:`ALIGNED_DEG` of the true long axis,
*affected* under :data:`AFFECTED_DEG`, *incorrect* beyond it or when the target is not the
object (whatever its angle), *none* when nothing was found; an object whose true outline in view
is round (elongation under :data:`ROUND_ELONGATION`) has no long axis: *round*.
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass
from typing import Optional, Sequence

import cv2
import numpy as np

from fastorient.vision.axial import wrap_axial

DETECTION_CATEGORIES = ("complete", "shadows", "illumination", "gray_parts", "background",
                        "incorrect", "none")
PARTIAL_CAUSES = ("shadows", "illumination", "gray_parts", "background")
#: Worse first: breaks ties between equally frequent frame categories.
SEVERITY = ("none", "incorrect", "gray_parts", "illumination", "shadows", "background", "complete")
ORIENTATION_CATEGORIES = ("aligned", "affected", "incorrect", "none", "round")

TOLERANCE_PX = 3
PARTIAL_FRACTION = 0.05
MIN_PIXELS = 30
MIN_PRECISION = 0.5
ALIGNED_DEG = 5.0
AFFECTED_DEG = 20.0
ROUND_ELONGATION = 1.3


@dataclass(frozen=True)
class FrameScore:
    """One frame's detection against the truth (fractions are of the object's area)."""

    category: str
    object_px: int
    detected_px: int
    iou: float
    precision: float
    recall: float
    extra_shadow: float
    extra_background: float
    missing_gray: float
    missing_light: float

    def to_dict(self) -> dict:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def _dilate(mask: np.ndarray, radius: int) -> np.ndarray:
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * radius + 1, 2 * radius + 1))
    return cv2.dilate(mask.astype(np.uint8), k).astype(bool)


def _roi(*masks) -> tuple[slice, slice]:
    rows = np.zeros(masks[0].shape[0], bool)
    cols = np.zeros(masks[0].shape[1], bool)
    for m in masks:
        if m is not None:
            rows |= m.any(axis=1)
            cols |= m.any(axis=0)
    if not rows.any():
        return slice(0, 0), slice(0, 0)
    pad = 2 * TOLERANCE_PX + 2
    r = np.nonzero(rows)[0]
    c = np.nonzero(cols)[0]
    return (slice(max(r[0] - pad, 0), r[-1] + pad + 1), slice(max(c[0] - pad, 0), c[-1] + pad + 1))


def missing_pixels(true: np.ndarray, detected: Optional[np.ndarray]) -> np.ndarray:
    """Object pixels farther than the tolerance from the detection (all of them if none)."""
    if detected is None or not detected.any():
        return true.copy()
    out = np.zeros_like(true)
    ys, xs = _roi(true, detected)
    out[ys, xs] = true[ys, xs] & ~_dilate(detected[ys, xs], TOLERANCE_PX)
    return out


def score_frame(true: np.ndarray, detected: Optional[np.ndarray], shadow: np.ndarray,
                gray_missing: np.ndarray) -> FrameScore:
    """Classify one frame (see the module docstring).

    Args:
        true: HxW bool, the object's pixels.
        detected: HxW bool, the target FastOrient chose (None or empty: nothing found).
        shadow: HxW bool, the table pixels in the object's cast shadow.
        gray_missing: HxW bool, the missing pixels (:func:`missing_pixels`) on grayscale parts.
    """
    n_true = int(true.sum())
    if detected is None or not detected.any():
        return FrameScore("none", n_true, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    n_det = int(detected.sum())
    ys, xs = _roi(true, detected, shadow)
    t, a, s = true[ys, xs], detected[ys, xs], shadow[ys, xs]
    inter = int((t & a).sum())
    union = n_true + n_det - inter
    shadow_band = _dilate(s, TOLERANCE_PX) & ~t
    extra = a & ~_dilate(t, TOLERANCE_PX)
    n_es = int((extra & shadow_band).sum())
    n_eb = int((extra & ~shadow_band).sum())
    missing = t & ~_dilate(a, TOLERANCE_PX)
    n_mg = int((missing & gray_missing[ys, xs]).sum())
    n_ml = int(missing.sum()) - n_mg
    not_shadow = n_det - int((a & shadow_band).sum())
    precision = inter / not_shadow if not_shadow > 0 else 0.0
    area = max(n_true, 1)
    fr = {"shadows": n_es / area, "background": n_eb / area, "gray_parts": n_mg / area,
          "illumination": n_ml / area}
    counts = {"shadows": n_es, "background": n_eb, "gray_parts": n_mg, "illumination": n_ml}
    if n_true == 0 or precision < MIN_PRECISION:
        category = "incorrect"
    else:
        over = [c for c in PARTIAL_CAUSES if fr[c] > PARTIAL_FRACTION and counts[c] >= MIN_PIXELS]
        category = max(over, key=lambda c: fr[c]) if over else "complete"
    return FrameScore(category, n_true, n_det, inter / union if union else 0.0, precision,
                      inter / area, fr["shadows"], fr["background"], fr["gray_parts"],
                      fr["illumination"])


def trial_category(categories: Sequence[str]) -> str:
    """The most frequent frame category; ties go to the worse (:data:`SEVERITY`)."""
    if not categories:
        return "none"
    counts = Counter(categories)
    best = max(counts.values())
    return next(c for c in SEVERITY if counts.get(c, 0) == best)


def mask_axis(mask: np.ndarray) -> tuple[float, float]:
    """(long-axis angle in rad, regionprops convention; elongation major/minor) of a mask."""
    m = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    if m["m00"] < 1:
        return float("nan"), float("nan")
    mu20, mu02, mu11 = m["mu20"] / m["m00"], m["mu02"] / m["m00"], m["mu11"] / m["m00"]
    common = math.sqrt(max((mu20 - mu02) ** 2 + 4 * mu11 ** 2, 0.0))
    major, minor = (mu20 + mu02 + common) / 2, (mu20 + mu02 - common) / 2
    elongation = math.sqrt(major / minor) if minor > 1e-12 else float("inf")
    return wrap_axial(-0.5 * math.atan2(2 * mu11, mu20 - mu02)), elongation


def orientation_category(error_deg: Optional[float], found: bool, wrong_target: bool,
                         round_in_view: bool) -> str:
    """The paper's orientation class of a trial (see the module docstring)."""
    if not found:
        return "none"
    if wrong_target:
        return "incorrect"
    if round_in_view:
        return "round"
    if error_deg is None or not math.isfinite(error_deg):
        return "none"
    if error_deg <= ALIGNED_DEG:
        return "aligned"
    if error_deg < AFFECTED_DEG:
        return "affected"
    return "incorrect"


__all__ = ["DETECTION_CATEGORIES", "PARTIAL_CAUSES", "SEVERITY", "ORIENTATION_CATEGORIES",
           "FrameScore", "score_frame", "missing_pixels", "trial_category", "mask_axis",
           "orientation_category", "TOLERANCE_PX", "PARTIAL_FRACTION", "MIN_PIXELS",
           "MIN_PRECISION", "ALIGNED_DEG", "AFFECTED_DEG", "ROUND_ELONGATION"]
