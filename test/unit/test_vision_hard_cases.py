"""Improved mode on the hard cases of issue 14: gray parts, targets reaching the border, touching
objects (synthetic frames, no simulator)."""
import math

import cv2
import numpy as np
import pytest

from fastorient import FastOrient
from fastorient.vision import foreground, parts, steps, target
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import ObjectSpec, make_background, mask_orientation, render
from fastorient.vision.tables import smooth_noise

IMPROVED = FastOrient()


def _rect(u0, u1, v0, v1):
    return np.array([[u0, v0], [u1, v0], [u1, v1], [u0, v1]], float)


def _ellipse(a, b, du=0.0, dv=0.0, n=40):
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([du + a * np.cos(t), dv + b * np.sin(t)], 1)


def _gray_board(rng, level):
    board = np.broadcast_to(np.array([level, level, level], np.float32), (480, 640, 3)).copy()
    return board


def _error_deg(det, truth):
    return abs(math.degrees(axial_difference(det.object_angle, truth)))


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("blade", [0.65, 1.25])   # darker, brighter than the board
def test_scissors_keep_their_gray_blades(seed, blade):
    """Red rings and steel blades: the blades (in the board's shadow or highlight band) are part
    of the object, not its shadow; the old rule found the rings only, 66-82 degrees off."""
    rng = np.random.default_rng(seed)
    g = 150.0
    s, angle = 260.0, rng.uniform(-1.5, 1.5)
    steel = (int(g * blade),) * 3
    red = (200, 40, 40)
    spec = ObjectSpec("scissors", (320, 240), angle, [
        (_ellipse(s * .1, s * .08, du=-s * .38, dv=-s * .07), red),
        (_ellipse(s * .1, s * .08, du=-s * .38, dv=s * .07), red),
        (_ellipse(s * .05, s * .04, du=-s * .38, dv=-s * .07), None),
        (_ellipse(s * .05, s * .04, du=-s * .38, dv=s * .07), None),
        (np.array([[-s * .28, -s * .05], [s * .5, -s * .01], [s * .5, s * .01], [-s * .28, s * .05]]),
         steel)], shadow=0.3, shadow_offset=(8.0, 6.0))
    rgb, masks = render([spec], _gray_board(rng, g), rng, noise=2.0)
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found
    assert _error_deg(det, truth) <= 10
    assert _iou(det.mask, masks[0]) >= 0.5


def test_a_cast_shadow_is_still_left_out():
    rng = np.random.default_rng(7)
    spec = ObjectSpec("bar", (320, 240), 0.4, [(_rect(-120, 120, -25, 25), (40, 90, 200))],
                      shadow=0.4, shadow_offset=(14.0, 10.0))
    rgb, masks = render([spec], make_background("beige", rng), rng, noise=2.0)
    det = IMPROVED.detect(rgb)
    assert det.found
    extra = det.mask & ~masks[0]
    assert extra.sum() < 0.08 * masks[0].sum()


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4, 5])
def test_a_target_crossing_the_border_is_found(seed):
    """A long cylinder across the view (a rolling pin, a bottle on its side, shaded across its
    width): the border model samples it, yet it is not background."""
    rng = np.random.default_rng(seed)
    length, width = rng.uniform(700, 900), rng.uniform(90, 150)
    angle = rng.uniform(-1.4, 1.4)
    colour = rng.integers(60, 220, 3)
    stripes = [(_rect(-length / 2, length / 2, -width * f / 2, width * f / 2),
                tuple(int(c * shade) for c in colour))
               for f, shade in ((1.0, 0.55), (0.75, 0.75), (0.45, 0.9), (0.2, 1.0))]
    spec = ObjectSpec("bar", (320, 240), angle, stripes)
    rgb, masks = render([spec], make_background(("beige", "white", "wood")[seed % 3], rng), rng)
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found and _error_deg(det, truth) <= 10
    # the mask: the whole cylinder, or (when the colour mask already finds its highlight stripe
    # near the centre, which then wins) the stripes along its axis
    assert det.mask[masks[0]].sum() >= 0.9 * det.mask.sum()


