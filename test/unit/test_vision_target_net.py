"""The learned target (issue 14): the network's input, its file, what it finds on frames it was
not trained on, and its training code (without PyTorch only what needs none).
"""
import hashlib

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient import FastOrient, Params
from fastorient.eval.holdout import net_training, pixel_training
from fastorient.vision import pixels, target, target_net
from fastorient.vision.synthetic import BACKGROUNDS, make_background, random_scene, render

import test_vision_pixels

IMPROVED = FastOrient()


def _work(rgb):
    return IMPROVED._working_image(rgb)[0]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), h=st.integers(8, 200), w=st.integers(8, 260),
       c=st.integers(1, 19))
def test_resampling_is_opencvs_area_resize_of_each_plane(seed, h, w, c):
    planes = np.random.default_rng(seed).normal(0, 5, (h, w, c)).astype(np.float32)
    out = target_net.resample(planes)
    assert out.shape == (c, target_net.NET_SIZE[1], target_net.NET_SIZE[0])
    for k in range(c):
        np.testing.assert_array_equal(out[k], cv2.resize(np.ascontiguousarray(planes[..., k]),
                                                         target_net.NET_SIZE,
                                                         interpolation=cv2.INTER_AREA))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), h=st.integers(16, 160), w=st.integers(16, 213),
       flat=st.booleans())
def test_the_input_of_any_image_is_the_features_and_the_coordinates(seed, h, w, flat):
    rng = np.random.default_rng(seed)
    img = (np.full((h, w, 3), rng.integers(0, 256, 3)) if flat
           else rng.integers(0, 256, (h, w, 3))).astype(np.uint8)
    blob = target_net.net_input(img, 0.05)
    assert blob.shape == (1, target_net.N_INPUTS, target_net.NET_SIZE[1], target_net.NET_SIZE[0])
    assert blob.dtype == np.float32 and np.isfinite(blob).all()
    xs, ys = blob[0, -2], blob[0, -1]
    assert xs[:, 0].max() == -1.0 and xs[:, -1].min() == 1.0 and (np.diff(xs, axis=1) > 0).all()
    assert ys[0].max() == -1.0 and ys[-1].min() == 1.0 and (np.diff(ys, axis=0) > 0).all()
    np.testing.assert_allclose(blob[0, :-2], target_net.resample(pixels.pixel_features(img, 0.05)),
                               atol=1e-5)


def _iou(a, b):
    return (a & b).sum() / max(1, (a | b).sum())


@pytest.mark.parametrize("seed,background", [(12001, "wood"), (12002, "desk"), (12003, "beige"),
                                             (12004, "white")])
def test_the_shipped_network_finds_the_target_of_a_generated_scene(seed, background):
    # seeds far from the training's (pixel_training.SYNTHETIC_SEED on)
    scene = random_scene(seed, background=background, n_distractors=1)
    work = _work(scene.rgb)
    maps = target_net.target_maps(work, 0.05)
    h, w = work.shape[:2]
    assert maps.shape == (2, h, w) and maps.dtype == np.float32
    truth = cv2.resize(scene.target_object.mask.astype(np.uint8), (w, h),
                       interpolation=cv2.INTER_NEAREST) > 0
    others = np.zeros_like(truth)
    for k, obj in enumerate(scene.objects):
        if k != scene.target:
            others |= cv2.resize(obj.mask.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST) > 0
    assert _iou(maps[0] > 0, truth) >= 0.6
    assert ((maps[1] > 0) & truth).sum() >= 0.8 * truth.sum()     # the object map holds it
    # the target map is the target's, not the distractor's
    assert ((maps[0] > 0) & others).sum() <= 0.1 * max(1, others.sum())


@pytest.mark.parametrize("name", BACKGROUNDS)
def test_the_shipped_network_sees_no_target_on_an_empty_table(name):
    rng = np.random.default_rng(31337)
    rgb, _ = render([], make_background(name, rng), rng, noise=2.0)
    maps = target_net.target_maps(_work(rgb), 0.05)
    assert (maps[0] > 0).mean() < 0.01


