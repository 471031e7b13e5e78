"""The steps of FastOrient's Algorithm 1, one small function each.

Each function cites the rule of the paper it implements (Ruiz Maymo, Shafti, Faisal, "FastOrient:
Lightweight Computer Vision for Wrist Control in Assistive Robotic Grasping", Methodology).
Masks are ``uint8`` images with 0 for background and 255 for foreground (OpenCV's convention);
everything is done with OpenCV calls and vectorised numpy, never with per-pixel Python loops.

The improved mode's segmentation (:func:`background_models`, :func:`foreground_mask`) replaces
the painting and the Otsu thresholds; the post-processing and the feature extraction are shared.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import List, Optional, Sequence, Tuple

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
@dataclass
class Region:
    """One connected region and its regionprops-like features (pixels, image coordinates).

    ``orientation`` is MATLAB's regionprops Orientation in radians: the angle of the long axis
    of the ellipse with the same second moments, from the image +x axis, counter-clockwise as
    seen on screen (image y points down), in (-pi/2, pi/2]. The shape fields are ``None`` until
    :func:`region_shape` has been applied.
    """

    label: int
    area: int
    centroid: Tuple[float, float]
    bbox: Tuple[int, int, int, int]
    orientation: Optional[float] = None
    major_axis: Optional[float] = None
    minor_axis: Optional[float] = None
    contour: Optional[np.ndarray] = None

    @property
    def elongation(self) -> float:
        """Major/minor axis ratio (inf for a one-pixel-thin region)."""
        if self.major_axis is None:
            raise ValueError("shape not computed; call region_shape first")
        return self.major_axis / self.minor_axis if self.minor_axis > 0 else math.inf


def shape_from_moments(moments: dict) -> Tuple[float, float, float]:
    """Orientation, major and minor axis lengths from image moments (``cv2.moments``).

    Paper: "regionprops returns ... the angle of the long axis of an ellipse that has the same
    second moment of inertia as the object region, with respect to the horizon". With image y
    down, MATLAB's Orientation is ``-0.5 * atan2(2 mu11, mu20 - mu02)``; the axis lengths are
    ``4 sqrt(eigenvalue)`` of the normalised central second moments (as scikit-image's).

    Returns:
        ``(orientation, major, minor)``; orientation in (-pi/2, pi/2].
    """
    m00 = moments["m00"]
    if m00 <= 0:
        raise ValueError("empty region: m00 = 0")
    a, b, c = moments["mu20"] / m00, moments["mu11"] / m00, moments["mu02"] / m00
    orientation = wrap_axial(-0.5 * math.atan2(2.0 * b, a - c))
    root = math.sqrt(((a - c) / 2.0) ** 2 + b * b)
    l1 = (a + c) / 2.0 + root
    l2 = max((a + c) / 2.0 - root, 0.0)
    return orientation, 4.0 * math.sqrt(l1), 4.0 * math.sqrt(l2)


def region_shape(labels: np.ndarray, region: Region) -> Region:
    """Fill in ``region``'s orientation and axis lengths from the moments of its pixels.

    Only the region's bounding box is read, so the cost is that of the object, not the frame.
    """
    x, y, w, h = region.bbox
    roi = cv2.compare(labels[y:y + h, x:x + w], region.label, cv2.CMP_EQ)
    region.orientation, region.major_axis, region.minor_axis = shape_from_moments(
        cv2.moments(roi, binaryImage=True))
    return region


def regions(mask: np.ndarray, min_area: int = 0, max_area: Optional[int] = None,
            with_shape: bool = True) -> Tuple[np.ndarray, List[Region]]:
    """Connected regions (8-connected) with centroid, bounding box and (optionally) shape.

    Paper: "The different properties from the objects detected in the image have been measured
    using the regionprops MATLAB function ... The centroid ... The bounding box ... The
    orientation". The detector passes ``with_shape=False`` and computes the shape of the chosen
    target only.

    Args:
        mask: uint8 0/255.
        min_area, max_area: keep regions with ``min_area <= area <= max_area`` pixels.
        with_shape: also compute orientation and axis lengths for every region.

    Returns:
        ``(labels, regions)``: the int32 label image and the kept regions.
    """
    n, labels, stats, centroids = cv2.connectedComponentsWithStatsWithAlgorithm(
        mask, 8, cv2.CV_32S, cv2.CCL_GRANA)
    areas = stats[1:, cv2.CC_STAT_AREA]
    ok = areas >= min_area
    if max_area is not None:
        ok &= areas <= max_area
    found = []
    for i in np.flatnonzero(ok) + 1:
        x, y, w, h, area = (int(v) for v in stats[i])
        region = Region(label=int(i), area=area, centroid=(float(centroids[i, 0]),
                                                           float(centroids[i, 1])),
                        bbox=(x, y, w, h))
        if with_shape:
            region_shape(labels, region)
        found.append(region)
    return labels, found


def contour_regions(mask: np.ndarray, min_area: float = 0, max_area: Optional[float] = None
                    ) -> List[Region]:
    """Regions as outer contours, holes filled, with their shape (improved mode's feature step).

    Equivalent to ``fill_holes`` followed by :func:`regions`, computed from the outer contours
    (``cv2.findContours(RETR_EXTERNAL)``) and their Green's-theorem moments, which is cheaper than
    labelling the whole frame and filling holes in it. The areas are polygon areas through the
    boundary pixel centres (slightly less than the pixel counts); the orientation is the same
    second-moment definition as :func:`shape_from_moments`.

    Args:
        mask: uint8 0/255.
        min_area, max_area: keep regions with ``min_area <= area <= max_area``.

    Returns:
        The kept regions; ``label`` is the contour index and ``contour`` the (N, 1, 2) points.
    """
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    found = []
    for i, contour in enumerate(contours):
        m = cv2.moments(contour)
        area = m["m00"]
        if area <= 0 or (max_area is not None and area > max_area):
            continue
        # the polygon through the boundary pixels' centres is about half a perimeter smaller
        # than the region's pixel count, which is what min_area counts
        if area < min_area and area + 0.5 * cv2.arcLength(contour, True) + 1.0 < min_area:
            continue
        orientation, major, minor = shape_from_moments(m)
        found.append(Region(label=i, area=int(round(area)),
                            centroid=(m["m10"] / area, m["m01"] / area),
                            bbox=tuple(int(v) for v in cv2.boundingRect(contour)),
                            orientation=orientation, major_axis=major, minor_axis=minor,
                            contour=contour))
    return found


def shifted(region: Region, dx: int, dy: int) -> Region:
    """``region`` (with contour) moved by ``(dx, dy)`` pixels, in place: a part found in a crop
    put back in the frame."""
    region.contour = region.contour + np.array([dx, dy], dtype=region.contour.dtype)
    region.centroid = (region.centroid[0] + dx, region.centroid[1] + dy)
    bx, by, bw, bh = region.bbox
    region.bbox = (bx + dx, by + dy, bw, bh)
    return region


def contour_roi(region: Region) -> np.ndarray:
    """The filled contour of ``region`` over its bounding box (uint8 0/255)."""
    x, y, w, h = region.bbox
    roi = np.zeros((h, w), np.uint8)
    cv2.drawContours(roi, [region.contour - np.array([x, y], dtype=region.contour.dtype)], -1, 255,
                     thickness=cv2.FILLED)
    return roi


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


def centroid_distance(region: Region, image_size: Tuple[int, int]) -> float:
    """The squared distance of ``region``'s centroid from the centre of an image of
    ``image_size`` ``(width, height)``: which of the parts of touching objects is the target."""
    cx, cy = (image_size[0] - 1) / 2.0, (image_size[1] - 1) / 2.0
    return (region.centroid[0] - cx) ** 2 + (region.centroid[1] - cy) ** 2


def centre_rank(region: Region, image_size: Tuple[int, int]) -> Tuple[int, float]:
    """Improved mode's sort key for "nearest the image centre": a region that covers the centre
    comes first (0, else 1), then the squared distance of its centroid from the centre.

    The object that the camera is pointed at covers the centre. A large object or a crescent
    that does has its centroid farther away than a small blob beside it; paper mode keeps the
    centroid alone (:func:`select_target`), and so do the parts of touching objects
    (:mod:`fastorient.vision.parts`: the one whose centroid is nearest).
    """
    first = 0 if covers_centre(region, image_size) else 1
    return (first, centroid_distance(region, image_size))


def covers_centre(region: Region, image_size: Tuple[int, int]) -> bool:
    """Whether ``region``'s contour holds the image centre (a region without one never does)."""
    cx, cy = (image_size[0] - 1) / 2.0, (image_size[1] - 1) / 2.0
    x, y, w, h = region.bbox
    return (region.contour is not None and x <= cx <= x + w and y <= cy <= y + h
            and cv2.pointPolygonTest(region.contour, (cx, cy), False) >= 0)


def cut_by_border(region: Region, image_size: Tuple[int, int]) -> bool:
    """Whether ``region``'s bounding box reaches an edge of the image."""
    x, y, w, h = region.bbox
    return x <= 0 or y <= 0 or x + w >= image_size[0] or y + h >= image_size[1]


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