@pytest.mark.parametrize("cover", [0.7, 0.8, 0.94, 0.96])
def test_an_object_between_two_strips_of_table_is_found_with_its_area(cover):
    """An object of one colour between two strips of a dark table, up to 96% of the view (under
    target.LARGE_AREA_FRACTION): its colour reaches the border, yet it is the target."""
    rng = np.random.default_rng(3)
    rgb = np.full((480, 640, 3), (170, 160, 150), np.float64)
    strip = int(round((1 - cover) * 640 / 2))
    rgb[:, :strip] = rgb[:, 640 - strip:] = (70, 64, 58)
    rgb = np.clip(rgb + rng.normal(0, 3, rgb.shape), 0, 255).astype(np.uint8)
    det = IMPROVED.detect(rgb)
    assert det.found and det.area / (480 * 640) == pytest.approx(cover, abs=0.01)


def test_a_flat_mat_under_an_empty_centre_is_table():
    """The desk's black mat reaches the border and lies under the centre, but it is flat and
    evenly lit: it stays background (nothing found), as an empty desk must be."""
    rng = np.random.default_rng(3)
    rgb, _ = render([], make_background("desk", rng), rng, noise=2.0)
    work, _ = IMPROVED._working_image(rgb)
    from fastorient.vision import steps
    models = steps.background_models(work, IMPROVED.params)
    kept, dropped = foreground.drop_target_colours(work, models)
    assert len(models) >= 2 and not dropped and len(kept) == len(models)
    assert not IMPROVED.detect(rgb).found


@pytest.mark.parametrize("seed", range(6))
def test_touching_objects_of_two_colours_give_the_one_nearest_the_centre(seed):
    rng = np.random.default_rng(seed)
    a1 = rng.uniform(-1.5, 1.5)
    a2 = a1 + rng.choice([-1, 1]) * rng.uniform(0.7, 1.4)
    c1, c2 = ((200, 40, 40), (230, 200, 40), (40, 90, 200), (30, 150, 60))[seed % 4], (140, 50, 160)
    w1, w2, l2 = 50.0, 60.0, 220.0
    across = np.array([math.sin(a1), math.cos(a1)])
    offset = w1 / 2 + abs(w2 / 2 * math.cos(a2 - a1)) + abs(l2 / 2 * math.sin(a2 - a1)) * 0.8
    centre = np.array([320.0, 240.0])
    s1 = ObjectSpec("bar", tuple(centre), a1, [(_rect(-130, 130, -w1 / 2, w1 / 2), c1)])
    s2 = ObjectSpec("bar", tuple(centre + across * offset), a2,
                    [(_rect(-l2 / 2, l2 / 2, -w2 / 2, w2 / 2), c2)])
    rgb, masks = render([s1, s2], make_background("white", rng), rng)
    assert (masks[0] & np.roll(masks[1], 3, axis=0)).any() or (masks[0] & np.roll(masks[1], -3, axis=0)).any()
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found and _error_deg(det, truth) <= 10
    assert (det.mask & masks[1]).sum() < 0.2 * det.mask.sum()


@pytest.mark.parametrize("angle", [-1.0, 0.2, 1.3])
def test_a_two_coloured_tool_is_not_split(angle):
    """A screwdriver's red handle and steel shaft line up: one object."""
    rng = np.random.default_rng(11)
    spec = ObjectSpec("screwdriver", (320, 240), angle, [
        (_rect(-140, -20, -18, 18), (200, 40, 40)), (_rect(-20, 140, -6, 6), (90, 90, 95))])
    rgb, masks = render([spec], make_background("beige", rng), rng)
    det = IMPROVED.detect(rgb)
    truth, _ = mask_orientation(masks[0])
    assert det.found and _error_deg(det, truth) <= 10
    assert det.mask[masks[0]].mean() > 0.8


def test_split_touching_leaves_one_coloured_regions_alone():
    rng = np.random.default_rng(2)
    spec = ObjectSpec("bar", (320, 240), 0.3, [(_rect(-150, 150, -30, 30), (40, 90, 200))],
                      highlight=0.6)
    rgb, masks = render([spec], make_background("white", rng), rng)
    det = IMPROVED.detect(rgb)
    assert det.found and _iou(det.mask, masks[0]) > 0.85
    assert parts.MIN_CHROMA_DISTANCE > 0



