"""Touching objects of one colour: the target region cut where its outline pinches in.

:mod:`fastorient.vision.parts` splits a region of two clear colours. Two gray tools, or a black
box and a black bar, are one colour; what still tells them apart is their shape: each object
seen from above is nearly convex, and where two of them touch, the outline of their union
pinches in on both sides of the contact (two deep convexity defects). The region is cut along
the line between two such defects when

- the line runs inside the region and leaves two parts, each holding at least
  :data:`MIN_PART_SHARE` of it (a line that also parts off a third piece, one of a scissors'
  two rings, is not between two objects);
- one part is nearly convex (:data:`PART_SOLIDITY`), and so is the other, or the other is
  clearly more convex than the region (:data:`SOLIDITY_GAIN`). A concave part cut off must be
  large (:data:`CUT_OFF_SHARE`: not a mug's handle). When the part nearest the centre is the
  concave one it is cut in turn (three objects that touch), or kept when what was cut off is
  large (a box beside a fork); a banana has a single deep defect;
- the parts do not line up (``line_up``, from :mod:`fastorient.vision.parts`): a screwdriver's
  handle and shaft, or a hammer's head and handle, pinch in too, but one lies along the other's
  axis.

Only a region of one colour is cut (:func:`fastorient.vision.parts.split_touching` decides):
two colours that belong together, a scissors' red rings and steel blades, are one object.

Of the cuts that qualify, the shortest wins, and the part nearest the image centre is the target.
"""
from __future__ import annotations

import itertools
import math
from typing import List, Optional, Tuple

import cv2
import numpy as np

from fastorient.vision import steps

#: A defect at least this deep (times the square root of the region's area) is a pinch.
MIN_DEFECT_DEPTH = 0.08
#: Each part after the cut is at least this convex (area / convex hull area).
PART_SOLIDITY = 0.88
#: A part that is not nearly convex is at least this much more convex than the region (the cut
#: took a concavity away: objects that still touch, cut again).
SOLIDITY_GAIN = 0.04
#: A concave part is cut off, or kept as the nearer part (when it cannot be cut in turn), only
#: when what was cut off holds at least this share of the region (a mug's handle holds less).
CUT_OFF_SHARE = 0.25
#: Each part holds at least this share of the region's pixels.
MIN_PART_SHARE = 0.2
#: At most this many of the deepest defects are paired.
MAX_DEFECTS = 5


def _parts_of(inside: np.ndarray, p, q, min_area: float) -> Optional[List[steps.Region]]:
    """The two parts of the filled region ``inside`` cut along the segment p-q, or None unless
    the cut leaves exactly two of at least ``min_area`` (a cut that parts off a third, one of
    scissors' two rings from the blades and the other ring, is not between two objects)."""
    cut = inside.copy()
    cv2.line(cut, tuple(int(v) for v in p), tuple(int(v) for v in q), 0, thickness=2)
    parts = steps.contour_regions(cut, min_area)
    return parts if len(parts) == 2 else None


def _solidity(region: steps.Region) -> float:
    hull = cv2.contourArea(cv2.convexHull(region.contour))
    return region.area / hull if hull > 0 else 0.0


def cut_touching(target: steps.Region, min_area: float, image_size: Tuple[int, int],
                 line_up, depth: int = 1) -> steps.Region:
    """``target``, or the part of it nearest the image centre when its outline says it is two
    nearly convex objects that touch (module docstring).

    Args:
        target: a concave region from :func:`fastorient.vision.steps.contour_regions`.
        min_area: the smallest part that counts as an object, pixels.
        image_size: ``(width, height)`` of the working image.
        line_up: ``f(a, b) -> bool``, whether two parts lie along one axis (one object).
        depth: how many more cuts the nearer part may get when it is still concave (three
            objects).
    """
    contour = target.contour
    if len(contour) < 8:
        return target
    try:
        hull = cv2.convexHull(contour, returnPoints=False)
        defects = cv2.convexityDefects(contour, hull)
    except cv2.error:  # a self-touching outline
        return target
    if defects is None:
        return target
    defects = defects[:, 0]
    deep = defects[defects[:, 3] >= MIN_DEFECT_DEPTH * math.sqrt(target.area) * 256.0]
    if len(deep) < 2:
        return target
    deep = deep[np.argsort(-deep[:, 3])][:MAX_DEFECTS]
    x, y, w, h = target.bbox
    offset = np.array([x, y])
    inside = np.zeros((h, w), np.uint8)
    cv2.drawContours(inside, [contour - offset.astype(contour.dtype)], -1, 255, cv2.FILLED)
    whole = _solidity(target)
    cx, cy = (image_size[0] - 1) / 2.0 - x, (image_size[1] - 1) / 2.0 - y
    pairs = sorted(((float(np.hypot(*(contour[d1[2], 0] - contour[d2[2], 0]))), d1[2], d2[2])
                    for d1, d2 in itertools.combinations(deep, 2)), key=lambda c: c[0])
    for _, i, j in pairs:  # the shortest cut that qualifies
        p, q = contour[i, 0] - offset, contour[j, 0] - offset
        mid = (p + q) // 2
        if inside[int(mid[1]), int(mid[0])] == 0:
            continue  # two defects of one concave side: the line runs outside the region
        parts = _parts_of(inside, p, q, max(min_area, MIN_PART_SHARE * target.area))
        if parts is None:
            continue
        solid = [_solidity(r) for r in parts]
        # one part an object (nearly convex), the other an object too or objects still touching
        if max(solid) < PART_SOLIDITY or min(solid) < min(PART_SOLIDITY, whole + SOLIDITY_GAIN):
            continue
        if line_up(*parts):
            continue
        k = min(range(2), key=lambda n: (parts[n].centroid[0] - cx) ** 2 + (parts[n].centroid[1] - cy) ** 2)
        part = steps.shifted(parts[k], x, y)
        if solid[k] >= PART_SOLIDITY:
            if solid[1 - k] >= PART_SOLIDITY or parts[1 - k].area >= CUT_OFF_SHARE * target.area:
                return part
            continue  # a small concave part cut off: a mug's handle
        if depth > 0:  # the nearer part may be objects that still touch: cut it in turn
            nearer = cut_touching(part, min_area, image_size, line_up, depth - 1)
            if nearer is not part:
                return nearer
        if parts[1 - k].area >= CUT_OFF_SHARE * target.area:
            return part  # a concave object (a fork, a mug) with a neighbour cut off
        # else a small part of one object was cut off (a scissors' ring): not this cut
    return target


__all__ = ["cut_touching", "MIN_DEFECT_DEPTH", "PART_SOLIDITY", "SOLIDITY_GAIN", "CUT_OFF_SHARE",
           "MIN_PART_SHARE"]
