"""FastOrient.detect / estimate: the public API on synthetic scenes with ground truth."""
import math
import zlib

import numpy as np
import pytest

from fastorient import Detection, Estimate, FastOrient, Params
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import ObjectSpec, make_background, random_scene, render, shape_parts

D = math.radians
IMPROVED = FastOrient()
PAPER = FastOrient(Params(mode="paper"))


def err_deg(det, scene):
    return abs(math.degrees(axial_difference(det.object_angle, scene.target_angle)))


def iou(det, scene):
    truth = scene.target_object.mask
    return (det.mask & truth).sum() / max(1, (det.mask | truth).sum())


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize("bad, words", [
    ([[1, 2, 3]], "numpy array"),
    (np.zeros((48, 64, 3), np.float32), "uint8"),
    (np.zeros((48, 64), np.uint8), "HxWx3"),
    (np.zeros((48, 64, 3, 1), np.uint8), "HxWx3"),
    (np.zeros((48, 64, 4), np.uint8), "BGRA"),
    (np.zeros((48, 64, 1), np.uint8), "3 channels"),
    (np.zeros((0, 0, 3), np.uint8), "non-empty"),
    (np.zeros((48, 0, 3), np.uint8), "non-empty"),
    (None, "numpy array"),
])
@pytest.mark.parametrize("fo", [IMPROVED, PAPER], ids=["improved", "paper"])
def test_bad_input_raises_value_error_saying_what_was_expected(fo, bad, words):
    with pytest.raises(ValueError, match=words):
        fo.detect(bad)
    with pytest.raises(ValueError):
        fo.estimate([np.zeros((48, 64, 3), np.uint8), bad])


def test_bad_construction_and_estimate_arguments():
    with pytest.raises(ValueError, match="Params"):
        FastOrient(params={"mode": "paper"})
    with pytest.raises(ValueError, match="single image"):
        IMPROVED.estimate(np.zeros((48, 64, 3), np.uint8))
    with pytest.raises(ValueError, match="iterable"):
        IMPROVED.estimate(42)


# ----------------------------------------------------------------- empty scenes
@pytest.mark.parametrize("background", ["beige", "white", "dark", "wood", "desk"])
@pytest.mark.parametrize("fo", [IMPROVED, PAPER], ids=["improved", "paper"])
def test_empty_scene_is_not_found(fo, background):
    rng = np.random.default_rng(3)
    rgb, _ = render([], make_background(background, rng), rng, noise=2.0)
    det = fo.detect(rgb)
    if fo is IMPROVED:  # the paper's Otsu always splits something off, even an empty table
        assert not det.found
    if not det.found:
        assert det.mask.shape == rgb.shape[:2] and det.mask.dtype == bool and not det.mask.any()
        assert det.area == 0 and math.isnan(det.object_angle) and math.isnan(det.gripper_angle)


@pytest.mark.parametrize("value", [0, 128, 255])
def test_uniform_frames_are_not_found(value):
    # (paper mode: Otsu of a constant channel is 0, so the whole frame becomes the "object")
    assert not IMPROVED.detect(np.full((480, 640, 3), value, np.uint8)).found
    assert not IMPROVED.detect(np.zeros((32, 32, 3), np.uint8)).found


@pytest.mark.parametrize("shape", [(5, 7), (4, 61), (31, 640), (480, 31), (1, 1)])
@pytest.mark.parametrize("fo", [IMPROVED, PAPER], ids=["improved", "paper"])
def test_frames_below_the_minimum_size_are_rejected(fo, shape):
    frame = np.random.default_rng(0).integers(0, 256, shape + (3,), dtype=np.uint8)
    with pytest.raises(ValueError, match="too small.*at least 32x32"):
        fo.detect(frame)
    with pytest.raises(ValueError, match="too small"):
        fo.estimate([frame])


# ----------------------------------------------------------------- synthetic scenes
CASES = []
for bg in ("beige", "white", "dark", "desk", "wood", "cluttered"):
    for kind, angle in (("ellipse", -70), ("rectangle", 20), ("banana", 55), ("pen", -15),
                        ("mug", 80)):
        CASES.append((bg, kind, angle))
TOLERANCE = {"ellipse": 3, "rectangle": 3, "pen": 3, "banana": 5, "mug": 8}


