"""Parts of one object found apart, joined when they lie in line (fastorient.vision.join)."""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fastorient import FastOrient
from fastorient.vision import join, steps
from fastorient.vision.axial import axial_difference
from fastorient.vision.parts import one_axis
from fastorient.vision.synthetic import ObjectSpec, make_background, mask_orientation, render

IMPROVED = FastOrient()
STEEL = (105, 108, 112)


def _rect(u0, u1, v0, v1):
    return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)


def _disc(u, v, r):
    t = np.linspace(0, 2 * math.pi, 40, endpoint=False)
    return np.stack([u + r * np.cos(t), v + r * np.sin(t)], 1)


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


def _scissors(angle, gap):
    """Blades at the image centre and two rings past their end, ``gap`` pixels (full
    resolution) of table between them, as the tuning pool's scissors."""
    return ObjectSpec("scissors", (320, 240), angle, [
        (_rect(-110, 60, -18, 18), STEEL),
        (_disc(60 + gap + 26, -24, 26), STEEL), (_disc(60 + gap + 26, 24, 26), STEEL)])


@pytest.mark.parametrize("angle", [-1.1, 0.3, 1.4])
def test_scissors_rings_found_apart_from_the_blades_are_joined_to_them(angle):
    rng = np.random.default_rng(11)
    rgb, masks = render([_scissors(angle, 24)], make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    truth, _ = mask_orientation(masks[0])
    assert det.found and abs(math.degrees(axial_difference(det.object_angle, truth))) <= 10
    # the blades alone give an IoU of 0.5-0.57 with the whole
    assert _iou(det.mask, masks[0]) > 0.75


def _pair(angle, side, gap):
    """A bar at the centre and a disc ``gap`` pixels past its end (side=False) or beside it."""
    along = np.array([math.cos(angle), -math.sin(angle)])
    across = np.array([math.sin(angle), math.cos(angle)])
    centre = np.array([320.0, 240.0])
    bar = ObjectSpec("bar", tuple(centre), angle, [(_rect(-90, 90, -18, 18), STEEL)])
    offset = across * (18 + gap + 30) if side else along * (90 + gap + 30)
    disc = ObjectSpec("disc", tuple(centre + offset), angle, [(_disc(0, 0, 30), STEEL)])
    return [bar, disc]


@pytest.mark.parametrize("side, gap", [(True, 24), (False, 60)])
def test_a_disc_beside_a_bar_or_far_past_its_end_is_not_joined(side, gap):
    rng = np.random.default_rng(12)
    rgb, masks = render(_pair(0.5, side, gap), make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    assert det.found and (det.mask & masks[1]).sum() == 0
    assert _iou(det.mask, masks[0]) > 0.8


def test_a_disc_a_few_pixels_past_a_bars_end_is_joined():
    rng = np.random.default_rng(12)
    rgb, masks = render(_pair(0.5, False, 24), make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    assert det.found and (det.mask & masks[1]).sum() > 0.8 * masks[1].sum()


def test_without_regions_near_it_the_target_is_returned_as_it_is():
    mask = np.zeros((120, 160), np.uint8)
    mask[50:60, 20:100] = 255
    mask[50:60, 120:150] = 255  # 20 px past its end
    regions = steps.contour_regions(mask, 10)
    bar = max(regions, key=lambda r: r.area)
    assert join.join_in_line(bar, regions, one_axis, 1e9, (160, 120)) is bar
    mask[50:60, 100:103] = 0
    mask[50:60, 103:120] = 255  # now 3 px past it
    regions = steps.contour_regions(mask, 10)
    bar = max(regions, key=lambda r: r.area)
    joined = join.join_in_line(bar, regions, one_axis, 1e9, (160, 120))
    assert joined is not bar and joined.bbox == (20, 50, 130, 10)


def test_a_target_at_the_image_border_joined_stays_inside_the_image():
    mask = np.zeros((120, 160), np.uint8)
    mask[0:8, 20:100] = 255  # the target, cut by the border
    mask[1:8, 104:130] = 255
    regions = steps.contour_regions(mask, 10)
    bar = max(regions, key=lambda r: r.area)
    joined = join.join_in_line(bar, regions, one_axis, 1e9, (160, 120))
    x, y, w, h = joined.bbox
    assert joined is not bar and x >= 0 and y >= 0 and x + w <= 160 and y + h <= 120
    assert int(joined.contour[..., 1].min()) >= 0


def test_a_region_cut_by_the_border_or_larger_than_the_target_is_not_joined():
    mask = np.zeros((120, 160), np.uint8)
    mask[50:60, 20:110] = 255
    mask[42:68, 114:160] = 255  # a blob past its end, reaching the right border
    regions = steps.contour_regions(mask, 10)
    bar = min(regions, key=lambda r: r.area)
    assert join.join_in_line(bar, regions, one_axis, 1e9, (160, 120)) is bar
    mask[:, 20:] = 0
    mask[50:60, 20:100] = 255
    mask[36:74, 104:140] = 255  # inside the image, but 1.7 times the bar
    regions = steps.contour_regions(mask, 10)
    bar = min(regions, key=lambda r: r.area)
    assert join.join_in_line(bar, regions, one_axis, 1e9, (160, 120)) is bar


def test_a_handle_cut_by_the_border_is_joined_to_its_shaft_across_the_ferrule():
    """A screwdriver seen near the end of an approach (the teleop scene): the handle reaches the
    border and is larger than the thin shaft at the centre, and a ferrule of the table's gray
    lies between them; both are elongated along one axis, so neither the border nor the area
    limit applies, and the gap may be as wide as 0.75 of the handle's width."""
    mask = np.zeros((160, 213), np.uint8)
    mask[60:90, 0:80] = 255  # the handle
    mask[72:78, 88:150] = 255  # the shaft, 8 px on
    regions = steps.contour_regions(mask, 10)
    shaft = min(regions, key=lambda r: r.area)
    joined = join.join_in_line(shaft, regions, one_axis, 1e9, (213, 160))
    assert joined is not shaft and joined.bbox == (0, 60, 150, 30)


_PIECE = st.tuples(st.integers(1, 6), st.integers(5, 40), st.integers(4, 30), st.integers(-8, 8))


@settings(max_examples=300, deadline=None)
@given(st.integers(-30, 100), st.integers(-5, 145), st.integers(30, 90), st.integers(4, 14),
       st.lists(_PIECE, min_size=1, max_size=3), st.booleans())
def test_a_joined_region_holds_the_target_and_stays_inside_the_image(x, yc, length, width, pieces,
                                                                     upright):
    """A bar and pieces a few pixels past its end, anywhere in a 140x140 image (cut by its
    border or not, lying or upright): the join returns the bar's region, or one region inside
    the image that holds all of its pixels."""
    mask = np.zeros((140, 140), np.uint8)

    def box(x0, x1, y0, y1):
        mask[max(0, y0):max(0, y1), max(0, x0):max(0, x1)] = 255

    box(x, x + length, yc - width // 2, yc + (width + 1) // 2)
    end = x + length
    for gap, long, wide, across in pieces:
        box(end + gap, end + gap + long, yc + across - wide // 2, yc + across + (wide + 1) // 2)
        end += gap + long
    if upright:
        mask = np.ascontiguousarray(mask.T)
    regions = steps.contour_regions(mask, 10)
    px, py = min(139, max(0, x + length // 2)), min(139, max(0, yc))
    px, py = (py, px) if upright else (px, py)
    held = [r for r in regions if cv2.pointPolygonTest(r.contour, (float(px), float(py)), False) >= 0]
    if not held:
        return
    target = held[0]
    out = join.join_in_line(target, regions, one_axis, 1e9, (140, 140))
    if out is target:
        return
    bx, by, bw, bh = out.bbox
    assert bx >= 0 and by >= 0 and bx + bw <= 140 and by + bh <= 140
    assert out.contour[..., 0].min() >= 0 and out.contour[..., 1].min() >= 0
    assert out.contour[..., 0].max() < 140 and out.contour[..., 1].max() < 140
    own, joined = steps.contour_roi(target), np.zeros((140, 140), np.uint8)
    cv2.drawContours(joined, [out.contour], -1, 255, cv2.FILLED)
    tx, ty, tw, th = target.bbox
    assert cv2.countNonZero(cv2.bitwise_and(own, cv2.bitwise_not(joined[ty:ty + th, tx:tx + tw]))) == 0
