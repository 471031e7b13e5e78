"""The learned cue (issue 14): its features, its model's weights and file, when the detector
asks it, and what it finds where the colour cues find a part.
"""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient import FastOrient, Params
from fastorient.eval.holdout import pixel_training
from fastorient.vision import pixels, target
from fastorient.vision.axial import axial_difference
from fastorient.vision.synthetic import ObjectSpec, make_background, random_scene, render

from test_vision_flood import white_bar

# the per-pixel cue's rules (the network's are in test_vision_target_net)
IMPROVED = FastOrient(Params(learned_target=False))
COLOUR_CUES = FastOrient(Params(learned_cue=False))


def _iou(det, mask):
    return (det.mask & mask).sum() / (det.mask | mask).sum() if det.found else 0.0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), h=st.integers(16, 90), w=st.integers(16, 120),
       flat=st.booleans(), stride=st.sampled_from([1, 2]))
def test_features_of_any_image_are_finite_and_bounded(seed, h, w, flat, stride):
    rng = np.random.default_rng(seed)
    img = (np.full((h, w, 3), rng.integers(0, 256, 3)) if flat
           else rng.integers(0, 256, (h, w, 3))).astype(np.uint8)
    f = pixels.pixel_features(img, 0.05, stride)
    assert f.shape == (len(range(0, h, stride)), len(range(0, w, stride)), len(pixels.FEATURES))
    assert f.dtype == np.float32 and np.isfinite(f).all() and np.abs(f).max() <= 30.0


def _band_share(image, band, bins):
    """How often ``band`` (bool) shows each pixel's histogram cell, over the commonest (numpy)."""
    cell = np.zeros(image.shape[:2], np.int64)
    for c, n in enumerate(bins):
        cell = cell * n + image[..., c] // (256 // n)
    counts = np.bincount(cell[band], minlength=int(np.prod(bins))).astype(np.float64)
    return counts[cell] / counts.max()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), colours=st.integers(1, 6))
def test_the_band_back_projection_counts_the_bands_cells(seed, colours):
    # a table of a few values with an object of another: the object's pixels are 0 and the
    # band's commonest cell 1
    rng = np.random.default_rng(seed)
    palette = rng.integers(0, 256, (colours + 1, 2))
    img = palette[rng.integers(0, colours, (60, 80))].astype(np.uint8)
    img[20:40, 30:50] = palette[colours]
    band = np.zeros((60, 80), np.uint8)
    band[:4], band[-4:], band[:, :4], band[:, -4:] = 1, 1, 1, 1
    got = pixels._back_projection(np.ascontiguousarray(img), (0, 1), band, (16, 16))
    assert np.abs(got - _band_share(img, band > 0, (16, 16))).max() <= 1.0 / 255 + 1e-6
    assert got.max() == 1.0