@pytest.mark.parametrize("bg, kind, angle", CASES)
def test_known_angles_on_every_background(bg, kind, angle):
    scene = random_scene(zlib.crc32(f"{bg}-{kind}".encode()) % 1000, background=bg, kind=kind,
                         angle=D(angle),
                         shadow=True, highlight=False, grayscale=False)
    det = IMPROVED.detect(scene.rgb)
    assert det.found, scene.notes
    assert err_deg(det, scene) <= TOLERANCE[kind], scene.notes
    assert iou(det, scene) > 0.85, scene.notes
    if kind != "mug":  # drawn angle == moment angle for the symmetric shapes
        assert abs(math.degrees(axial_difference(scene.target_angle, D(angle)))) < 1.0


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("condition", ["shadow", "highlight", "grayscale", "noise"])
def test_conditions(condition, seed):
    bg = ("beige", "dark", "desk", "wood", "cluttered", "white")[seed]
    kw = dict(shadow=False, highlight=False, grayscale=False, noise=2.0)
    if condition == "noise":
        kw["noise"] = 7.0
    else:
        kw[condition] = True
    if condition == "grayscale" and bg == "white":
        kw["colour"] = (60, 60, 62)  # light grays on white are a known weak case (see README)
    scene = random_scene(500 + seed, background=bg, kind=("ellipse", "pen", "rectangle")[seed % 3],
                         **kw)
    det = IMPROVED.detect(scene.rgb)
    assert det.found, scene.notes
    assert err_deg(det, scene) <= 5, scene.notes


def test_detection_fields_are_consistent():
    scene = random_scene(7, background="beige", kind="rectangle", angle=D(30), shadow=False,
                         n_distractors=0)
    det = IMPROVED.detect(scene.rgb)
    assert isinstance(det, Detection) and det.found
    assert det.mask.shape == (480, 640) and det.mask.dtype == bool
    assert det.area == int(det.mask.sum())
    x, y, w, h = det.bbox
    ys, xs = np.nonzero(det.mask)
    assert (x, y, x + w - 1, y + h - 1) == (xs.min(), ys.min(), xs.max(), ys.max())
    assert det.centroid == pytest.approx((xs.mean(), ys.mean()), abs=1.5)
    assert abs(axial_difference(det.gripper_angle, det.object_angle + math.pi / 2)) < 1e-9
    assert det.elongation == pytest.approx(scene.target_object.elongation, rel=0.1)
    assert not det.is_round and det.n_regions >= 1


@pytest.mark.parametrize("shape", [(240, 320), (720, 1280), (480, 640)])
def test_other_frame_sizes(shape):
    scene = random_scene(11, background="wood", kind="pen", angle=D(-40), shape=shape,
                         n_distractors=0)
    det = IMPROVED.detect(scene.rgb)
    assert det.found and det.mask.shape == shape
    assert err_deg(det, scene) < 3


def test_non_contiguous_input():
    scene = random_scene(12, background="beige", kind="ellipse", angle=D(25), n_distractors=0)
    flipped = scene.rgb[:, ::-1]             # a view: mirrored, angle negated
    det = IMPROVED.detect(flipped)
    assert det.found and abs(math.degrees(axial_difference(det.object_angle, -scene.target_angle))) < 3


def test_the_object_nearest_the_centre_wins():
    rng = np.random.default_rng(5)
    bg = make_background("dark", rng)  # a background both modes segment
    near = ObjectSpec("ellipse", (360, 260), D(-40), shape_parts("ellipse", 120, rng, (40, 90, 200)))
    big_far = ObjectSpec("rectangle", (130, 110), D(10),
                         shape_parts("rectangle", 220, rng, (200, 40, 40)))
    rgb, masks = render([near, big_far], bg, rng)
    for fo in (IMPROVED, PAPER):
        det = fo.detect(rgb)
        assert det.found
        assert (det.mask & masks[0]).sum() > 0.9 * masks[0].sum()
        assert not (det.mask & masks[1]).any()
    for seed in range(4):
        scene = random_scene(40 + seed, background="cluttered", n_distractors=6, grayscale=False)
        det = IMPROVED.detect(scene.rgb)
        assert iou(det, scene) > 0.8, scene.notes


