"""The steps of FastOrient's Algorithm 1, one small function each.

Each function cites the rule of the paper it implements (Ruiz Maymo, Shafti, Faisal, "FastOrient:
Lightweight Computer Vision for Wrist Control in Assistive Robotic Grasping", Methodology).
Masks are ``uint8`` images with 0 for background and 255 for foreground (OpenCV's convention);
everything is done with OpenCV calls and vectorised numpy, never with per-pixel Python loops.

The improved mode's segmentation (:func:`background_models`, :func:`foreground_mask`) replaces
the painting and the Otsu thresholds; the post-processing and the feature extraction (the
regions and their features, in :mod:`fastorient.vision.region`) are shared.
"""
from __future__ import annotations

import math
from functools import lru_cache
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np

from fastorient.vision.axial import wrap_axial
from fastorient.vision.kernels import ellipse
from fastorient.vision.params import Params


# --------------------------------------------------------------------------- paper: painting
def dark_pixel_count(rgb: np.ndarray, params: Params) -> int:
    """Count the black and dark-gray pixels of the paper's dark-background rule.

    Paper: "The algorithm counts the number of black (RGB code: [0, 0, 0]) or dark gray (RGB code
    range considered: [95-125, 95-125, 95-125]) pixels of the acquired RGB image."

    Args:
        rgb: HxWx3 uint8.
        params: the ranges ``black_range`` and ``dark_gray_range``.

    Returns:
        The number of pixels whose three channels all lie in one of the two ranges.
    """
    lo, hi = params.black_range
    black = cv2.inRange(rgb, (lo, lo, lo), (hi, hi, hi))
    lo, hi = params.dark_gray_range
    dark = cv2.inRange(rgb, (lo, lo, lo), (hi, hi, hi))
    return int(cv2.countNonZero(cv2.bitwise_or(black, dark)))


def paint_grayscale_green(rgb: np.ndarray, params: Params) -> Tuple[np.ndarray, bool]:
    """Paint grayscale pixels green so that grayscale objects survive the S/V thresholds.

    Paper: "if more than 100,000 pixels are considered dark (... 307,200 pixels, i.e. 32.5%), the
    algorithm does not change their color. However, it will look for white pixels and change
    their color to green ... if the number of dark pixels is below the threshold, the algorithm
    paints different ranges of grayscale pixels: black, gray and white, in green color ...
    [77, 153, 77]." The count threshold is ``dark_count_fraction`` of the frame.

    Args:
        rgb: HxWx3 uint8 (not modified).
        params: the ranges, ``dark_count_fraction`` and ``paint_colour``.

    Returns:
        ``(painted, dark_scene)``: a new image, and whether the dark-pixel rule held (only white
        was painted).
    """
    limit = params.pixels(params.dark_count_fraction, rgb.shape[0] * rgb.shape[1])
    dark_scene = dark_pixel_count(rgb, params) > limit
    ranges = [params.white_range]
    if not dark_scene:
        ranges += [params.paint_black_range, params.paint_gray_range]
    paint = None
    for lo, hi in ranges:
        m = cv2.inRange(rgb, (lo, lo, lo), (hi, hi, hi))
        paint = m if paint is None else cv2.bitwise_or(paint, m)
    painted = rgb.copy()
    cv2.copyTo(_plain(rgb.shape, tuple(params.paint_colour)), paint, painted)
    return painted, dark_scene


@lru_cache(maxsize=4)
def _plain(shape: tuple, colour: tuple) -> np.ndarray:
    """An image of one colour (read-only; what the paint is copied from under its mask)."""
    img = np.empty(shape, np.uint8)
    img[:] = np.asarray(colour, np.uint8)
    img.flags.writeable = False
    return img


