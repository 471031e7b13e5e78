"""Touching objects of different thickness: a thin tool at the centre against a box or a bottle.

Neither the colour split (:mod:`fastorient.vision.parts`) nor the outline cut
(:mod:`fastorient.vision.cut`) tells a gray toothbrush from the white box it lies against, or a
knife from the ball at its tip, when the outline does not pinch in on both sides of the contact.
Their thickness does. The thickness at the point of the region nearest the image centre is the
radius of the largest disc inside the region that holds it (:func:`local_thickness`, from the
distance transform). When the region is somewhere :data:`THICKNESS_RATIO` times thicker than
that, an opening by a disc wider than the thin part keeps only the thick objects, and what it
takes away, nearest the point, is the thin one. When the point is not that thin (it lies on a
thick object, or where a thin one meets it), the opening takes away whatever is thinner than
the thickest part over THICKNESS_RATIO, and the thin part is the target only when its centroid
is nearer the centre than every thick part's. The thin part is the target when also

- the point nearest the centre is not on what the opening keeps (the edge of a thick object
  is thin too, near its outline);
- it is long and thin (:data:`MIN_ELONGATION`): a tool, not the corner of a box that the
  opening rounded off;
- no thick part, nor all of them taken as one, lines up with it past one of its ends
  (``line_up`` from :mod:`fastorient.vision.parts`, and :data:`END_SHARE`): a spoon's handle
  and bowl, a screwdriver's shaft and handle, or the blades and the two rings of scissors are one
  object, but two boxes either side of a tool are not;
- and it does not lie along the thick part's side (:data:`MAX_CONTACT`): a box's side face,
  seen beside its top, is thin too.

When the thick object is the target (the point nearest the centre is deep inside it, or on
its edge, or the thick part's centroid is the nearer), the same opening takes the tools off it:
the target is then the thick object without the long thin parts that the opening takes away,
under the same two conditions (not in line past its end, not along its side), and not the two
objects as one (:func:`_without_tools`).

A convex region (:data:`MIN_SOLIDITY_TO_SPLIT`) is one object; a concave one is put to this rule
when neither of the others parted it (:func:`fastorient.vision.parts.split_touching`).
"""
from __future__ import annotations

import math
from typing import Callable, Optional, Tuple

import cv2
import numpy as np

from fastorient.vision import steps
from fastorient.vision.kernels import SQUARE

#: A region this convex (area / convex hull area) or more is one object, never split (the
#: split of :mod:`fastorient.vision.parts` asks the same of the regions it splits).
MIN_SOLIDITY_TO_SPLIT = 0.92
#: The region is somewhere this many times thicker than at the point nearest the centre.
THICKNESS_RATIO = 2.5
#: The opening's disc has this many times the thin part's half-width as its radius (plus one).
OPEN_RADIUS = 1.5
#: The thin part is at least this elongated (major / minor axis).
MIN_ELONGATION = 2.5
#: A thick part lines up with the thin one past its end when its centroid lies at least this
#: share of the thin part's major axis from the thin part's centroid, along the axis.
END_SHARE = 0.3
#: At most this share of the thin part's outline lies against the thick part (within the radius
#: of an opening that would take the part off, and CONTACT_GAP pixels, as the opening also rounds
#: the thick part off where it is pinched): a tool touches a box at its end or at a point, a
#: box's side face lies against its top all along.
MAX_CONTACT = 0.4
CONTACT_GAP = 2


def local_thickness(depth: np.ndarray, px: int, py: int) -> float:
    """The radius of the largest disc inside the region that holds the pixel (px, py), from the
    region's distance transform ``depth``: the thin tool's half-width even at its outline."""
    reach = int(math.ceil(float(depth.max())))
    x0, y0 = max(0, px - reach), max(0, py - reach)
    window = depth[y0:py + reach + 1, x0:px + reach + 1]
    yy = np.arange(y0 - py, y0 - py + window.shape[0], dtype=np.float32)[:, None]
    xx = np.arange(x0 - px, x0 - px + window.shape[1], dtype=np.float32)[None, :]
    holds = window >= np.sqrt(xx * xx + yy * yy) - 0.5
    return float(window[holds].max()) if holds.any() else 0.0


