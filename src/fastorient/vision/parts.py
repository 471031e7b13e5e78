"""Touching objects: the target region split when it is two objects of different colours.

The colour mask joins objects that touch (a pen against a mug, two tools side by side) into one
region, whose axis is neither object's. A region is split when its pixels fall into two clearly
different chromaticities (brightness left out, so that shading and highlights never split an
object) and the two parts do not line up: the parts of one two-coloured object (a screwdriver's
handle and shaft, scissors' rings and blades, a knife's handle and blade) lie along one axis,
two touching objects do not. A colour in several pieces (scissors' two rings, neither on the
blades' axis) lines up when all of it lies past the other colour's end. A part enclosed by the
other (a label, a logo) is never split off.
The part nearest the image centre is then the target. Touching objects of one colour are cut
by their outline instead (:mod:`fastorient.vision.cut`), and a thin tool at the centre that
neither parts from a thicker object is opened off it (:mod:`fastorient.vision.thin`).
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple, Union

import cv2
import numpy as np

from fastorient.vision import steps
from fastorient.vision.axial import axial_difference
from fastorient.vision.background import column_median
from fastorient.vision.cut import cut_touching
from fastorient.vision.kernels import ellipse
from fastorient.vision.thin import MIN_SOLIDITY_TO_SPLIT, in_line, thin_part, whole_region

#: Two chromaticities closer than this (rg chromaticity, times 255) are one colour.
MIN_CHROMA_DISTANCE = 40.0
#: Each part holds at least this share of the region's pixels.
MIN_PART_SHARE = 0.15
#: Parts line up when the other part's centroid lies within this many of the more elongated
#: part's minor axis lengths of its long axis.
LINE_UP_MINOR = 0.75
#: Two parts elongated at least this much, whose axes and the line between their centroids
#: agree within AXIS_ANGLE (radians), lie along one axis: one object (:func:`along_one_axis`).
AXIS_ELONGATION = 2.0
AXIS_ANGLE = math.radians(10.0)
#: A part whose bounding box lies this much inside the other's is enclosed (a label).
ENCLOSED_SHARE = 0.9
#: The levels of splitting by colour (:func:`split_touching`): 2, three objects in a row.
MAX_SPLITS = 2
#: At most this many pixels are sampled for the two colours.
_SAMPLES = 150


def _chromaticity(pixels: np.ndarray) -> np.ndarray:
    """Nx3 RGB (float32) -> Nx2 (r, g) chromaticity times 255, brightness left out."""
    total = pixels.sum(axis=1, keepdims=True) + 3.0
    return 255.0 * pixels[:, :2] / total


def _two_colours(pixels: np.ndarray) -> Optional[np.ndarray]:
    """The two chromaticity centres (2x2) of ``pixels`` when they are two clear colours."""
    chroma = _chromaticity(pixels).astype(np.float32)
    start = column_median(chroma)
    far = chroma[int(np.argmax(((chroma - start) ** 2).sum(axis=1)))]
    near = chroma[int(np.argmax(((chroma - far) ** 2).sum(axis=1)))]
    labels = (((chroma - near) ** 2).sum(axis=1) > ((chroma - far) ** 2).sum(axis=1))
    labels = labels.astype(np.int32).reshape(-1, 1)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 10, 0.5)
    _, labels, centres = cv2.kmeans(chroma, 2, labels, criteria, 1, cv2.KMEANS_USE_INITIAL_LABELS)
    shares = np.bincount(labels.ravel(), minlength=2) / len(labels)
    if shares.min() < MIN_PART_SHARE:
        return None
    if float(np.linalg.norm(centres[0] - centres[1])) < MIN_CHROMA_DISTANCE:
        return None
    return centres


def _largest_part(mask: np.ndarray, min_area: float) -> Optional[steps.Region]:
    parts = steps.contour_regions(mask, min_area)
    return max(parts, key=lambda r: r.area) if parts else None


def _line_up(a: steps.Region, b: steps.Region) -> bool:
    """Whether the less elongated part's centroid lies on the long axis of the more elongated one
    (a handle beyond a shaft's end, rings beyond the blades)."""
    p, q = (a, b) if a.elongation >= b.elongation else (b, a)
    c, s = math.cos(p.orientation), -math.sin(p.orientation)   # image y points down
    dx, dy = q.centroid[0] - p.centroid[0], q.centroid[1] - p.centroid[1]
    return abs(-s * dx + c * dy) <= LINE_UP_MINOR * max(p.minor_axis, 1.0)


def along_one_axis(a: steps.Region, b: steps.Region) -> bool:
    """Whether both parts are elongated (:data:`AXIS_ELONGATION`) along one direction, and the
    line between their centroids runs along it too (:data:`AXIS_ANGLE`): a screwdriver's
    handle and its shaft, which :func:`_line_up` parts when the shaft, found in part and a few
    degrees off the handle's axis, passes the handle's centroid farther off than its own width."""
    if min(a.elongation, b.elongation) < AXIS_ELONGATION:
        return False
    dx, dy = b.centroid[0] - a.centroid[0], -(b.centroid[1] - a.centroid[1])  # image y down
    joint = math.atan2(dy, dx)
    return all(abs(axial_difference(angle, joint)) <= AXIS_ANGLE
               for angle in (a.orientation, b.orientation))


def one_axis(a: steps.Region, b: steps.Region) -> bool:
    """Whether two parts lie as one object's along one axis (:func:`_line_up` or
    :func:`along_one_axis`)."""
    return _line_up(a, b) or along_one_axis(a, b)


def _wholes_end_to_end(a: steps.Region, b: steps.Region) -> bool:
    """Whether all of one colour lies beyond an end of all of the other, on its axis (the two
    rings of scissors past the blades: neither ring alone lies on the blades' axis)."""
    return in_line(a, b, _line_up)


def _enclosed(inner: steps.Region, outer: steps.Region) -> bool:
    x, y, w, h = inner.bbox
    X, Y, W, H = outer.bbox
    ix = max(0, min(x + w, X + W) - max(x, X))
    iy = max(0, min(y + h, Y + H) - max(y, Y))
    return ix * iy >= ENCLOSED_SHARE * w * h


def split_touching(work: np.ndarray, target: steps.Region, min_area: float,
                   image_size: Tuple[int, int], open_kernel: int,
                   depth: Optional[int] = None) -> steps.Region:
    """``target``, or the part of it nearest the image centre when it is touching objects.

    Each of the two parts of a region of two colours is split in turn, down to ``depth``
    levels: three touching objects, each of its own colour, are two colours first (one of them,
    and the other two), and the nearest centroid of the first two parts may be the other two's.

    Args:
        work: HxWx3 uint8, the working-scale image the region was found in.
        target: a region from :func:`fastorient.vision.steps.contour_regions`.
        min_area: the smallest part that counts as an object, pixels.
        image_size: ``(width, height)`` of ``work``.
        open_kernel: the opening that cuts the two colours' mixed boundary pixels apart.
        depth: how many more times a part of two colours is split (None: :data:`MAX_SPLITS`).

    Returns:
        A region (with contour, in ``work``'s coordinates).
    """
    if target.area < 2 * min_area:
        return target
    # two objects that touch make a concave outline; a convex one is one object
    hull = cv2.contourArea(cv2.convexHull(target.contour))
    if hull <= 0 or target.area >= MIN_SOLIDITY_TO_SPLIT * hull:
        return target
    depth = MAX_SPLITS if depth is None else depth
    parts = _split_by_colour(work, target, min_area, open_kernel)
    if isinstance(parts, list):
        if depth > 1:
            parts = [split_touching(work, part, min_area, image_size, open_kernel, depth - 1)
                     for part in parts]
        return min(parts, key=lambda r: steps.centroid_distance(r, image_size))
    split = parts
    if split is None:  # one colour: by its outline
        split = cut_touching(target, min_area, image_size, one_axis)
    if split is target:  # a thin tool against a box
        return thin_part(target, min_area, image_size, one_axis)
    return split


def _split_by_colour(work, target, min_area, open_kernel
                     ) -> Union[None, steps.Region, List[steps.Region]]:
    """The two parts (in ``work``'s coordinates) when ``target`` is two touching objects of two
    colours; ``target`` when its two colours are one object's (they line up, or one encloses the
    other); None when it is of one colour."""
    x, y, w, h = target.bbox
    inside = np.zeros((h, w), np.uint8)
    cv2.drawContours(inside, [target.contour - np.array([x, y], dtype=target.contour.dtype)], -1,
                     255, thickness=cv2.FILLED)
    roi = work[y:y + h, x:x + w]
    # one colour, shaded (the usual case): the colours' spread is along their mean colour, as
    # shading scales a colour; MIN_CHROMA_DISTANCE / 8 of chromaticity across it is the least
    # that two colours in MIN_PART_SHARE / 1 - MIN_PART_SHARE would show
    mean, std = (v.ravel() for v in cv2.meanStdDev(roi, mask=inside))
    norm = float(np.linalg.norm(mean))
    if norm > 1.0:
        along = mean / norm
        across = std - along * float(std @ along)
        if 255.0 * float(np.linalg.norm(across)) / norm < MIN_CHROMA_DISTANCE / 8:
            return None
    # samples on a grid of about _SAMPLES points over the region
    step = max(1, int(math.sqrt(target.area / _SAMPLES)))
    pixels = roi[::step, ::step][inside[::step, ::step] > 0].astype(np.float32)
    if len(pixels) < 8:
        return None
    # one colour (the usual case): fewer than MIN_PART_SHARE of the pixels lie farther than
    # half the distance two colours would have from the median chromaticity
    chroma = _chromaticity(pixels)
    far = ((chroma - column_median(chroma)) ** 2).sum(axis=1) > (MIN_CHROMA_DISTANCE / 2) ** 2
    if np.count_nonzero(far) < MIN_PART_SHARE * len(chroma):
        return None
    centres = _two_colours(pixels)
    if centres is None:
        return None
    # the two colours' boundary in chromaticity is a line, which is a plane through black in
    # RGB: 255 (r d0 + g d1) / (r + g + b + 3) = mid . d, so one affine transform decides
    d = (centres[1] - centres[0]).astype(np.float64)
    m = float(((centres[0] + centres[1]) / 2.0) @ d) / 255.0
    plane = np.array([[d[0] - m, d[1] - m, -m, 128.0 - 3.0 * m]])
    second = cv2.compare(cv2.transform(roi, plane), 128, cv2.CMP_GT)
    kernel = ellipse(open_kernel)
    found: List[steps.Region] = []
    masks: List[np.ndarray] = []
    for colour in (cv2.bitwise_not(second), second):
        part_mask = cv2.bitwise_and(inside, colour)
        part_mask = cv2.morphologyEx(part_mask, cv2.MORPH_OPEN, kernel)
        part = _largest_part(part_mask, min_area)
        if part is None:
            return target
        found.append(part)
        masks.append(part_mask)
    a, b = found
    if (one_axis(a, b) or _enclosed(a, b) or _enclosed(b, a)
            or _wholes_end_to_end(*(whole_region(m) for m in masks))):
        return target
    return [steps.shifted(part, x, y) for part in found]
