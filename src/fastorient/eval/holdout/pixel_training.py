"""Training of the learned cue's pixel model (:mod:`fastorient.vision.pixels`) on the tuning pool.

Only the project's own scenes:

- the ``tuning`` pool (its procedural tables, its objects), at a seed other than the one the
  tuning results are reported on, so that those results stay a check the model did not see;
  frames that show no table (``covers_view``, and any frame whose objects cover
  :data:`MAX_OBJECT_SHARE` of the view) are left out;
- the generator of the unit tests and the benchmark (:mod:`fastorient.vision.synthetic`) at
  seeds from :data:`SYNTHETIC_SEED` on, which no test and no benchmark uses, gray objects on its
  desk (:data:`GRAY_PER_BACKGROUND`), and empty tables of each of its backgrounds (so that a
  table with nothing on it is table).

Each frame gives :data:`PIXELS_PER_FRAME` object pixels (the target and every other object: the
cue tells objects from the table, the target is chosen after) and as many table pixels, drawn
at random, a third of each along the objects' outlines. The network is OpenCV's
``cv2.ml.ANN_MLP`` (RPROP, symmetric sigmoid), one for each draw of pixels
(:data:`DRAW_SEEDS`); the model is their mean. Training is deterministic: the network draws
its first weights from an RNG of its own with a fixed seed (``cv2.setRNGSeed`` does not reach
it), so the same samples give the same model.

    make pixel-model          # python bench/train_pixel_model.py
"""
from __future__ import annotations

from typing import Iterable, Sequence, Tuple

import cv2
import numpy as np

from fastorient.vision.pixels import PixelModel, pixel_features

#: The training scenes: the tuning pool at this seed (the tuning report uses seed 0).
TRAINING_SEED = 1
TRAINING_CASES_PER_CLASS = 120
PIXELS_PER_FRAME = 300
#: This share of them lies within :data:`OUTLINE_BAND` pixels of an object's outline.
NEAR_OUTLINE_SHARE = 1.0 / 3.0
OUTLINE_BAND = 3
_OUTLINE_KERNEL = np.ones((2 * OUTLINE_BAND + 1, 2 * OUTLINE_BAND + 1), np.uint8)
HIDDEN = (32, 16)
ITERATIONS = 300
#: The shipped model is the mean of networks (:class:`~fastorient.vision.pixels.PixelEnsemble`,
#: which says why), each trained on the pixels drawn with one of these seeds.
DRAW_SEEDS = (0, 1, 2, 3)
#: Classes left out of training: no table in view.
LEFT_OUT = ("covers_view",)
#: Frames of any class whose objects cover at least this share of the view are left out too:
#: they show next to no table, and their object pixels look like the border band the features
#: are measured against.
MAX_OBJECT_SHARE = 0.98
#: Generated scenes (:func:`fastorient.vision.synthetic.random_scene`) from this seed on, and
#: empty tables per background.
SYNTHETIC_SEED = 200_000
SYNTHETIC_SCENES = 600
EMPTY_PER_BACKGROUND = 40
#: Scenes with a gray, black or white target on each of these backgrounds (from
#: ``SYNTHETIC_SEED + GRAY_SEED_OFFSET`` on). The tuning pool's gray tables (paving, gravel)
#: teach the cue that gray is often table; without these a model trained on them took a gray
#: object on the generator's desk for table (8 of 10 found in
#: ``test_improved_beats_paper_on_the_papers_weak_cases``, which asks for 9).
GRAY_PER_BACKGROUND = 30
GRAY_BACKGROUNDS = ("desk",)
GRAY_SEED_OFFSET = 500_000


def working_image(rgb: np.ndarray) -> np.ndarray:
    """The improved mode's working image of a frame (what the detector gives the cue)."""
    from fastorient import FastOrient
    return FastOrient()._working_image(rgb)[0]


def frame_samples(rgb: np.ndarray, objects: np.ndarray, border_fraction: float,
                  rng: np.random.Generator, n: int = PIXELS_PER_FRAME) -> Tuple[np.ndarray, np.ndarray]:
    """``(X, y)`` of one frame: up to ``n`` object and ``n`` table pixels (y: 1 object, 0 table)
    at the working scale; ``objects`` is the HxW bool mask of every object at full size."""
    work = working_image(rgb)
    h, w = work.shape[:2]
    x = pixel_features(work, border_fraction).reshape(h * w, -1)
    small = cv2.resize(objects.astype(np.float32), (w, h), interpolation=cv2.INTER_AREA) > 0.5
    y = small.reshape(-1)
    # a share of each side's pixels from along the outlines, where the cue has to be sharp
    grown = cv2.dilate(small.astype(np.uint8), _OUTLINE_KERNEL) > 0
    shrunk = cv2.erode(small.astype(np.uint8), _OUTLINE_KERNEL) > 0
    near = (grown & ~shrunk).reshape(-1)
    n_near = int(round(NEAR_OUTLINE_SHARE * n))
    take = []
    for side in (y, ~y):
        for idx, k in ((np.flatnonzero(side & near), n_near),
                       (np.flatnonzero(side & ~near), n - n_near)):
            if idx.size:
                take.append(rng.choice(idx, min(k, idx.size), replace=False))
    take = np.concatenate(take) if take else np.zeros(0, int)
    return x[take], y[take].astype(np.float32)