def test_a_missing_or_unreadable_network_warns_and_gives_none(monkeypatch, tmp_path):
    monkeypatch.delenv(target_net.NET_ENV, raising=False)
    for path in (tmp_path / "none.onnx", tmp_path / "bad.onnx"):
        if path.name == "bad.onnx":
            path.write_text("not a network")
        monkeypatch.setattr(target_net, "MODEL_PATH", str(path))
        target_net.default_net.cache_clear()
        try:
            with pytest.warns(RuntimeWarning, match="learned target is off"):
                assert target_net.default_net() is None
            assert target_net.target_maps(np.zeros((40, 50, 3), np.uint8), 0.05) is None
        finally:
            target_net.default_net.cache_clear()


def test_the_environment_names_another_network_file_to_run(monkeypatch, tmp_path):
    variant = tmp_path / "variant.onnx"
    variant.write_bytes(open(target_net.MODEL_PATH, "rb").read())
    digest = hashlib.sha256(variant.read_bytes()).hexdigest()[:12]
    monkeypatch.delenv(target_net.NET_ENV, raising=False)
    assert target_net.network_path() == target_net.MODEL_PATH
    monkeypatch.setenv(target_net.NET_ENV, str(variant))
    target_net.default_net.cache_clear()
    try:
        assert target_net.default_net().path == str(variant)
        assert target_net.describe_network() == f"{variant} (sha256 {digest})"
        # one that cannot be read turns the learned target off, naming the file
        monkeypatch.setenv(target_net.NET_ENV, str(tmp_path / "none.onnx"))
        target_net.default_net.cache_clear()
        with pytest.warns(RuntimeWarning, match="none.onnx could not be read"):
            assert target_net.default_net() is None
        assert "unreadable" in target_net.describe_network()
    finally:
        target_net.default_net.cache_clear()


def test_training_examples_are_the_input_and_the_two_masks():
    rgb, tgt, other = next(pixel_training.synthetic_frames(n_scenes=1, n_empty=0, n_gray=0))
    x, y = net_training.frame_example(rgb, tgt, other, 0.05)
    assert x.shape == (len(pixels.FEATURES), target_net.NET_SIZE[1], target_net.NET_SIZE[0])
    assert x.dtype == np.float16
    assert y.shape == (2, target_net.NET_SIZE[1], target_net.NET_SIZE[0]) and y.dtype == np.uint8
    assert y[0].max() == 255 and (y[1] >= y[0]).all()   # the object map holds the target
    assert (y[1] > y[0]).any() == other.any()


def test_the_generated_frames_end_in_empty_tables_with_empty_masks():
    frames = list(pixel_training.synthetic_frames(n_scenes=2, n_empty=1, n_gray=0))
    assert len(frames) == 2 + len(BACKGROUNDS)
    for rgb, tgt, other in frames[:2]:
        assert tgt.any() and not (tgt & other).any()
    for rgb, tgt, other in frames[2:]:
        assert not tgt.any() and not other.any() and rgb.std() > 0


def test_training_a_network_and_reading_it_back_with_opencv(tmp_path):
    torch = pytest.importorskip("torch")
    pytest.importorskip("onnx")
    frames = list(pixel_training.synthetic_frames(n_scenes=4, n_empty=0, n_gray=0))
    x, y = net_training.build(frames, 0.05)
    net = net_training.train(x, y, epochs=1, log=lambda s: None)
    path = str(tmp_path / "net.onnx")
    net_training.export(net, path)
    blob = target_net.net_input(_work(frames[0][0]), 0.05)
    with torch.no_grad():
        expected = net(torch.from_numpy(blob)).numpy()[0]
    np.testing.assert_allclose(target_net.TargetNet(path).logits(blob), expected, atol=1e-3)


# --- the detector's use of the network (target.network_target), on fake maps where the rule
# is checked, and with the shipped network where the asking is

