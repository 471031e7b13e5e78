"""Improved mode's completion of a partly found target by a watershed (a ROS-free step).

The colour cue finds the pixels that differ from the table. A smoothly shaded gray or white
object on a table of its own colour differs only in part: a highlight on a white cup, the shaded
flank of a gray tube, the dark band of a bottle. The region found then ends inside the object,
where nothing in the image changes, and its axis is that part's. A region found whole ends at a
step in the image all round.

So when much of the target's outline is not on an edge (:data:`MIN_EDGE_SHARE`), neither in
the gray level nor in colour alone (:func:`~fastorient.vision.foreground.chroma_gradient`: a
pink mug on brown wood of its brightness is whole), the target is flooded: OpenCV's watershed,
from the target's pixels against the image's border band, over the working image. The two
floods meet on the strongest step between them, which is the object's silhouette when it stands
out more than what lies on the table between it and the border. The target becomes the flooded
region when it is larger and still within ``max_area``.

:mod:`fastorient.vision.outline` completes a target whose outline is closed and sharper than
the table's texture; this step needs neither, and runs after it.
"""
from __future__ import annotations

from typing import Optional, Sequence

import cv2
import numpy as np

from fastorient.vision import steps
from fastorient.vision.background import band_index
from fastorient.vision.foreground import Edges, _percentile, chroma_gradient, edge_gradient
from fastorient.vision.kernels import SQUARE, ellipse

#: The target is flooded when less than this share of its outline lies on an edge.
MIN_EDGE_SHARE = 0.8
#: An outline pixel is on an edge when the gradient within one pixel of it reaches the edge
#: cue's threshold (:func:`~fastorient.vision.foreground.edge_gradient`), or at least this
#: much (a smooth table's threshold is low enough to pass the shading of a curved surface).
MIN_EDGE = 12
#: The flooded region must be at least this many times the target's area.
MIN_GROWTH = 1.15
#: Where the flooded region's outline is new (farther than two pixels from the target's), its
#: median gradient must be this many times the border band's :data:`TABLE_PERCENTILE`: on a
#: table without a step in it the floods meet anywhere (on the camera's noise), and on tiles
#: along the grout; what the target gains there is table.
NEW_OUTLINE_OVER_TABLE = 2.0
#: The border band's gradient percentile that stands for the table (the median let tiles' grout
#: pass for an outline).
TABLE_PERCENTILE = 75.0

_ELLIPSE5 = ellipse(5)


def edge_share(grad: np.ndarray, threshold: float, filled: np.ndarray, box) -> float:
    """The share of the outline of ``filled`` (uint8 0/255, the region's box ``box`` of
    ``grad``) with a gradient of at least ``max(threshold, MIN_EDGE)`` within one pixel."""
    x, y, w, h = box
    gh, gw = grad.shape
    x0, y0, x1, y1 = max(0, x - 1), max(0, y - 1), min(gw, x + w + 1), min(gh, y + h + 1)
    region = np.zeros((y1 - y0, x1 - x0), np.uint8)
    region[y - y0:y - y0 + h, x - x0:x - x0 + w] = filled
    ring = cv2.morphologyEx(region, cv2.MORPH_GRADIENT, SQUARE)
    n_ring = cv2.countNonZero(ring)
    if n_ring == 0:
        return 1.0
    near = cv2.dilate(grad[y0:y1, x0:x1], SQUARE)
    on_edge = cv2.compare(near, float(max(threshold, MIN_EDGE)), cv2.CMP_GE)
    return cv2.countNonZero(cv2.bitwise_and(on_edge, ring)) / n_ring


def outline_on_edge(work: np.ndarray, target: steps.Region, border_fraction: float,
                    edges: Optional[Edges] = None) -> bool:
    """Whether :data:`MIN_EDGE_SHARE` of ``target``'s outline lies on an edge, in the gray level
    or in colour alone (a hue step of the same brightness: a pink mug on brown wood).
    ``edges``: :func:`~fastorient.vision.foreground.edge_gradient` of ``work`` when the caller
    has it."""
    inside = steps.contour_roi(target)
    if cv2.countNonZero(inside) == 0:
        return True
    grad, threshold = edges or edge_gradient(work, border_fraction)
    if edge_share(grad, threshold, inside, target.bbox) >= MIN_EDGE_SHARE:
        return True
    return edge_share(*chroma_gradient(work, border_fraction), inside, target.bbox) >= MIN_EDGE_SHARE