def training_set(cases: Iterable, border_fraction: float, seed: int = 0):
    """Stack :func:`frame_samples` of every case (``fastorient.eval.holdout`` Cases) of the
    tuning pool; raises ValueError on a case of another pool."""
    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for case in cases:
        if case.meta.get("pool") != "tuning":
            raise ValueError(f"case {case.meta.get('id')} is not from the tuning pool")
        objects = case.target | case.other
        if case.cls in LEFT_OUT or objects.mean() >= MAX_OBJECT_SHARE:
            continue
        x, y = frame_samples(case.rgb, objects, border_fraction, rng)
        xs.append(x)
        ys.append(y)
    if not xs:
        raise ValueError("no training frames")
    return np.concatenate(xs), np.concatenate(ys)


def synthetic_frames(n_scenes: int = SYNTHETIC_SCENES, n_empty: int = EMPTY_PER_BACKGROUND,
                     n_gray: int = GRAY_PER_BACKGROUND):
    """The generated frames of the module's docstring, as ``(rgb, target, other)`` (HxW bool
    masks of the target and of the other objects): the scenes, then per background its gray
    scenes and its empty tables."""
    from fastorient.vision import synthetic

    def split(scene):
        other = np.zeros(scene.rgb.shape[:2], bool)
        for k, obj in enumerate(scene.objects):
            if k != scene.target:
                other |= obj.mask.astype(bool)
        return scene.rgb, scene.target_object.mask.astype(bool), other

    for i in range(n_scenes):
        yield split(synthetic.random_scene(SYNTHETIC_SEED + i))
    for b, name in enumerate(synthetic.BACKGROUNDS):
        for i in range(n_gray if name in GRAY_BACKGROUNDS else 0):
            yield split(synthetic.random_scene(SYNTHETIC_SEED + GRAY_SEED_OFFSET + 1000 * b + i,
                                               background=name, grayscale=True))
        for i in range(n_empty):
            table_rng = np.random.default_rng(SYNTHETIC_SEED + 1000 * (1 + b) + i)
            table = synthetic.make_background(name, table_rng)
            rgb, _ = synthetic.render([], table, table_rng, noise=2.0)
            empty = np.zeros(rgb.shape[:2], bool)
            yield rgb, empty, empty


def synthetic_set(border_fraction: float, n_scenes: int = SYNTHETIC_SCENES,
                  n_empty: int = EMPTY_PER_BACKGROUND, seed: int = 0,
                  n_gray: int = GRAY_PER_BACKGROUND):
    """``(X, y)`` of generated scenes and empty tables (see the module's docstring)."""
    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for rgb, target, other in synthetic_frames(n_scenes, n_empty, n_gray):
        x, y = frame_samples(rgb, target | other, border_fraction, rng)
        xs.append(x)
        ys.append(y)
    return np.concatenate(xs), np.concatenate(ys)


def train(x: np.ndarray, y: np.ndarray, hidden: Sequence[int] = HIDDEN,
          iterations: int = ITERATIONS) -> PixelModel:
    """Fit the network (targets -1 table, +1 object) and return its :class:`PixelModel`; the
    same samples give the same model (the module docstring)."""
    ann = cv2.ml.ANN_MLP_create()
    ann.setLayerSizes(np.array([x.shape[1], *hidden, 1], np.int32))
    ann.setActivationFunction(cv2.ml.ANN_MLP_SIGMOID_SYM, 1.0, 1.0)
    ann.setTrainMethod(cv2.ml.ANN_MLP_RPROP)
    ann.setTermCriteria((cv2.TERM_CRITERIA_MAX_ITER + cv2.TERM_CRITERIA_EPS, iterations, 1e-5))
    target = (2.0 * y - 1.0).reshape(-1, 1).astype(np.float32)
    ann.train(np.ascontiguousarray(x, np.float32), cv2.ml.ROW_SAMPLE, target)
    return PixelModel.from_ann(ann)


def accuracy(model: PixelModel, x: np.ndarray, y: np.ndarray) -> float:
    """The share of samples the model classifies right."""
    return float(((model.decision(x) > 0) == (y > 0.5)).mean())
