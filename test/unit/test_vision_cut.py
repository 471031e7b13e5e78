"""Touching objects of one colour, cut by their outline (fastorient.vision.cut; synthetic frames)."""
import math

import cv2
import numpy as np
import pytest

from fastorient import FastOrient
from fastorient.vision import cut, steps
from fastorient.vision.axial import axial_difference
from fastorient.vision.parts import _line_up, one_axis
from fastorient.vision.synthetic import ObjectSpec, make_background, mask_orientation, render

IMPROVED = FastOrient()
GRAY, BLACK = (120, 122, 125), (25, 25, 28)


def _rect(u0, u1, v0, v1):
    return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)


def _error_deg(det, truth):
    return abs(math.degrees(axial_difference(det.object_angle, truth)))


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


def _touching(angle, turn, colour, offset_along=0.0):
    """A bar at the centre and a wider box of the same colour pressed against its side."""
    across = np.array([math.sin(angle), math.cos(angle)])
    along = np.array([math.cos(angle), -math.sin(angle)])
    w1, w2, l2 = 40.0, 90.0, 150.0
    offset = w1 / 2 + abs(w2 / 2 * math.cos(turn)) + abs(l2 / 2 * math.sin(turn)) - 4
    centre = np.array([320.0, 240.0])
    bar = ObjectSpec("bar", tuple(centre), angle, [(_rect(-120, 120, -w1 / 2, w1 / 2), colour)])
    box = ObjectSpec("box", tuple(centre + across * offset + along * offset_along), angle + turn,
                     [(_rect(-l2 / 2, l2 / 2, -w2 / 2, w2 / 2), colour)])
    return [bar, box]


@pytest.mark.parametrize("seed", range(6))
def test_touching_objects_of_one_colour_give_the_one_at_the_centre(seed):
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-1.5, 1.5)
    turn = rng.choice([-1, 1]) * rng.uniform(0.5, 1.2)
    colour = (GRAY, BLACK)[seed % 2]
    rgb, masks = render(_touching(angle, turn, colour, rng.uniform(-40, 40)),
                        make_background(("white", "beige")[seed % 2], rng), rng)
    assert (masks[0] & np.roll(masks[1], 4, axis=0)).any() or (masks[0] & np.roll(masks[1], -4, axis=0)).any() \
        or (masks[0] & np.roll(masks[1], 4, axis=1)).any() or (masks[0] & np.roll(masks[1], -4, axis=1)).any()
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found and _error_deg(det, truth) <= 10
    assert (det.mask & masks[1]).sum() < 0.2 * det.mask.sum()
    assert _iou(det.mask, masks[0]) > 0.6


@pytest.mark.parametrize("angle", [-0.9, 0.4, 1.4])
def test_a_one_coloured_tool_that_pinches_in_is_not_cut(angle):
    """A handle and a shaft of one gray pinch in where they meet, but they line up: one object."""
    rng = np.random.default_rng(5)
    spec = ObjectSpec("screwdriver", (320, 240), angle, [
        (_rect(-140, -20, -22, 22), GRAY), (_rect(-20, 150, -7, 7), GRAY)])
    rgb, masks = render([spec], make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    truth, _ = mask_orientation(masks[0])
    assert det.found and _error_deg(det, truth) <= 10
    assert _iou(det.mask, masks[0]) > 0.8


@pytest.mark.parametrize("angle", [-1.2, 0.0, 0.8])
def test_a_banana_is_one_object(angle):
    """A curved object is concave, with one deep defect: nothing to cut."""
    rng = np.random.default_rng(7)
    t = np.linspace(-1.0, 1.0, 30)
    outer = np.stack([170 * np.sin(t), -170 * np.cos(t) + 150], 1)
    inner = np.stack([130 * np.sin(t[::-1]), -130 * np.cos(t[::-1]) + 150], 1)
    spec = ObjectSpec("banana", (320, 240), angle, [(np.vstack([outer, inner]), (200, 180, 40))])
    rgb, masks = render([spec], make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    assert det.found and _iou(det.mask, masks[0]) > 0.8


def test_three_touching_objects_are_cut_twice():
    rng = np.random.default_rng(3)
    specs = _touching(0.3, 1.0, GRAY)
    # a third object against the box's far end
    specs.append(ObjectSpec("block", (320 + 150 * math.sin(0.3) + 10, 240 + 150 * math.cos(0.3) + 60), -0.6,
                            [(_rect(-45, 45, -30, 30), GRAY)]))
    rgb, masks = render(specs, make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    truth, _ = mask_orientation(masks[0])
    assert det.found and _error_deg(det, truth) <= 10
    assert _iou(det.mask, masks[0]) > 0.6


def test_a_convex_region_is_returned_as_it_is():
    mask = np.zeros((120, 160), np.uint8)
    mask[30:90, 40:120] = 255
    region = steps.contour_regions(mask, 10)[0]
    assert cut.cut_touching(region, 10, (160, 120), _line_up) is region


#: A black scissors' outline at the working scale (213x160), from a render of the tuning pool
#: (approximated by a polygon): the blades, and two rings past their end, the lower one touching
#: them at a point.
_SCISSORS = [[149, 40], [143, 35], [136, 34], [131, 36], [126, 42], [125, 52], [127, 57], [132, 61],
             [136, 61], [140, 64], [139, 69], [136, 73], [132, 73], [126, 67], [125, 64], [120, 66],
             [106, 76], [65, 100], [64, 103], [69, 113], [72, 114], [127, 80], [136, 73], [146, 83],
             [156, 84], [160, 82], [165, 76], [166, 68], [159, 58], [156, 58], [151, 54], [152, 48]]


def test_a_cut_that_parts_one_ring_off_scissors_is_not_made():
    """The blades and the two rings line up, so the cut between them is not made; a cut between
    one ring and both the blades and the other ring leaves three parts, and is not made either
    (it was, when only the two largest parts were compared)."""
    mask = np.zeros((160, 213), np.uint8)
    cv2.fillPoly(mask, [np.array(_SCISSORS, np.int32)], 255)
    region = max(steps.contour_regions(mask, 10), key=lambda r: r.area)
    assert cut.cut_touching(region, 50, (213, 160), one_axis) is region