def _table_with_box(seed=0):
    """A plain table of working size with a brighter box O at the centre (40x100 at 60:100,
    70:170), which stands out."""
    rng = np.random.default_rng(seed)
    work = np.clip(rng.normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    work[60:100, 70:170] = (170, 170, 175)
    return work


def _region(mask):
    return max(target.steps.contour_regions(mask), key=lambda r: r.area)


def _decision(*boxes, level=None):
    """Fake network maps: target (and object) ``level`` over the boxes (by default half
    :data:`~fastorient.vision.target.NET_SURE`: a target that must stand out), -3 elsewhere."""
    d = np.full((160, 213), -3.0, np.float32)
    for y0, y1, x0, x1 in boxes:
        d[y0:y1, x0:x1] = target.NET_SURE / 2 if level is None else level
    return np.stack([d, d])


def _colour(y0, y1, x0, x1):
    m = np.zeros((160, 213), np.uint8)
    m[y0:y1, x0:x1] = 255
    return m


P = Params()


def test_the_networks_whole_object_replaces_a_part_the_colour_cues_found():
    work = _table_with_box()
    part = _region(_colour(60, 100, 70, 115))                      # the left end of O
    out = target.network_target(P, work, work, 1.0, None, part, _decision((60, 100, 70, 170)))
    assert out is not part and out.bbox == (70, 60, 100, 40)


@pytest.mark.parametrize("grown_by, kept", [(1.0, True), (1.25, True), (1.4, False)])
def test_the_colour_target_is_kept_when_the_network_finds_the_same_object(grown_by, kept):
    work = _table_with_box()
    colour = _region(_colour(60, 100, 70, 170))
    x1 = 70 + int(round(100 * grown_by))
    work[60:100, 170:x1] = (170, 170, 175)
    out = target.network_target(P, work, work, 1.0, None, colour, _decision((60, 100, 70, x1)))
    assert (out is colour) == kept


@pytest.mark.parametrize("x1, above, kept", [(120, -1.0, True), (120, 1.0, False),
                                             (85, -1.0, False)])
def test_a_part_of_the_colour_target_that_the_network_is_not_sure_of_keeps_it(x1, above, kept):
    # the network's region lies inside the colour target: its left half (70:120 of 70:170),
    # or a strip of 15% (70:85), which is less than PART_OF
    work = _table_with_box()
    colour = _region(_colour(60, 100, 70, 170))
    decision = _decision((60, 100, 70, x1), level=target.PART_SURE + above)
    out = target.network_target(P, work, work, 1.0, None, colour, decision)
    assert (out is colour) == kept
    if not kept:
        assert out.bbox == (70, 60, x1 - 70, 40)


def test_another_object_at_the_centre_replaces_the_colour_cues_target():
    work = _table_with_box()
    work[10:30, 10:40] = (60, 60, 60)                              # a dark mark in a corner
    mark = _region(_colour(10, 30, 10, 40))
    out = target.network_target(P, work, work, 1.0, None, mark, _decision((60, 100, 70, 170)))
    assert out.bbox == (70, 60, 100, 40)


def test_without_a_network_target_the_colour_target_stays():
    work = _table_with_box()
    colour = _region(_colour(60, 100, 70, 170))
    assert target.network_target(P, work, work, 1.0, None, colour, _decision()) is colour


def test_a_network_region_that_does_not_stand_out_is_not_taken():
    # a flat table with a dark mark in a corner: the network's "target" at the centre is
    # nothing the image shows
    flat = np.clip(np.random.default_rng(1).normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    flat[10:30, 10:40] = (60, 60, 60)
    mark = _region(_colour(10, 30, 10, 40))
    assert target.network_target(P, flat, flat, 1.0, None, mark, _decision((60, 100, 70, 170))) is mark


@pytest.mark.parametrize("above, taken", [(-0.1, False), (0.0, True), (1.0, True)])
def test_a_region_the_network_is_sure_of_need_not_stand_out(above, taken):
    # a gray tool on a gray board differs from it in grain and edges, not in the colour
    # statistics that the evidence rule reads: the network's mean logit over its region decides
    flat = np.clip(np.random.default_rng(1).normal(120, 2.0, (160, 213, 3)), 0, 255).astype(np.uint8)
    flat[10:30, 10:40] = (60, 60, 60)
    mark = _region(_colour(10, 30, 10, 40))
    decision = _decision((60, 100, 70, 170), level=target.NET_SURE + above)
    out = target.network_target(P, flat, flat, 1.0, None, mark, decision)
    assert (out is not mark) == taken
    if taken:
        assert out.bbox == (70, 60, 100, 40)


def test_a_search_mask_bounds_the_networks_target():
    work = _table_with_box()
    work[10:30, 10:40] = (60, 60, 60)
    mark = _region(_colour(10, 30, 10, 40))
    search = np.zeros((160, 213), np.uint8)
    search[:, :60] = 255                                           # O is outside it
    assert target.network_target(P, work, work, 1.0, search, mark,
                                 _decision((60, 100, 70, 170))) is mark


def _asked(monkeypatch, detector, rgb):
    return test_vision_pixels._asked(monkeypatch, detector, rgb, cue="target_maps")


def test_the_network_is_asked_for_a_doubtful_target_only(monkeypatch):
    from test_vision_flood import white_bar
    pen = random_scene(7, background="beige", kind="pen", shadow=False, n_distractors=0,
                       grayscale=False)
    det, asked = _asked(monkeypatch, IMPROVED, pen.rgb)
    assert det.found and asked == 0                 # over the centre, an edge all round
    rgb, _, _ = white_bar(3)                         # the colour cue finds its ridge
    assert _asked(monkeypatch, IMPROVED, rgb)[1] == 1
    for other in (FastOrient(Params(learned_target=False)), FastOrient(Params(learned_cue=False)),
                  FastOrient(Params(mode="paper"))):
        assert _asked(monkeypatch, other, rgb)[1] == 0


def test_warm_up_runs_the_network_once_with_the_learned_target_only(monkeypatch):
    maps = []
    real = target_net.target_maps
    monkeypatch.setattr(target_net, "target_maps", lambda *a, **k: maps.append(real(*a, **k)))
    FastOrient(Params(learned_target=False)).warm_up()
    FastOrient(Params(mode="paper")).warm_up()
    assert maps == []
    IMPROVED.warm_up()
    h, w = target_net.MIN_WORK_SIZE[::-1]
    assert len(maps) == 1 and maps[0].shape == (2, h, w) and np.all(np.isfinite(maps[0]))


@pytest.mark.parametrize("name", BACKGROUNDS)
def test_with_no_colour_target_the_network_is_asked_and_an_empty_table_stays_empty(monkeypatch, name):
    # the desk's mat reaches the border: the network of the first training took it for a
    # target (a third of the frame), the shipped one does not
    rng = np.random.default_rng(31337)
    rgb, _ = render([], make_background(name, rng), rng, noise=2.0)
    det, asked = _asked(monkeypatch, IMPROVED, rgb)
    assert not det.found and asked == 1


def test_with_no_colour_target_the_networks_own_target_is_taken():
    work = _table_with_box()
    out = target.network_target(P, work, work, 1.0, None, None, _decision((60, 100, 70, 170)))
    assert out.bbox == (70, 60, 100, 40)
    assert target.network_target(P, work, work, 1.0, None, None, _decision()) is None


def test_a_working_image_smaller_than_half_the_networks_is_not_put_to_it():
    w, h = target_net.MIN_WORK_SIZE
    rng = np.random.default_rng(2)
    assert target_net.target_maps(rng.integers(0, 256, (h, w, 3), dtype=np.uint8), 0.05) is not None
    assert target_net.target_maps(rng.integers(0, 256, (h - 1, w, 3), dtype=np.uint8), 0.05) is None
    assert target_net.target_maps(rng.integers(0, 256, (h, w - 1, 3), dtype=np.uint8), 0.05) is None


def test_without_its_file_the_detector_goes_on_with_the_pixel_cues_rules(monkeypatch, tmp_path):
    from test_vision_flood import white_bar
    rgb, _, _ = white_bar(3)
    monkeypatch.delenv(target_net.NET_ENV, raising=False)
    monkeypatch.setattr(target_net, "MODEL_PATH", str(tmp_path / "none.onnx"))
    target_net.default_net.cache_clear()
    try:
        with pytest.warns(RuntimeWarning, match="learned target is off"):
            det = IMPROVED.detect(rgb)
        rules = FastOrient(Params(learned_target=False)).detect(rgb)
        assert det.found == rules.found
        np.testing.assert_array_equal(det.mask, rules.mask)
    finally:
        target_net.default_net.cache_clear()


def test_threads_sharing_the_network_get_each_their_own_answer():
    # a node's image callback and its estimate service may ask it at once
    from concurrent.futures import ThreadPoolExecutor
    works = [_work(random_scene(12100 + k, n_distractors=0).rgb) for k in range(4)]
    alone = [target_net.target_maps(w, 0.05) for w in works]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda w: target_net.target_maps(w, 0.05), works * 3))
    for k, maps in enumerate(together):
        np.testing.assert_allclose(maps, alone[k % 4], atol=1e-4)