@pytest.mark.parametrize("seed", range(3))
def test_the_region_over_the_centre_is_tried_before_a_nearer_centroid(seed):
    # working scale: a long bar from the centre to the right edge and a small square beside the
    # centre, both standing out; the square's centroid is the nearer, the bar covers the centre
    rng = np.random.default_rng(seed)
    work = np.clip(np.full((160, 213, 3), 150.0) + rng.normal(0, 2.0, (160, 213, 3)), 0, 255)
    work = work.astype(np.uint8)
    bar, square = np.zeros((160, 213), np.uint8), np.zeros((160, 213), np.uint8)
    cv2.rectangle(bar, (96, 74), (212, 85), 255, -1)
    cv2.rectangle(square, (90, 95), (105, 110), 255, -1)
    work[bar > 0], work[square > 0] = (200, 40, 40), (40, 60, 200)
    regions = [steps.contour_regions(m)[0] for m in (square, bar)]
    size = (213, 160)
    assert math.dist(regions[0].centroid, (106, 79.5)) < math.dist(regions[1].centroid, (106, 79.5))
    assert target.nearest_standing_out(work, regions, size, work, 1.0) is regions[1]
    assert steps.select_target(regions, size) is regions[0]   # paper mode: the centroid


@pytest.mark.parametrize("seed", range(4))
def test_a_target_of_the_colour_of_clutter_at_the_border_is_found(seed):
    """A light box at the centre of a dark table, a light object of its colour cut by the image
    border and a small red one in a corner: the border model takes the light colour for a second
    table colour, and the red object is then the only one found (the edge cue is not asked).
    The light colour is under the centre and the main one is not, so it is the target's and is
    left out: the box is found, not the clutter."""
    rng = np.random.default_rng(seed)
    table = np.broadcast_to(np.array([40, 40, 43], np.float32), (480, 640, 3)).copy()
    table *= (1 + 0.05 * rng.standard_normal((480, 640, 1))).astype(np.float32)
    light = tuple(int(v) for v in rng.integers(205, 235, 3))
    angle = rng.uniform(-1.5, 1.5)
    box = ObjectSpec("box", (320 + rng.uniform(-20, 20), 240 + rng.uniform(-20, 20)), angle,
                     [(_rect(-110, 110, -60, 60), light)])
    clutter = ObjectSpec("clutter", (0.0, rng.uniform(200, 280)), rng.uniform(-0.3, 0.3),
                         [(_rect(-70, 70, -150, 150), light)])
    red = ObjectSpec("red", (640.0, 0.0), rng.uniform(0, 1.5), [(_rect(-60, 60, -40, 40), (200, 40, 40))])
    rgb, masks = render([box, clutter, red], table, rng, noise=2.0)
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found
    assert _iou(det.mask, masks[0]) >= 0.5
    assert _error_deg(det, truth) <= 10


@pytest.mark.parametrize("seed", range(4))
def test_a_dark_box_at_the_centre_is_found_over_clutter_in_a_corner(seed):
    """A black box at the centre of a dark, grainy table is in the table's shadow band, so the
    colour cues find only a red object in a corner. The learned cue finds the box at the
    centre, apart from the red object and sure of it, and that is the target."""
    rng = np.random.default_rng(seed)
    table = np.broadcast_to(np.array([50, 50, 50], np.float32), (480, 640, 3)).copy()
    table *= (1 + 0.3 * smooth_noise(rng, (480, 640), 6))[..., None]
    angle = rng.uniform(-1.5, 1.5)
    box = ObjectSpec("box", (320 + rng.uniform(-15, 15), 240 + rng.uniform(-15, 15)), angle,
                     [(_rect(-100, 100, -45, 45), (20, 20, 20))])
    red = ObjectSpec("red", (640.0, 0.0), rng.uniform(0, 1.5), [(_rect(-70, 70, -50, 50), (200, 40, 40))])
    rgb, masks = render([box, red], table, rng, noise=2.0)
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found
    assert _iou(det.mask, masks[0]) >= 0.5
    assert _error_deg(det, truth) <= 10