def test_search_mask_skips_regions_outside_it():
    rng = np.random.default_rng(5)
    bg = make_background("dark", rng)
    near = ObjectSpec("ellipse", (360, 260), D(-40), shape_parts("ellipse", 120, rng, (40, 90, 200)))
    far = ObjectSpec("rectangle", (130, 380), D(10), shape_parts("rectangle", 150, rng, (200, 40, 40)))
    rgb, masks = render([near, far], bg, rng)
    search = np.zeros(rgb.shape[:2], bool)
    search[345:, :] = True  # the far object reaches into it, the nearer one does not
    for fo in (IMPROVED, PAPER):
        assert (fo.detect(rgb).mask & masks[0]).sum() > 0.9 * masks[0].sum()
        det = fo.detect(rgb, search_mask=search)
        assert det.found and (det.mask & masks[1]).sum() > 0.9 * masks[1].sum()
        assert not (det.mask & masks[0]).any()
        est = fo.estimate([rgb, rgb], search_mask=search.astype(np.uint8))
        assert est.n_found == 2 and abs(math.degrees(axial_difference(est.object_angle, D(10)))) < 5
        assert not fo.detect(rgb, search_mask=np.zeros_like(search)).found
        with pytest.raises(ValueError, match="search_mask"):
            fo.detect(rgb, search_mask=search[:100])


def test_round_objects_are_flagged():
    disc = random_scene(21, background="beige", kind="disc", n_distractors=0)
    det = IMPROVED.detect(disc.rgb)
    assert det.found and det.is_round and det.elongation < 1.1
    rng = np.random.default_rng(0)
    square = ObjectSpec("rectangle", (320, 240), D(20),
                        [(np.array([[-60, -60], [60, -60], [60, 60], [-60, 60]], float),
                          (30, 150, 60))])
    rgb, _ = render([square], make_background("wood", rng), rng)
    assert IMPROVED.detect(rgb).is_round  # its second-moment ellipse is a circle
    pen = random_scene(22, background="beige", kind="pen", n_distractors=0)
    assert not IMPROVED.detect(pen.rgb).is_round
    assert not PAPER.detect(disc.rgb).is_round  # the paper has no such rule


# ----------------------------------------------------------------- estimate over frames
def frames_near_vertical(n=15, empty_at=14):
    frames = []
    for i in range(n):
        if i == empty_at:
            rng = np.random.default_rng(i)
            frames.append(render([], make_background("dark", rng), rng)[0])
            continue
        jitter = (-1) ** i * (0.6 + 0.1 * (i % 4))    # straddles +-90 degrees
        scene = random_scene(300 + i, background="dark", kind="rectangle",
                             angle=D(90 + jitter), colour=(200, 40, 40), shadow=False,
                             highlight=False, n_distractors=0)
        frames.append(scene.rgb)
    return frames


def test_estimate_axial_median_over_15_frames_vs_the_paper():
    frames = frames_near_vertical()
    est = IMPROVED.estimate(frames)
    assert isinstance(est, Estimate) and est.found
    assert est.n_found == 14 and len(est.detections) == 15 and est.n_frames == 15
    assert abs(math.degrees(axial_difference(est.object_angle, D(90)))) < 2
    assert abs(math.degrees(axial_difference(est.gripper_angle, 0.0))) < 2
    assert est.spread < D(2)
    paper = PAPER.estimate(frames)
    assert paper.n_found == 14
    # the plain median of 7 values near +89 and 7 near -89 is near 0: the perpendicular
    assert abs(math.degrees(axial_difference(paper.object_angle, D(90)))) > 45
    assert paper.spread > D(45)


def test_estimate_with_nothing_found():
    rng = np.random.default_rng(0)
    empty = [render([], make_background("white", rng), rng)[0] for _ in range(3)]
    est = IMPROVED.estimate(empty)
    assert not est.found and est.n_found == 0 and len(est.detections) == 3
    assert math.isnan(est.object_angle)
    assert not IMPROVED.estimate([]).found
    assert IMPROVED.estimate(iter(frames_near_vertical(3, empty_at=-1))).n_found == 3


# ----------------------------------------------------------------- paper vs improved
def success_rate(fo, scenes, tol=10):
    ok = 0
    for s in scenes:
        det = fo.detect(s.rgb)
        ok += det.found and err_deg(det, s) <= tol
    return ok / len(scenes)


@pytest.mark.parametrize("case, kw", [
    ("grayscale on desk", dict(background="desk", grayscale=True)),    # dark-pixel rule: no paint
    ("grayscale on dark", dict(background="dark", grayscale=True)),
    ("grayscale on beige", dict(background="beige", grayscale=True)),
    ("shadows on beige", dict(background="beige", shadow=True)),
    ("highlights on beige", dict(background="beige", highlight=True)),
])
def test_improved_beats_paper_on_the_papers_weak_cases(case, kw):
    scenes = [random_scene(700 + i, kind=("ellipse", "rectangle", "pen", "banana")[i % 4], **kw)
              for i in range(10)]
    improved, paper = success_rate(IMPROVED, scenes), success_rate(PAPER, scenes)
    assert improved >= 0.9, case
    assert improved >= paper + 0.3, (case, improved, paper)