# --------------------------------------------------------------------------- paper: HSV + Otsu
def to_hsv(rgb: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Project into HSV and return the Saturation and Value channels (Hue is not used).

    Paper: "the HSV space is chosen ... Better results were observed if only the Saturation and
    the Value channels were thresholded and Hue information was not considered".

    Args:
        rgb: HxWx3 uint8 RGB.

    Returns:
        ``(s, v)``, two contiguous HxW uint8 channels (OpenCV scales S and V to 0..255).
    """
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    return cv2.extractChannel(hsv, 1), cv2.extractChannel(hsv, 2)


def otsu_mask(channel: np.ndarray, polarity: str = "minority") -> Tuple[np.ndarray, float]:
    """Binarise one channel with Otsu's threshold.

    Paper: "Otsu's method is applied to find the optimal threshold for each image." The paper does
    not say which side of the threshold is the object; ``"minority"`` (default, used in paper
    mode) takes the side with fewer pixels, since the object is the smaller class of the frame;
    ``"above"`` takes pixels above the threshold (MATLAB ``im2bw`` semantics).

    Args:
        channel: HxW uint8.
        polarity: ``"minority"`` or ``"above"``.

    Returns:
        ``(mask, threshold)``: the uint8 0/255 mask and Otsu's threshold (pixels ``> threshold``
        form the upper class, as in ``skimage.filters.threshold_otsu``).
    """
    if polarity not in ("minority", "above"):
        raise ValueError(f"polarity must be 'minority' or 'above', got {polarity!r}")
    threshold, mask = cv2.threshold(channel, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    if polarity == "minority" and 2 * cv2.countNonZero(mask) > mask.size:
        mask = cv2.bitwise_not(mask)
    return mask, float(threshold)


def combine(s_mask: np.ndarray, v_mask: np.ndarray) -> np.ndarray:
    """Intersect the Saturation and Value masks.

    Paper: "the information of both channels is combined using an intersection (logical and
    operation)."
    """
    return cv2.bitwise_and(s_mask, v_mask)


# --------------------------------------------------------------------------- improved: segmentation
# (its own modules; re-exported here for the callers of the steps)
from fastorient.vision.background import (BackgroundModel, background_models,  # noqa: E402,F401
                                          border_samples)
from fastorient.vision.foreground import foreground_mask  # noqa: E402,F401


# --------------------------------------------------------------------------- post-processing
def remove_small_areas(mask: np.ndarray, min_area: int) -> np.ndarray:
    """Remove 8-connected regions with fewer than ``min_area`` pixels.

    Paper: "Areas smaller than a threshold of 1500 pixels (value found empirically) are removed"
    (MATLAB ``bwareaopen``, 8-connectivity); the threshold scales with the frame
    (``Params.min_area_fraction``).

    Args:
        mask: uint8 0/255.
        min_area: smallest area kept, pixels.

    Returns:
        A new uint8 0/255 mask.
    """
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    keep = np.where(stats[:, cv2.CC_STAT_AREA] >= min_area, 255, 0).astype(np.uint8)
    keep[0] = 0
    if keep[1:].all():                      # nothing to remove (the usual case)
        return cv2.compare(mask, 0, cv2.CMP_GT)
    if n <= 256:                            # a byte per label: one table lookup
        return cv2.LUT(labels.astype(np.uint8), np.pad(keep, (0, 256 - n)))
    return np.take(keep, labels)


def fill_holes(mask: np.ndarray) -> np.ndarray:
    """Fill the holes of the foreground: background not 4-connected to the image border.

    Paper: "Holes in the detected parts are filled using the imfill MATLAB function" (``imfill(BW,
    'holes')``, 4-connected background). Done with one ``cv2.floodFill`` of the outside from a
    1-pixel zero frame.

    Args:
        mask: uint8 0/255.

    Returns:
        A new uint8 0/255 mask.
    """
    padded = cv2.copyMakeBorder(mask, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    cv2.floodFill(padded, None, (0, 0), 128, flags=4)
    return cv2.compare(padded[1:-1, 1:-1], 128, cv2.CMP_NE)


def open_close(mask: np.ndarray, open_kernel: int, close_kernel: int) -> np.ndarray:
    """Opening then closing with elliptical kernels, to remove noise and smooth shapes.

    Paper: "A combination of opening and closing functions are also applied to remove noise and
    make shapes smoother using the imopen and imclose MATLAB functions." A kernel of 0 skips
    that operation.
    """
    out = mask
    if open_kernel:
        out = cv2.morphologyEx(out, cv2.MORPH_OPEN, ellipse(open_kernel))
    if close_kernel:
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, ellipse(close_kernel))
    return out


# --------------------------------------------------------------------------- features
# (their own module; re-exported here for the callers of the steps)
from fastorient.vision.region import (Region, centre_rank, centroid_distance,  # noqa: E402,F401
                                      contour_regions, contour_roi, covers_centre, cut_by_border,
                                      region_shape, regions, shape_from_moments, shifted)


def select_target(candidates: Sequence[Region], image_size: Tuple[int, int]) -> Optional[Region]:
    """The region whose centroid is closest to the image centre.

    Paper: "the same procedure as [Dosen 2010] is used, selecting the object located closest to
    the center of the image."

    Args:
        candidates: regions.
        image_size: ``(width, height)`` of the image they come from.

    Returns:
        The nearest region, or ``None`` if there is none.
    """
    if not candidates:
        return None
    cx, cy = (image_size[0] - 1) / 2.0, (image_size[1] - 1) / 2.0
    d = [(r.centroid[0] - cx) ** 2 + (r.centroid[1] - cy) ** 2 for r in candidates]
    return candidates[int(np.argmin(d))]


def gripper_angle(object_angle: float) -> float:
    """The gripper axis: perpendicular to the object's long axis, in (-pi/2, pi/2].

    Paper: "the perpendicular orientation is calculated for the end-effector orientation in order
    to place the gripper along the long axis of the object" (the fingers close across the long
    axis).
    """
    return wrap_axial(object_angle + math.pi / 2.0)


def is_round(elongation: float, threshold: float) -> bool:
    """An object is round when its major/minor axis ratio is below ``threshold``.

    Paper (Background): "grasping orientation is not important for spherical or rounded objects,
    as all their axes are equal"; the Repeatability results show round objects with the largest
    spread. The second-moment ellipse of a disc or a square is a circle (elongation 1), whose
    orientation is noise.
    """
    return bool(elongation < threshold)
