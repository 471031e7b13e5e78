"""A thin tool at the centre against a thicker object (fastorient.vision.thin; masks and
synthetic frames)."""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient import FastOrient
from fastorient.vision import steps, thin
from fastorient.vision.axial import axial_difference
from fastorient.vision.parts import _line_up
from fastorient.vision.synthetic import ObjectSpec, make_background, mask_orientation, render

IMPROVED = FastOrient()
SIZE = (320, 240)  # (width, height) of the mask images; the centre is (159.5, 119.5)


def _bar(mask, p, q, width):
    cv2.line(mask, tuple(int(v) for v in p), tuple(int(v) for v in q), 255, width)
    return mask


def _box_and_tool(angle_deg=40.0, width=8):
    """A box left of the centre and a thin tool from its right side through the centre."""
    box = np.zeros(SIZE[::-1], np.uint8)
    box[70:170, 20:130] = 255
    tool = np.zeros_like(box)
    a = math.radians(angle_deg)
    start = np.array([128.0, 125.0])
    _bar(tool, start, start + 170 * np.array([math.cos(a), -math.sin(a)]), width)
    return box, tool


def _region(mask):
    return max(steps.contour_regions(mask, 10), key=lambda r: r.area)


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


def _filled(region, shape):
    out = np.zeros(shape, np.uint8)
    cv2.drawContours(out, [region.contour], -1, 255, cv2.FILLED)
    return out > 0


@pytest.mark.parametrize("angle", [20.0, 40.0, 60.0])
def test_the_tool_at_the_centre_is_cut_from_the_box(angle):
    box, tool = _box_and_tool(angle)
    union = _region(cv2.bitwise_or(box, tool))
    # the tool passes through the centre
    cx, cy = 159, 119
    ys, xs = np.nonzero(tool)
    assert np.hypot(xs - cx, ys - cy).min() < 25
    part = thin.thin_part(union, 30, SIZE, _line_up)
    assert part is not union
    assert _iou(_filled(part, box.shape), tool > 0) > 0.7
    assert (_filled(part, box.shape) & (box > 0)).sum() < 0.1 * part.area


@pytest.mark.parametrize("angle", [20.0, 40.0, 60.0])
def test_the_box_at_the_centre_is_found_without_the_tool(angle):
    # the same objects moved so that the box holds the centre: the box, not the union
    box, tool = _box_and_tool(angle)
    shift = np.float32([[1, 0, 80], [0, 1, 0]])
    box, tool = (cv2.warpAffine(m, shift, SIZE, flags=cv2.INTER_NEAREST) for m in (box, tool))
    union = _region(cv2.bitwise_or(box, tool))
    assert box[119, 159]
    part = _filled(thin.thin_part(union, 30, SIZE, _line_up), box.shape)
    assert _iou(part, box > 0) > 0.95
    assert (part & (tool > 0) & (box == 0)).sum() < 0.05 * (tool > 0).sum()


def test_a_handle_in_line_with_the_box_at_the_centre_stays_on():
    # a thin part along the thick one's axis past its end is its handle or shaft: one object
    mask = np.zeros(SIZE[::-1], np.uint8)
    mask[100:140, 110:190] = 255                  # the thick part over the centre
    _bar(mask, (189, 120), (300, 120), 8)         # a shaft out of its right end, in line
    union = _region(mask)
    assert thin.thin_part(union, 30, SIZE, _line_up) is union


def test_a_bar_with_a_bulge_smaller_than_an_object_is_left_as_it_is():
    # the thick part (a disc on a bar, at the centre) is under min_area: nothing to keep apart
    mask = np.zeros(SIZE[::-1], np.uint8)
    _bar(mask, (40, 120), (280, 120), 8)
    cv2.circle(mask, (159, 119), 9, 255, -1)
    union = _region(mask)
    assert thin.thin_part(union, 300, SIZE, _line_up) is union


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 319), st.integers(0, 239), st.integers(1, 40),
                          st.booleans()), min_size=1, max_size=6),
       st.integers(0, 319), st.integers(0, 239), st.integers(5, 600))