def thin_part(target: steps.Region, min_area: float, image_size: Tuple[int, int],
              line_up: Callable[[steps.Region, steps.Region], bool]) -> steps.Region:
    """``target``, or the thin object nearest the image centre when it touches a much thicker
    one, or the thick one without the thin ones when it is the nearer (module docstring).

    Args:
        target: a region with contour (:func:`fastorient.vision.steps.contour_regions`).
        min_area: the smallest object, pixels.
        image_size: ``(width, height)`` of the image the region is in.
        line_up: ``f(a, b) -> bool``, whether two parts lie along one axis (one object).
    """
    hull = cv2.contourArea(cv2.convexHull(target.contour))
    if hull <= 0 or target.area >= MIN_SOLIDITY_TO_SPLIT * hull:
        return target  # one convex object
    x, y, w, h = target.bbox
    inside = steps.contour_roi(target)
    padded = cv2.copyMakeBorder(inside, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    depth = cv2.distanceTransform(padded, cv2.DIST_L2, 3)[1:-1, 1:-1]
    cx, cy = (image_size[0] - 1) / 2.0 - x, (image_size[1] - 1) / 2.0 - y
    px, py = int(round(cx)), int(round(cy))
    if not (0 <= px < w and 0 <= py < h and inside[py, px]):  # the region's pixel nearest it
        ys, xs = np.nonzero(inside)
        if len(xs) == 0:
            return target
        k = int(np.argmin((xs - cx) ** 2 + (ys - cy) ** 2))
        px, py = int(xs[k]), int(ys[k])
    deepest = float(depth.max())
    # the opening that keeps what is THICKNESS_RATIO times thicker than a thin part
    thick_radius = OPEN_RADIUS * deepest / THICKNESS_RATIO + 1.0
    if depth[py, px] >= thick_radius:
        # the centre is well inside a thick part: a tool against it
        return _without_tools(target, inside, _opened(depth, inside, thick_radius)[0], (px, py),
                              min_area, line_up)
    near = local_thickness(depth, px, py)
    by_point = deepest >= THICKNESS_RATIO * near
    # by_point: the point nearest the centre is on a thin part; else it is on a thick part, or
    # where a thin one meets it, and the centroids decide
    radius = OPEN_RADIUS * near + 1.0 if by_point else thick_radius
    thick, reach = _opened(depth, inside, radius)
    if thick is None:
        return target
    if by_point and reach[py, px] <= radius + 1.0:
        # the point is on the thick object's edge: it is not thin there
        return _without_tools(target, inside, _opened(depth, inside, thick_radius)[0], (px, py),
                              min_area, line_up)
    rest = cv2.bitwise_and(inside, cv2.bitwise_not(thick))
    if cv2.countNonZero(rest) < min_area:
        return target  # nothing thin enough was taken off
    rest = cv2.morphologyEx(rest, cv2.MORPH_OPEN, SQUARE)
    parts = steps.contour_regions(rest, min_area)
    thick_parts = steps.contour_regions(thick, min_area)
    if not parts or not thick_parts:
        return target
    if by_point:
        part = _nearest(parts, px, py)
    else:
        part = min(parts, key=lambda r: _distance(r, cx, cy))
        if _distance(part, cx, cy) >= min(_distance(t, cx, cy) for t in thick_parts):
            return _without_tools(target, inside, thick, (px, py), min_area, line_up)
    if part.elongation < MIN_ELONGATION:
        return target
    if any(end_to_end(part, t, line_up) for t in thick_parts + [whole_region(thick)]):
        return target  # a handle, a bowl, or a pair of rings (scissors, forceps)
    if _contact(part, thick, int(OPEN_RADIUS * _half_width(part) + 1.0) + CONTACT_GAP) > MAX_CONTACT:
        return target  # along the thick part's side: a box's side face, not a tool against it
    return steps.shifted(part, x, y)


def _opened(depth: np.ndarray, inside: np.ndarray, radius: float):
    """``(opening, reach)``: the opening of ``inside`` by a disc of ``radius`` (every pixel
    within ``radius`` of one at least ``radius`` deep) and each pixel's distance from those;
    ``(None, None)`` when no pixel is that deep."""
    core = cv2.compare(depth, radius, cv2.CMP_GE)
    if cv2.countNonZero(core) == 0:
        return None, None
    reach = cv2.distanceTransform(cv2.bitwise_not(core), cv2.DIST_L2, 3)
    return cv2.bitwise_and(cv2.compare(reach, radius, cv2.CMP_LE), inside), reach


def _without_tools(target: steps.Region, inside: np.ndarray, thick: Optional[np.ndarray], point,
                   min_area: float, line_up) -> steps.Region:
    """``target`` less the thin tools against the thick object that holds ``point`` (in the
    target's box): what the opening ``thick`` (:func:`_opened`) takes away, when it is long and
    thin, not in line with the thick part (a handle, a shaft) and not along its side (its side
    face); else ``target``."""
    if thick is None:
        return target
    rest = cv2.morphologyEx(cv2.bitwise_and(inside, cv2.bitwise_not(thick)), cv2.MORPH_OPEN, SQUARE)
    tools = [r for r in steps.contour_regions(rest, min_area) if r.elongation >= MIN_ELONGATION]
    thick_parts = steps.contour_regions(thick, min_area)
    if not tools or not thick_parts:
        return target
    holder = _nearest(thick_parts, *point)
    for tool in tools:
        if end_to_end(tool, holder, line_up) or end_to_end(tool, whole_region(thick), line_up):
            return target  # a handle, a shaft or a blade of the object
        if _contact(tool, thick, int(OPEN_RADIUS * _half_width(tool) + 1.0) + CONTACT_GAP) > MAX_CONTACT:
            return target  # along the thick part's side: its side face
    kept = inside.copy()
    cv2.drawContours(kept, [t.contour for t in tools], -1, 0, thickness=cv2.FILLED)
    kept = cv2.morphologyEx(kept, cv2.MORPH_OPEN, SQUARE)
    parts = steps.contour_regions(kept, min_area)
    if not parts:
        return target
    x, y = target.bbox[:2]
    return steps.shifted(_nearest(parts, *point), x, y)


def _contact(part: steps.Region, thick: np.ndarray, gap: int) -> float:
    """The share of ``part``'s outline within ``gap`` pixels of ``thick`` (both in one box)."""
    drawn = np.zeros_like(thick)
    cv2.drawContours(drawn, [part.contour], -1, 255, 1)
    n = cv2.countNonZero(drawn)
    near = cv2.dilate(thick, np.ones((2 * gap + 1, 2 * gap + 1), np.uint8))
    return cv2.countNonZero(cv2.bitwise_and(drawn, near)) / n if n else 1.0


def _half_width(part: steps.Region) -> float:
    """The part's deepest pixel: half the width of a tool."""
    inside = cv2.copyMakeBorder(steps.contour_roi(part), 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    return float(cv2.distanceTransform(inside, cv2.DIST_L2, 3).max())


def whole_region(mask: np.ndarray) -> steps.Region:
    """All of ``mask`` as one region (its shape from its moments): two rings as one."""
    m = cv2.moments(mask, binaryImage=True)
    orientation, major, minor = steps.shape_from_moments(m)
    return steps.Region(label=0, area=int(m["m00"]), centroid=(m["m10"] / m["m00"], m["m01"] / m["m00"]),
                        bbox=tuple(int(v) for v in cv2.boundingRect(mask)), orientation=orientation,
                        major_axis=major, minor_axis=minor)


def end_to_end(part: steps.Region, other: steps.Region, line_up) -> bool:
    """Whether ``other`` lines up with ``part`` beyond one of its ends (a bowl past a spoon's
    handle), not beside it (two boxes either side of a tool, whose centroid is on its axis)."""
    if not line_up(part, other):
        return False
    along = ((other.centroid[0] - part.centroid[0]) * math.cos(part.orientation)
             - (other.centroid[1] - part.centroid[1]) * math.sin(part.orientation))  # image y down
    return abs(along) >= END_SHARE * part.major_axis


def in_line(a: steps.Region, b: steps.Region, line_up) -> bool:
    """:func:`end_to_end` with the more elongated of two regions as the axis: whether the other
    lies past one of its ends (rings past the blades, whichever of them is the target)."""
    p, q = (a, b) if a.elongation >= b.elongation else (b, a)
    return end_to_end(p, q, line_up)


def _distance(region: steps.Region, cx: float, cy: float) -> float:
    return math.hypot(region.centroid[0] - cx, region.centroid[1] - cy)


def _nearest(parts, px: int, py: int) -> steps.Region:
    """The part holding the point (px, py), else the one whose outline is nearest it."""
    return max(parts, key=lambda r: cv2.pointPolygonTest(r.contour, (float(px), float(py)), True))


__all__ = ["thin_part", "local_thickness", "end_to_end", "in_line", "whole_region", "THICKNESS_RATIO",
           "OPEN_RADIUS", "MIN_ELONGATION", "END_SHARE", "MAX_CONTACT"]
