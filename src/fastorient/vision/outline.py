"""Improved mode's completion of a target by its outline (a ROS-free step).

The colour cue finds the parts of an object that differ from the table. A two-tone or banded
object (a metal tube with a dark cap, a white box with a gray label, a tool whose steel is the
table's gray) has parts in the table's own colour band; the cue then finds a cap, a label or a
highlight and its axis is that part's. The object's outline is still there: a step sharper than
the table's texture all round it (:func:`fastorient.vision.foreground.edge_mask`). When the
region that such an outline encloses holds most of the target and is larger than it, the target
is that region together with its own pixels.

The outline of two touching objects encloses both; :func:`fastorient.vision.parts.split_touching`
runs after this step and still tells them apart when their colours differ.
"""
from __future__ import annotations

import math
from typing import Optional

import cv2
import numpy as np

from fastorient.vision import steps
from fastorient.vision.foreground import SHADOW_REACH, Edges, darker_table, edge_gradient
from fastorient.vision.kernels import ellipse

#: The enclosed region must hold this share of the target's pixels ...
MIN_COVER = 0.7
#: ... and be at least this many times the target's area (a smaller gain is the same region).
MIN_GROWTH = 1.15
#: What the outline adds is the target's cast shadow when this share of it is in the table's
#: colour and darker than the table (under SHADE_RATIO of its brightness), and it hugs the
#: target (see :func:`adds_cast_shadow`): the outline of an object and its shadow is closed round
#: both.
SHADOW_SHARE = 0.6
SHADE_RATIO = 0.97
#: A coarse look comes first, at half the resolution (a quarter of the cost): the full look
#: runs only when an outline there encloses the target's box and, less COARSE_INSET coarse
#: pixels along its length (the outer part of the edge band), COARSE_GROWTH times its area.
#: Its edges are neither smoothed (the halving averages) nor closed (a closing costs more than
#: it finds there); on the tuning pool it skips 482 of 648 targets and 4 of the 83 completions
#: that the full look would make.
COARSE_GROWTH = 1.3
COARSE_INSET = 0.5
#: The filled outline holds its edge band (a step is 2-4 pixels of gradient); an erosion of
#: this diameter brings it back to the band's middle, the object's edge.
INSET = 5


