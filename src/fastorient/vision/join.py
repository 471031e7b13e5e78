"""Parts of one object that the colour mask found apart: scissors' rings beyond the blades.

The colour mask parts an object where a dark contact line or a change of material runs across
it: the two steel rings of scissors from the blades, a spoon's bowl from its handle. The region
nearest the centre is then a part of the object, whose axis may still be right but whose
outline is not the object's. A region found apart is joined to the target when

- it comes within :data:`JOIN_WIDTHS` widths of the target, or of itself when it is the more
  elongated (at least :data:`JOIN_GAP` pixels): a contact line or a pivot, not a stretch of
  table;
- it lies past one of the target's ends on its axis, or the target past one of its own
  (``line_up`` and :func:`~fastorient.vision.thin.in_line`): alone, or all such regions
  taken as one (the two rings, neither of which lies on the blades' axis by itself);
- it is not cut by the image border (an object of unknown extent, a bottle beside the view);
- and all that is joined holds at most :data:`JOIN_AREA` times the target's pixels.

Two parts both elongated along one axis (``parts.along_one_axis``: a screwdriver's handle and
its shaft, with a ferrule of the table's gray between them) are one object's whatever their
sizes and the border: the last two conditions do not apply to them, and the gap may be as wide
as JOIN_WIDTHS of the wider one. Two objects that lie end to end, a gap of a few pixels apart,
are joined too; side by side they are not.
"""
from __future__ import annotations

from typing import Callable, List, Sequence

import cv2
import numpy as np

from fastorient.vision import steps
from fastorient.vision.kernels import ellipse
from fastorient.vision.parts import along_one_axis
from fastorient.vision.thin import in_line, whole_region

#: A region at most this many widths of the more elongated of the two (its minor axis) from the
#: target, or JOIN_GAP pixels (working scale), may be a part of it: a contact line, or the
#: pivot of scissors, not a stretch of table.
JOIN_WIDTHS = 0.75
JOIN_GAP = 3
#: What is joined holds at most this many times the target's pixels (scissors' rings hold about
#: as many as the blades; a box or a bottle at a pen's end holds more).
JOIN_AREA = 1.5


def _box_gap(a, b) -> int:
    """The gap between two bounding boxes (0 when they overlap), pixels (Chebyshev)."""
    ax, ay, aw, ah = a
    bx, by, bw, bh = b
    return max(bx - (ax + aw), ax - (bx + bw), by - (ay + ah), ay - (by + bh), 0)


def join_in_line(target: steps.Region, others: Sequence[steps.Region], line_up: Callable,
                 max_area: float, image_size) -> steps.Region:
    """``target``, or it joined with the regions found apart from it that lie in line with it
    (module docstring), as one region (the gaps closed), when that holds at most ``max_area``
    pixels.

    Args:
        target: a region with contour (working scale).
        others: the other regions of the mask it came from (with contours).
        line_up: ``f(a, b) -> bool``, whether two parts lie along one axis.
        max_area: the largest region, pixels.
        image_size: ``(width, height)`` of the image they are in.
    """
    near = []  # (region, along one axis with the target, its gap limit)
    for region in others:
        if region is target:
            continue
        axis = along_one_axis(region, target)
        if axis:
            limit = max(JOIN_GAP, JOIN_WIDTHS * max(region.minor_axis, target.minor_axis))
        else:
            p = region if region.elongation >= target.elongation else target
            limit = max(JOIN_GAP, JOIN_WIDTHS * p.minor_axis)
        if _box_gap(region.bbox, target.bbox) > limit:
            continue
        if axis or not steps.cut_by_border(region, image_size):
            near.append((region, axis, limit))
    if not near:
        return target
    # the box of all of them, clipped to the image: the closing below adds nothing outside it
    boxes = [r.bbox for r, _, _ in near] + [target.bbox]
    reach = 2 * int(np.ceil(max(limit for _, _, limit in near))) + 2
    x0 = max(0, min(b[0] for b in boxes) - reach)
    y0 = max(0, min(b[1] for b in boxes) - reach)
    x1 = min(image_size[0], max(b[0] + b[2] for b in boxes) + reach)
    y1 = min(image_size[1], max(b[1] + b[3] for b in boxes) + reach)
    offset = np.array([-x0, -y0])

    def drawn(region):
        out = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.drawContours(out, [region.contour], -1, 255, cv2.FILLED, offset=tuple(int(v) for v in offset))
        return out

    own = drawn(target)
    gap = cv2.distanceTransform(cv2.bitwise_not(own), cv2.DIST_L2, 3)
    masks: List[np.ndarray] = []
    gaps: List[float] = []
    axis: List[bool] = []
    for region, along, limit in near:
        mask = drawn(region)
        d = cv2.minMaxLoc(gap, mask)[0]
        if cv2.countNonZero(cv2.bitwise_and(mask, own)) == 0 and d <= limit:
            masks.append(mask)
            gaps.append(d)
            axis.append(along)
    if not masks:
        return target
    mine = whole_region(own)
    joined = [k for k, m in enumerate(masks) if in_line(mine, whole_region(m), line_up)]
    if not joined and len(masks) > 1:
        together = masks[0].copy()
        for m in masks[1:]:
            cv2.bitwise_or(together, m, dst=together)
        if in_line(mine, whole_region(together), line_up):
            joined = list(range(len(masks)))
    if not joined or sum(cv2.countNonZero(masks[k]) for k in joined
                         if not axis[k]) > JOIN_AREA * cv2.countNonZero(own):
        return target
    union = own.copy()
    for k in joined:
        cv2.bitwise_or(union, masks[k], dst=union)
    # the gaps closed by a disc just wider than the widest of them
    widest = int(np.ceil(max(gaps[k] for k in joined)))
    union = cv2.morphologyEx(union, cv2.MORPH_CLOSE, ellipse(2 * widest + 3))
    parts = steps.contour_regions(union, 0, max_area)
    if len(parts) != 1:
        return target
    return steps.shifted(parts[0], x0, y0)


__all__ = ["join_in_line", "JOIN_GAP"]