def test_a_three_channel_back_projection_is_refused():
    # OpenCV's Python calcBackProject reads a 3-D histogram's wrong cells (the four band-colour
    # features it made were 0 at every pixel)
    img = np.zeros((8, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="two channels"):
        pixels._back_projection(img, (0, 1, 2), np.ones((8, 8), np.uint8), (8, 8, 8))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_feature_is_the_same_at_every_pixel_of_a_scene(seed):
    scene = random_scene(seed)
    work, _ = IMPROVED._working_image(scene.rgb)
    f = pixels.pixel_features(work, Params().border_fraction)
    spread = f.reshape(-1, f.shape[2]).std(axis=0)
    assert (spread > 1e-3).all(), [n for n, v in zip(pixels.FEATURES, spread) if v <= 1e-3]


def test_the_outline_features_see_a_white_object_by_its_outline_alone():
    """A white box on a white table, its inside the table's own level, its outline a dark line:
    inside it the pixels are "enclosed" and away from the line, outside they are not enclosed,
    and the distance to the nearest edge is 0 at the line and grows off it."""
    rng = np.random.default_rng(3)
    work = np.clip(rng.normal(225, 1.5, (160, 213, 3)), 0, 255).astype(np.uint8)
    cv2.rectangle(work, (70, 50), (150, 110), (150, 150, 150), 1)
    f = pixels.pixel_features(work, Params().border_fraction)
    enclosed = f[..., pixels.FEATURES.index("enclosed")]
    distance = f[..., pixels.FEATURES.index("edge_distance")]
    assert enclosed[80, 110] > 0.95 and enclosed[20, 20] < 0.05 and enclosed[140, 190] < 0.05
    assert distance[47:54, 110].min() == 0.0 and distance[80, 110] > distance[60, 110] > 0.0
    assert np.array_equal(work[80, 110], np.clip(work[80, 110], 220, 230))  # the table's level


def test_the_exported_weights_give_opencvs_outputs(tmp_path):
    rng = np.random.default_rng(0)
    x = rng.normal(0, 1, (400, len(pixels.FEATURES))).astype(np.float32)
    y = (x[:, 0] + 0.5 * x[:, 3] > 0).astype(np.float32)
    cv2.setRNGSeed(0)
    ann = cv2.ml.ANN_MLP_create()
    ann.setLayerSizes(np.array([x.shape[1], 6, 1], np.int32))
    ann.setActivationFunction(cv2.ml.ANN_MLP_SIGMOID_SYM, 1.0, 1.0)
    ann.setTrainMethod(cv2.ml.ANN_MLP_RPROP)
    ann.setTermCriteria((cv2.TERM_CRITERIA_MAX_ITER, 30, 0))
    ann.train(x, cv2.ml.ROW_SAMPLE, (2 * y - 1).reshape(-1, 1))
    model = pixels.PixelModel.from_ann(ann)
    _, expected = ann.predict(x)
    np.testing.assert_allclose(model.decision(x), expected[:, 0], atol=1e-4)
    model.save(tmp_path / "m.npz")
    np.testing.assert_array_equal(pixels.PixelModel.load(tmp_path / "m.npz").decision(x),
                                  model.decision(x))


def test_the_ensemble_is_the_mean_of_its_networks_and_reads_a_file_of_one(tmp_path):
    rng = np.random.default_rng(1)
    x = rng.normal(0, 1, (300, len(pixels.FEATURES))).astype(np.float32)

    def network(seed):
        r = np.random.default_rng(seed)
        return pixels.PixelModel(np.ones(len(pixels.FEATURES)), np.zeros(len(pixels.FEATURES)),
                                 [(r.normal(0, 1, (len(pixels.FEATURES), 5)), r.normal(0, 1, 5)),
                                  (r.normal(0, 1, (5, 1)), r.normal(0, 1, 1))], 1.0, 0.0)
    a, b = network(0), network(1)
    ensemble = pixels.PixelEnsemble([a, b])
    np.testing.assert_allclose(ensemble.decision(x), (a.decision(x) + b.decision(x)) / 2, atol=1e-6)
    assert not np.allclose(a.decision(x), b.decision(x))
    ensemble.save(tmp_path / "e.npz")
    again = pixels.PixelEnsemble.load(tmp_path / "e.npz")
    assert len(again.members) == 2
    np.testing.assert_array_equal(again.decision(x), ensemble.decision(x))
    a.save(tmp_path / "one.npz")
    one = pixels.PixelEnsemble.load(tmp_path / "one.npz")
    assert len(one.members) == 1
    np.testing.assert_array_equal(one.decision(x), a.decision(x))
    with pytest.raises(ValueError):
        pixels.PixelEnsemble([])


def test_the_shipped_model_is_an_ensemble_of_the_training_draws():
    from fastorient.eval.holdout import pixel_training
    assert len(pixels.default_model().members) == len(pixel_training.DRAW_SEEDS) > 1


def test_a_model_of_other_features_is_refused():
    m = pixels.default_model().members[0]
    with pytest.raises(ValueError, match="make pixel-model"):
        pixels.PixelModel(m.in_scale, m.in_shift, m.layers, m.out_scale, m.out_shift,
                          features=pixels.FEATURES[:-1] + ("other",))


def test_the_shipped_model_tells_an_object_from_its_table():
    scene = random_scene(4242, background="wood", kind="rectangle", shadow=False,
                         n_distractors=0)
    work, _ = IMPROVED._working_image(scene.rgb)
    objects = pixels.object_mask(pixels.object_values(work, 0.05)) > 0
    truth = cv2.resize(scene.objects[scene.target].mask.astype(np.uint8), objects.shape[::-1],
                       interpolation=cv2.INTER_NEAREST) > 0
    assert (objects & truth).sum() / (objects | truth).sum() >= 0.7


def _asked(monkeypatch, detector, rgb, cue="object_values"):
    """``detector.detect(rgb)`` and how often it called ``target.<cue>``."""
    calls = []
    real = getattr(target, cue)
    monkeypatch.setattr(target, cue, lambda *a, **k: calls.append(1) or real(*a, **k))
    return detector.detect(rgb), len(calls)


def test_a_target_over_the_centre_with_an_edge_all_round_is_not_second_guessed(monkeypatch):
    scene = random_scene(7, background="beige", kind="pen", shadow=False, n_distractors=0,
                         grayscale=False)
    det, asked = _asked(monkeypatch, IMPROVED, scene.rgb)
    assert det.found and asked == 0


@pytest.mark.parametrize("half_length", [150, 420])
def test_a_target_at_the_centre_cut_by_the_border_is_put_to_the_learned_cue(monkeypatch,
                                                                           half_length):
    """A blue bar at the centre with an edge all round is final; the same bar running out of
    the view may be a part of something larger, and the learned cue is asked too."""
    rng = np.random.default_rng(5)
    spec = ObjectSpec("bar", (320, 240), 0.4,
                      [(np.array([[-half_length, -22], [half_length, -22], [half_length, 22],
                                  [-half_length, 22]], float), (40, 60, 190))])
    rgb, _ = render([spec], make_background("beige", rng), rng)
    det, asked = _asked(monkeypatch, IMPROVED, rgb)
    assert det.found and asked == (1 if half_length > 320 else 0)


def test_paper_mode_and_the_switch_leave_the_learned_cue_out(monkeypatch):
    rgb, _, _ = white_bar(3)   # the colour cue finds its ridge: a doubtful target
    assert _asked(monkeypatch, IMPROVED, rgb)[1] == 1
    assert _asked(monkeypatch, COLOUR_CUES, rgb)[1] == 0
    assert _asked(monkeypatch, FastOrient(Params(mode="paper")), rgb)[1] == 0


def test_warm_up_runs_the_learned_cue_once_in_improved_mode_only(monkeypatch):
    maps = []
    real = pixels.object_values
    monkeypatch.setattr(pixels, "object_values", lambda *a, **k: maps.append(real(*a, **k)))
    COLOUR_CUES.warm_up()
    FastOrient(Params(mode="paper")).warm_up()
    assert maps == []
    IMPROVED.warm_up()
    assert len(maps) == 1 and maps[0].shape == (48, 64) and np.all(np.isfinite(maps[0]))


@pytest.mark.parametrize("seed", [3, 4])
def test_a_white_bar_found_by_its_ridge_is_found_whole_by_the_learned_cue(monkeypatch, seed):
    # white on white: the colour cue finds the bright ridge; with the flood and the outline
    # completion left out, the learned cue's second opinion takes the whole bar
    rgb, mask, angle = white_bar(seed)
    monkeypatch.setattr(target, "flood", lambda work, region, *a, **k: region)
    monkeypatch.setattr(target, "complete_by_outline", lambda work, region, *a, **k: region)
    ridge = COLOUR_CUES.detect(rgb)
    det = IMPROVED.detect(rgb)
    assert ridge.found and _iou(ridge, mask) < 0.6
    assert _iou(det, mask) >= 0.75
    assert abs(math.degrees(axial_difference(det.object_angle, angle))) <= 3


def test_a_part_grown_without_a_step_is_taken_only_when_the_cue_is_sure(monkeypatch):
    # the rule of the flood: what the learned region adds must end on a step of the image,
    # unless the cue is sure of it (its mean decision there, SURE_ADDED)
    rgb, mask, _ = white_bar(3)
    monkeypatch.setattr(target, "flood", lambda work, region, *a, **k: region)
    monkeypatch.setattr(target, "complete_by_outline", lambda work, region, *a, **k: region)
    monkeypatch.setattr(target, "sharp_new_outline", lambda *a: False)
    assert _iou(IMPROVED.detect(rgb), mask) >= 0.75
    monkeypatch.setattr(target, "SURE_ADDED", 2.0)   # beyond the decision's range: never sure
    assert _iou(IMPROVED.detect(rgb), mask) < 0.6


def test_training_reads_the_tuning_pool_only():
    class Case:
        cls = "gray_on_gray"
        meta = {"id": "holdout-gray_on_gray-0-0000", "pool": "holdout"}
    with pytest.raises(ValueError, match="tuning pool"):
        pixel_training.training_set([Case()], 0.05)


def test_training_leaves_out_frames_that_show_next_to_no_table():
    """A frame whose objects cover the view teaches nothing of the table; one beside it does."""
    def case(cover):
        rgb = np.random.default_rng(0).integers(90, 110, (480, 640, 3)).astype(np.uint8)
        target = np.zeros((480, 640), bool)
        target[:, :int(640 * cover)] = True
        rgb[target] = (200, 60, 40)

        class Case:
            cls, meta = "larger_than_view", {"id": "tuning-larger_than_view-1-0000", "pool": "tuning"}
        Case.rgb, Case.target, Case.other = rgb, target, np.zeros_like(target)
        return Case()
    x, y = pixel_training.training_set([case(0.5)], 0.05)
    assert len(y) > 0 and 0.3 < y.mean() < 0.7
    x, y = pixel_training.training_set([case(0.5), case(0.99)], 0.05)
    assert len(y) == len(pixel_training.training_set([case(0.5)], 0.05)[1])
    with pytest.raises(ValueError, match="no training frames"):
        pixel_training.training_set([case(0.99)], 0.05)


def test_the_generated_set_has_gray_objects_on_the_desk_besides_empty_tables():
    """Empty tables give table pixels only; the gray-object scenes on the desk add objects."""
    assert pixel_training.GRAY_BACKGROUNDS == ("desk",)
    x0, y0 = pixel_training.synthetic_set(0.05, n_scenes=0, n_empty=1, n_gray=0)
    x, y = pixel_training.synthetic_set(0.05, n_scenes=0, n_empty=1, n_gray=2)
    assert len(y0) > 0 and y0.sum() == 0
    gray = len(y) - len(y0)   # two frames of up to PIXELS_PER_FRAME object and table pixels each
    assert 0 < gray <= 4 * pixel_training.PIXELS_PER_FRAME
    assert y.sum() > 0.3 * gray


def test_training_separates_a_learnable_table_from_its_objects():
    """A few generated scenes, a small network: the pixels it was fitted on come out right."""
    rng = np.random.default_rng(0)
    xs, ys = [], []
    for i in range(6):
        scene = random_scene(300 + i, background="beige", shadow=False, grayscale=False)
        objects = np.zeros(scene.rgb.shape[:2], bool)
        for obj in scene.objects:
            objects |= obj.mask
        x, y = pixel_training.frame_samples(scene.rgb, objects, 0.05, rng, n=150)
        assert 0.3 <= y.mean() <= 0.7
        assert len(y) <= 300
        xs.append(x)
        ys.append(y)
    x, y = np.concatenate(xs), np.concatenate(ys)
    model = pixel_training.train(x, y, hidden=(8,), iterations=60)
    assert pixel_training.accuracy(model, x, y) >= 0.9
    # deterministic: the same data give the same weights (make pixel-model is reproducible)
    again = pixel_training.train(x, y, hidden=(8,), iterations=60)
    np.testing.assert_array_equal(again.decision(x[:500]), model.decision(x[:500]))


def test_a_missing_model_warns_and_the_detector_goes_on_without_the_cue(monkeypatch, tmp_path):
    rgb, mask, _ = white_bar(3)
    monkeypatch.setattr(pixels, "MODEL_PATH", str(tmp_path / "none.npz"))
    pixels.default_model.cache_clear()
    try:
        with pytest.warns(RuntimeWarning, match="learned cue is off"):
            det = IMPROVED.detect(rgb)
        assert det.found   # the colour cues' target, as with the cue off
        assert _iou(det, mask) == pytest.approx(_iou(COLOUR_CUES.detect(rgb), mask))
    finally:
        pixels.default_model.cache_clear()