def complete_by_outline(work: np.ndarray, target: steps.Region, border_fraction: float,
                        close_kernel: int, max_area: float, models=(),
                        edges: Optional[Edges] = None) -> steps.Region:
    """``target``, or the region that the outline around it encloses, with its own pixels.

    The outlines are those of :func:`~fastorient.vision.foreground.edge_mask` (its threshold,
    closing and hole filling, and an opening of ``close_kernel + 2`` that removes the lines
    which enclose nothing), made from the outer contours of the closed edges: only the one
    around the target is filled and opened. A coarse look at half resolution
    (:func:`_may_grow`) comes first and ends the step when no outline there could enclose more.

    Args:
        work: HxWx3 uint8, the working-scale image the target was found in.
        target: a region from :func:`fastorient.vision.steps.contour_regions` (with contour).
        border_fraction, close_kernel: as for :func:`~fastorient.vision.foreground.edge_mask`.
        max_area: the largest completed region, pixels; a larger one is left alone.
        models: the background models (:func:`~fastorient.vision.steps.background_models`),
            which tell a cast shadow from a part of the object; none: no such test.
        edges: :func:`~fastorient.vision.foreground.edge_gradient` of ``work`` when the caller
            has it (computed here otherwise).

    Returns:
        A region (with contour) in ``work``'s coordinates: ``target`` itself when no outline
        encloses it, or the enclosed region is not larger, holds too little of it, is larger
        than ``max_area`` or adds the target's cast shadow.
    """
    x, y, w, h = target.bbox
    inside = steps.contour_roi(target)
    n_inside = cv2.countNonZero(inside)
    if n_inside == 0 or not _may_grow(work, target.bbox, n_inside, border_fraction):
        return target
    grad, threshold = edges or edge_gradient(work, border_fraction)
    height, width = grad.shape
    _, on_edge = cv2.threshold(grad, threshold, 255, cv2.THRESH_BINARY)
    on_edge = cv2.morphologyEx(on_edge, cv2.MORPH_CLOSE, ellipse(close_kernel))
    # the outlines, holes filled, are the outer contours; the one around the target is cut out
    # with a margin for the opening
    k = close_kernel + 2
    contours, _ = cv2.findContours(on_edge, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    for contour in contours:
        bx, by, bw, bh = cv2.boundingRect(contour)
        if (bx > x or by > y or bx + bw < x + w or by + bh < y + h
                or _inset_area(contour) < MIN_GROWTH * n_inside):
            continue
        x0, y0 = max(0, bx - k), max(0, by - k)
        x1, y1 = min(width, bx + bw + k), min(height, by + bh + k)
        region = np.zeros((y1 - y0, x1 - x0), np.uint8)
        cv2.drawContours(region, [contour], -1, 255, thickness=cv2.FILLED, offset=(-x0, -y0))
        if cv2.countNonZero(cv2.bitwise_and(region[y - y0:y - y0 + h, x - x0:x - x0 + w],
                                            inside)) < MIN_COVER * n_inside:
            continue
        region = cv2.morphologyEx(region, cv2.MORPH_OPEN, ellipse(k))
        region = cv2.erode(region, ellipse(INSET))
        grown = _grown(region, (x0, y0), inside, (x - x0, y - y0), n_inside, max_area)
        if grown is None or adds_cast_shadow(work[y0:y1, x0:x1], grown, target, (x0, y0), models):
            return target
        return grown
    return target


def _may_grow(work: np.ndarray, box, n_inside: int, border_fraction: float) -> bool:
    """The coarse look: whether, at half resolution, an outline (the edge cue's threshold)
    encloses ``box`` and :data:`COARSE_GROWTH` times ``n_inside`` pixels of the full look, less
    :data:`COARSE_INSET` coarse pixels along its length."""
    height, width = work.shape[0] // 2, work.shape[1] // 2
    # (an even crop: OpenCV halves it by 2x2 means, several times faster than resampling)
    small = cv2.resize(work[:2 * height, :2 * width], (width, height), interpolation=cv2.INTER_AREA)
    grad, threshold = edge_gradient(small, border_fraction, smooth=False)
    _, edges = cv2.threshold(grad, threshold, 255, cv2.THRESH_BINARY)
    contours, _ = cv2.findContours(edges, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    x, y, w, h = box
    x0, y0, x1, y1 = x // 2, y // 2, (x + w) // 2, (y + h) // 2
    for contour in contours:
        bx, by, bw, bh = cv2.boundingRect(contour)
        if (bx <= x0 and by <= y0 and bx + bw >= x1 and by + bh >= y1
                and 4 * (cv2.contourArea(contour) - COARSE_INSET * cv2.arcLength(contour, True))
                >= COARSE_GROWTH * n_inside):
            return True
    return False


def _inset_area(contour: np.ndarray) -> float:
    """The area that the filled ``contour`` keeps after the erosion by :data:`INSET` (Steiner's
    formula: its pixels, the contour's area and half its length, less the inset radius times
    its length), which costs no image operation: an outline that is the target's own edge band
    keeps no more than the target."""
    length = cv2.arcLength(contour, True)
    return cv2.contourArea(contour) + (0.5 - INSET // 2) * length


def _grown(region: np.ndarray, origin, inside: np.ndarray, at, n_inside: int,
           max_area: float) -> Optional[steps.Region]:
    """The part of the opened outline ``region`` (its top left at ``origin`` in the frame) that
    holds most of the target (``inside``, its box at ``at`` in ``region``), with the target's
    pixels, as a frame region; None when it is not larger, holds too little of the target or is
    larger than ``max_area``."""
    x, y = at
    h, w = inside.shape
    region[y:y + h, x:x + w] |= inside
    best, best_cover = None, 0
    for part in steps.contour_regions(region):
        px, py, pw, ph = part.bbox
        if px > x + w or py > y + h or px + pw < x or py + ph < y:
            continue
        mask = np.zeros((h, w), np.uint8)
        cv2.drawContours(mask, [part.contour], -1, 255, thickness=cv2.FILLED, offset=(-x, -y))
        cover = cv2.countNonZero(cv2.bitwise_and(mask, inside))
        if cover > best_cover:
            best, best_cover = part, cover
    if (best is None or best_cover < MIN_COVER * n_inside or best.area < MIN_GROWTH * n_inside
            or best.area > max_area):
        return None
    ox, oy = origin
    return steps.shifted(best, ox, oy)


def adds_cast_shadow(roi: np.ndarray, grown: steps.Region, target: steps.Region, origin,
                 models) -> bool:
    """Whether what ``grown`` adds to ``target`` is its cast shadow: mostly table in shade
    (:data:`SHADOW_SHARE` of its pixels under :data:`SHADE_RATIO` of a table colour's
    brightness) and hugging the target (it reaches no farther from it than
    :data:`~fastorient.vision.foreground.SHADOW_REACH` times the square root of its area, as
    the colour step's shadow rule); ``roi`` is the working image from ``origin`` on."""
    if not models:
        return False
    x0, y0 = origin
    own = np.zeros(roi.shape[:2], np.uint8)
    cv2.drawContours(own, [target.contour], -1, 255, thickness=cv2.FILLED, offset=(-x0, -y0))
    added = np.zeros(roi.shape[:2], np.uint8)
    cv2.drawContours(added, [grown.contour], -1, 255, thickness=cv2.FILLED, offset=(-x0, -y0))
    added = cv2.bitwise_and(added, cv2.bitwise_not(own))
    n_added = cv2.countNonZero(added)
    if n_added == 0:
        return False
    shade = cv2.bitwise_and(darker_table(roi, models, SHADE_RATIO), added)
    if cv2.countNonZero(shade) < SHADOW_SHARE * n_added:
        return False
    reach = cv2.distanceTransform(cv2.bitwise_not(own), cv2.DIST_L2, 3)
    return cv2.minMaxLoc(reach, added)[1] <= SHADOW_REACH * math.sqrt(n_added)
