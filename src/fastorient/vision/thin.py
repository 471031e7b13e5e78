"""Touching objects of different thickness: a thin tool at the centre against a box or a bottle.

Neither the colour split (:mod:`fastorient.vision.parts`) nor the outline cut
(:mod:`fastorient.vision.cut`) tells a gray toothbrush from the white box it lies against, or a
knife from the ball at its tip, when the outline does not pinch in on both sides of the contact.
Their thickness does: when the region is much thicker somewhere else (:data:`THICKNESS_RATIO`
times) than where it is nearest the image centre, an opening by a disc wider than the thin part
keeps only the thick objects, and what it takes away, nearest the centre, is the thin one. It
is the target when

- the point nearest the centre is not on what the opening keeps (the edge of a thick object
  is thin too, near its outline);
- it is long and thin (:data:`MIN_ELONGATION`): a tool, not the corner of a box that the
  opening rounded off;
- it does not line up with a thick part, or with all of them taken as one (``line_up`` from
  :mod:`fastorient.vision.parts`): a spoon's handle and bowl, a screwdriver's shaft and handle,
  or the blades and the two rings of scissors are one object;
- and it does not lie along the thick part's side (:data:`MAX_CONTACT`): a box's side face,
  seen beside its top, is thin too.

A region is only put to this rule when it is concave and neither of the others parted it
(:func:`fastorient.vision.parts.split_touching`).
"""
from __future__ import annotations

from typing import Callable, Tuple

import cv2
import numpy as np

from fastorient.vision import steps

#: The region is somewhere this many times thicker than at the point nearest the centre.
THICKNESS_RATIO = 2.5
#: The opening's disc has this many times the thin part's half-width as its radius (plus one).
OPEN_RADIUS = 1.5
#: The thin part is at least this elongated (major / minor axis).
MIN_ELONGATION = 2.5
#: At most this share of the thin part's outline lies against the thick part (within the
#: opening's radius and CONTACT_GAP pixels, as the opening also rounds the thick part off where
#: it is pinched): a tool touches a box at its end or at a point, a box's side face all along.
MAX_CONTACT = 0.4
CONTACT_GAP = 2
#: The thin part's thickness is read this far (pixels) around the point nearest the centre.
_AROUND = 2
_SQUARE = np.ones((3, 3), np.uint8)


def _disc(radius: float) -> np.ndarray:
    d = 2 * int(round(radius)) + 1
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (d, d))


def thin_part(target: steps.Region, min_area: float, image_size: Tuple[int, int],
              line_up: Callable[[steps.Region, steps.Region], bool]) -> steps.Region:
    """``target``, or the thin object nearest the image centre when it touches a much thicker
    one (module docstring).

    Args:
        target: a region with contour (:func:`fastorient.vision.steps.contour_regions`).
        min_area: the smallest object, pixels.
        image_size: ``(width, height)`` of the image the region is in.
        line_up: ``f(a, b) -> bool``, whether two parts lie along one axis (one object).
    """
    x, y, w, h = target.bbox
    inside = steps.contour_roi(target)
    padded = cv2.copyMakeBorder(inside, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    depth = cv2.distanceTransform(padded, cv2.DIST_L2, 3)[1:-1, 1:-1]
    ys, xs = np.nonzero(inside)
    if len(xs) == 0:
        return target
    cx, cy = (image_size[0] - 1) / 2.0 - x, (image_size[1] - 1) / 2.0 - y
    k = int(np.argmin((xs - cx) ** 2 + (ys - cy) ** 2))
    px, py = int(xs[k]), int(ys[k])
    near = float(depth[max(0, py - _AROUND):py + _AROUND + 1, max(0, px - _AROUND):px + _AROUND + 1].max())
    if float(depth.max()) < THICKNESS_RATIO * near:
        return target
    radius = OPEN_RADIUS * near + 1.0
    thick = cv2.bitwise_and(cv2.dilate(cv2.compare(depth, radius, cv2.CMP_GE), _disc(radius)), inside)
    if cv2.dilate(thick, _SQUARE)[py, px]:
        return target  # the point is on the thick object's edge: it is not thin there
    rest = cv2.bitwise_and(inside, cv2.bitwise_not(thick))
    rest = cv2.morphologyEx(rest, cv2.MORPH_OPEN, _SQUARE)
    parts = steps.contour_regions(rest, min_area)
    thick_parts = steps.contour_regions(thick, min_area)
    if not parts or not thick_parts:
        return target
    part = _nearest(parts, px, py)
    if part.elongation < MIN_ELONGATION:
        return target
    if any(line_up(part, t) for t in thick_parts + [_whole(thick)]):
        return target  # a handle, a bowl, or a pair of rings (scissors, forceps)
    if _contact(part, thick, int(radius) + CONTACT_GAP) > MAX_CONTACT:
        return target  # along the thick part's side: a box's side face, not a tool against it
    return steps.shifted(part, x, y)


def _contact(part: steps.Region, thick: np.ndarray, gap: int) -> float:
    """The share of ``part``'s outline within ``gap`` pixels of ``thick`` (both in one box)."""
    drawn = np.zeros_like(thick)
    cv2.drawContours(drawn, [part.contour], -1, 255, 1)
    n = cv2.countNonZero(drawn)
    near = cv2.dilate(thick, np.ones((2 * gap + 1, 2 * gap + 1), np.uint8))
    return cv2.countNonZero(cv2.bitwise_and(drawn, near)) / n if n else 1.0


def _whole(mask: np.ndarray) -> steps.Region:
    """All of ``mask`` as one region (its shape from its moments): two rings as one."""
    m = cv2.moments(mask, binaryImage=True)
    orientation, major, minor = steps.shape_from_moments(m)
    return steps.Region(label=0, area=int(m["m00"]), centroid=(m["m10"] / m["m00"], m["m01"] / m["m00"]),
                        bbox=tuple(int(v) for v in cv2.boundingRect(mask)), orientation=orientation,
                        major_axis=major, minor_axis=minor)


def _nearest(parts, px: int, py: int) -> steps.Region:
    """The part holding the point (px, py), else the one whose outline is nearest it."""
    return max(parts, key=lambda r: cv2.pointPolygonTest(r.contour, (float(px), float(py)), True))


__all__ = ["thin_part", "THICKNESS_RATIO", "OPEN_RADIUS", "MIN_ELONGATION", "MAX_CONTACT"]