def test_any_union_of_boxes_and_bars_gives_a_part_of_it(shapes, cx, cy, min_area):
    # never raises, and what it gives is (within the opening's one-pixel rounding) inside
    mask = np.zeros(SIZE[::-1], np.uint8)
    for i, (x, y, r, bar) in enumerate(shapes):
        if bar:
            _bar(mask, (x, y), ((x + 7 * r) % 320, (y + 3 * r * (i + 1)) % 240), max(1, r // 5))
        else:
            cv2.rectangle(mask, (x, y), (x + r, y + r), 255, -1)
    found = steps.contour_regions(mask, min_area)
    if not found:
        return
    union = max(found, key=lambda r: r.area)
    part = thin.thin_part(union, min_area, (2 * cx + 1, 2 * cy + 1), _line_up)
    inside = _filled(union, mask.shape)
    assert part.area <= union.area
    assert (_filled(part, mask.shape) & ~inside).sum() <= 0.02 * max(part.area, 1) + 4


def test_a_side_face_along_a_box_is_not_a_tool():
    """A box's lit top and its side face, with a dark slit between them: the face lies along the
    top's whole side."""
    mask = np.zeros(SIZE[::-1], np.uint8)
    mask[60:112, 40:280] = 255
    mask[112:114, 45:275] = 0   # the slit, open at neither end
    mask[114:124, 40:280] = 255
    union = _region(mask)
    centre = (SIZE[0], 2 * 118 + 1)  # an image whose centre is on the face
    assert thin.thin_part(union, 30, centre, _line_up) is union


def test_a_spoon_handle_and_bowl_line_up():
    mask = np.zeros(SIZE[::-1], np.uint8)
    cv2.circle(mask, (60, 120), 45, 255, -1)
    _bar(mask, (100, 120), (300, 120), 10)
    union = _region(mask)
    assert thin.thin_part(union, 30, SIZE, _line_up) is union


def test_scissors_blades_and_their_two_rings_are_one_object():
    """Steel scissors: neither ring lies on the blades' axis, but the pair does."""
    mask = np.zeros(SIZE[::-1], np.uint8)
    for dy in (-26, 26):
        cv2.circle(mask, (60, 120 + dy), 24, 255, -1)
    pts = np.array([[70, 115], [300, 117], [300, 123], [70, 125]], np.int32)
    cv2.fillConvexPoly(mask, pts, 255)
    union = _region(mask)
    assert thin.thin_part(union, 30, SIZE, _line_up) is union


def test_the_thickness_at_a_bar_s_outline_is_its_half_width():
    mask = np.zeros(SIZE[::-1], np.uint8)
    mask[100:113, 40:280] = 255   # 13 px wide
    depth = cv2.distanceTransform(cv2.copyMakeBorder(mask, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0),
                                  cv2.DIST_L2, 3)[1:-1, 1:-1]
    middle = thin.local_thickness(depth, 160, 106)
    assert 6.0 <= middle <= 7.5
    assert thin.local_thickness(depth, 160, 100) == pytest.approx(middle, abs=0.5)   # on the outline


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 79), st.integers(0, 59), st.integers(2, 20)), min_size=1,
                max_size=6), st.integers(0, 79), st.integers(0, 59))
def test_the_thickness_is_between_the_pixel_s_own_depth_and_the_deepest(discs, px, py):
    mask = np.zeros((60, 80), np.uint8)
    for x, y, r in discs:
        cv2.circle(mask, (x, y), r, 255, -1)
    depth = cv2.distanceTransform(mask, cv2.DIST_L2, 3)
    if not mask[py, px]:
        return
    t = thin.local_thickness(depth, px, py)
    assert depth[py, px] - 1e-6 <= t <= depth.max() + 1e-6