def _two_colour_case(rings):
    """Working scale, a gray table: blue blades from the centre to the right, and red at their
    left end: two rings either side of the blades' axis (scissors, one object), or two boxes
    either side of the blades' middle (two objects against a tool)."""
    rng = np.random.default_rng(0)
    work = np.clip(rng.normal(130, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    red = np.zeros((160, 213), np.uint8)
    if rings:
        for dy in (-13, 13):
            cv2.circle(red, (100, 80 + dy), 12, 255, -1)
        blades = np.array([[106, 76], [205, 78], [205, 82], [106, 84]], np.int32)
    else:
        red[52:75, 120:160] = 255
        red[85:108, 120:160] = 255
        blades = np.array([[96, 76], [200, 76], [200, 84], [96, 84]], np.int32)
    blue = np.zeros_like(red)
    cv2.fillConvexPoly(blue, blades, 255)
    blue[red > 0] = 0
    work[red > 0], work[blue > 0] = (200, 40, 40), (40, 60, 200)
    union = max(steps.contour_regions(cv2.bitwise_or(red, blue), 30), key=lambda r: r.area)
    return work, union


@pytest.mark.parametrize("rings", [True, False])
def test_two_rings_beyond_the_blades_end_are_one_object(monkeypatch, rings):
    """Neither ring alone lies on the blades' axis, but the two together lie past their end:
    one object, not split by colour. Two boxes beside the blades' middle are still split off."""
    work, union = _two_colour_case(rings)
    assert parts._split_by_colour(work, union, 30, 3) is not None
    out = parts.split_touching(work, union, 30, (213, 160), 3)
    assert (out is union) == rings
    monkeypatch.setattr(parts, "_wholes_end_to_end", lambda a, b: False)
    assert parts.split_touching(work, union, 30, (213, 160), 3) is not union


@pytest.mark.parametrize("seed", range(3))
def test_three_touching_objects_of_three_colours_give_the_one_at_the_centre(monkeypatch, seed):
    """An orange box, a magenta bar at the centre and a blue box in a row (the held-out
    ``touching`` scenes have such rows): the two colours of the first split are the box and
    the other two, and the bar is found only when that part is split again."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(1.2, 1.9)
    across = np.array([math.sin(angle), math.cos(angle)])
    centre = np.array([320.0, 240.0])
    bar = ObjectSpec("bar", tuple(centre), angle, [(_rect(-130, 130, -18, 18), (150, 30, 110))])
    reach = 18 + 60 * math.cos(0.5) + 90 * math.sin(0.5) - 3   # the boxes touch the bar
    boxes = [ObjectSpec("box", tuple(centre + side * across * reach), angle + 0.5 * side,
                        [(_rect(-90, 90, -60, 60), colour)])
             for side, colour in ((-1, (230, 140, 30)), (1, (40, 90, 200)))]
    rgb, masks = render([bar] + boxes, make_background("white", rng), rng)
    truth, _ = mask_orientation(masks[0])
    det = IMPROVED.detect(rgb)
    assert det.found and _error_deg(det, truth) <= 10 and _iou(det.mask, masks[0]) > 0.6
    monkeypatch.setattr(parts, "MAX_SPLITS", 1)
    det = IMPROVED.detect(rgb)
    assert not (det.found and _iou(det.mask, masks[0]) > 0.6)


def _bar_region(centre, angle, length, width):
    mask = np.zeros((160, 213), np.uint8)
    box = cv2.boxPoints(((float(centre[0]), float(centre[1])), (length, width),
                         -math.degrees(angle)))
    cv2.fillConvexPoly(mask, np.round(box).astype(np.int32), 255)
    return max(steps.contour_regions(mask, 5), key=lambda r: r.area)


def test_a_handle_and_a_thin_shaft_a_few_degrees_apart_lie_along_one_axis():
    """The teleop scene's red tool: a partly found shaft, 3 px wide, from the handle's end but
    6 degrees off its axis, misses the handle's centroid by more than its own width
    (``_line_up``), yet the two lie along one axis; two bars side by side do not."""
    turn = math.radians(6)
    handle = _bar_region((60, 80), 0.0, 80, 24)
    shaft = _bar_region((100 + 30 * math.cos(turn), 80 - 30 * math.sin(turn)), turn, 60, 3)
    assert not parts._line_up(handle, shaft)
    assert parts.one_axis(handle, shaft)
    beside = _bar_region((60, 110), 0.0, 80, 24)
    assert not parts.one_axis(handle, beside)