def complete_by_flood(work: np.ndarray, target: steps.Region, border_fraction: float,
                      max_area: float, others: Sequence[steps.Region] = ()) -> steps.Region:
    """``target`` when its outline is on an edge (:func:`outline_on_edge`), else
    :func:`flood` of it (see the module's docstring)."""
    if outline_on_edge(work, target, border_fraction):
        return target
    return flood(work, target, border_fraction, max_area, others)


def flood(work: np.ndarray, target: steps.Region, border_fraction: float,
          max_area: float, others: Sequence[steps.Region] = (),
          edges: Optional[Edges] = None) -> steps.Region:
    """The region a watershed from ``target`` floods, or ``target`` (see the module's docstring).

    Args:
        work: HxWx3 uint8, the working-scale image the target was found in.
        target: a region with contour (:func:`fastorient.vision.steps.contour_regions`).
        border_fraction: the border band's width, as a fraction of the shorter side (its
            pixels are the table's seeds).
        max_area: the largest completed region, pixels.
        others: regions that are not the target (what :func:`~fastorient.vision.parts.split_touching`
            cut off it): seeds of the other flood, as the border band is.
        edges: as for :func:`outline_on_edge`.

    Returns:
        A region with contour in ``work``'s coordinates: ``target`` when the flooded region is
        not larger, is larger than ``max_area`` or its new outline is not sharper than the table.
    """
    inside = steps.contour_roi(target)
    n_inside = cv2.countNonZero(inside)
    if n_inside == 0:
        return target
    grad = (edges or edge_gradient(work, border_fraction))[0]
    height, width = grad.shape
    band = max(2, int(round(border_fraction * min(height, width))))
    markers = np.zeros((height, width), np.int32)
    markers.reshape(-1)[band_index(height, width, band, 0)] = 2
    for other in others:
        cv2.drawContours(markers, [other.contour], -1, 2, thickness=cv2.FILLED)
    x, y, w, h = target.bbox
    seed = cv2.erode(inside, SQUARE)
    markers[y:y + h, x:x + w][seed > 0] = 1
    cv2.watershed(cv2.GaussianBlur(work, (3, 3), 0), markers)
    flooded = cv2.compare(markers, 1, cv2.CMP_EQ)
    best = None
    for part in steps.contour_regions(flooded, MIN_GROWTH * n_inside, max_area):
        if best is None or part.area > best.area:
            best = part
    if best is None:
        return target
    bx, by, bw, bh = best.bbox
    if bx > x + w or by > y + h or bx + bw < x or by + bh < y:
        return target
    return best if sharp_new_outline(grad, best, target, border_fraction) else target


def sharp_new_outline(grad: np.ndarray, grown: steps.Region, target: steps.Region,
                      border_fraction: float) -> bool:
    """Whether the outline that ``grown`` adds to ``target`` lies on a step of the image: its
    median gradient (``grad``, :func:`~fastorient.vision.foreground.edge_gradient`) is at least
    :data:`NEW_OUTLINE_OVER_TABLE` times the border band's :data:`TABLE_PERCENTILE`."""
    height, width = grad.shape
    band = max(2, int(round(border_fraction * min(height, width))))
    table = _percentile(grad.reshape(-1)[band_index(height, width, band, 1)], TABLE_PERCENTILE)
    return _new_outline_gradient(grad, grown, target) >= NEW_OUTLINE_OVER_TABLE * table


def _new_outline_gradient(grad: np.ndarray, grown: steps.Region, target: steps.Region) -> float:
    """The median of ``grad`` on the outline of ``grown`` farther than two pixels from
    ``target`` (inf when there is none)."""
    x, y, w, h = grown.bbox
    gh, gw = grad.shape
    x0, y0, x1, y1 = max(0, x - 1), max(0, y - 1), min(gw, x + w + 1), min(gh, y + h + 1)
    ring = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.drawContours(ring, [grown.contour], -1, 255, thickness=cv2.FILLED, offset=(-x0, -y0))
    ring = cv2.morphologyEx(ring, cv2.MORPH_GRADIENT, SQUARE)
    old = np.zeros_like(ring)
    cv2.drawContours(old, [target.contour], -1, 255, thickness=cv2.FILLED, offset=(-x0, -y0))
    ring = cv2.bitwise_and(ring, cv2.bitwise_not(cv2.dilate(old, _ELLIPSE5)))
    values = grad[y0:y1, x0:x1][ring > 0]
    return _percentile(values, 50.0) if values.size else float("inf")