def test_a_tool_between_two_boxes_is_cut_from_both():
    """Two boxes touch the tool's sides with a corner: their joint centroid lies on the tool's
    axis, but beside it, not past an end."""
    mask = np.zeros(SIZE[::-1], np.uint8)
    _bar(mask, (40, 120), (300, 120), 8)
    for (cx, cy), tip in (((120, 88), (120, 116)), ((200, 152), (200, 124))):
        d = abs(tip[1] - cy)   # a square on its corner, the corner on the tool's side
        cv2.fillConvexPoly(mask, np.array([[cx, cy - d], [cx + d, cy], [cx, cy + d], [cx - d, cy]], np.int32), 255)
    union = _region(mask)
    part = thin.thin_part(union, 30, SIZE, _line_up)
    assert part is not union
    tool = _bar(np.zeros_like(mask), (40, 120), (300, 120), 8) > 0
    assert _iou(_filled(part, mask.shape), tool) > 0.7


def test_at_the_junction_the_centroids_decide():
    """The centre just inside the box's edge, where the tool meets it: the tool's centroid is
    the nearer, so the tool is the target; moved to the box's side, the box is (without the
    tool)."""
    mask = np.zeros(SIZE[::-1], np.uint8)
    mask[40:140, 20:150] = 255   # its centroid off the tool's axis: no spoon's bowl
    _bar(mask, (150, 120), (250, 120), 8)
    union = _region(mask)
    near_tool = (2 * 148 + 1, 2 * 119 + 1)   # image sizes whose centre is (148, 119)
    part = thin.thin_part(union, 30, near_tool, _line_up)
    assert part is not union and part.centroid[0] > 150
    near_box = (2 * 120 + 1, 2 * 119 + 1)
    box = thin.thin_part(union, 30, near_box, _line_up)
    x, _, w, _ = box.bbox
    assert x + w <= 151 and box.area > 0.9 * 100 * 130


def test_an_l_bracket_s_arm_is_not_a_tool():
    """Arms of one width: one object, whichever arm the centre is on."""
    mask = np.zeros(SIZE[::-1], np.uint8)
    mask[40:200, 100:130] = 255    # the upright arm, 30 wide
    mask[170:200, 100:300] = 255   # the foot, 30 wide
    union = _region(mask)
    for centre in ((115, 80), (250, 185)):
        size = (2 * centre[0] + 1, 2 * centre[1] + 1)
        assert thin.thin_part(union, 30, size, _line_up) is union


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 319), st.integers(0, 239)), min_size=3, max_size=12),
       st.integers(0, 319), st.integers(0, 239))
def test_one_convex_object_is_never_cut(points, cx, cy):
    mask = np.zeros(SIZE[::-1], np.uint8)
    hull = cv2.convexHull(np.array(points, np.int32))
    cv2.fillConvexPoly(mask, hull, 255)
    found = steps.contour_regions(mask, 50)
    if not found:
        return
    union = max(found, key=lambda r: r.area)
    assert thin.thin_part(union, 50, (2 * cx + 1, 2 * cy + 1), _line_up) is union


@pytest.mark.parametrize("seed", range(4))
def test_a_gray_toothbrush_against_a_box_is_found(seed):
    """The gray toothbrush at the centre against a box of nearly its gray: one colour, and the
    outline pinches in on one side only."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0.3, 0.9)
    gray = (128, 130, 132)
    brush = ObjectSpec("toothbrush", (320, 240), angle, [(np.array(
        [[-70, -7], [130, -7], [130, 7], [-70, 7]], float), gray)])
    # the box's right side against the brush's end (u = -70)
    start = (320 - 70 * math.cos(angle), 240 + 70 * math.sin(angle))
    box = ObjectSpec("box", (start[0] + 3 - 90, start[1] + rng.uniform(-30, 30)), 0.0,
                     [(np.array([[-90, -70], [90, -70], [90, 70], [-90, 70]], float), (138, 138, 140))])
    rgb, masks = render([brush, box], make_background(("white", "beige")[seed % 2], rng), rng)
    assert (cv2.dilate(masks[0].astype(np.uint8), np.ones((5, 5), np.uint8)) & masks[1]).any()
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found
    assert abs(math.degrees(axial_difference(det.object_angle, truth))) <= 10
    assert _iou(det.mask, masks[0]) > 0.6
