"""Improved mode's learned cue: a small per-pixel model of "object or table" (a ROS-free step).

The colour cue asks whether a pixel's colour is one of the table's; a gravel, brick, grass or
fur table has many colours, a gray object on a gray table has the table's, and the cue then
finds texture or a part of the object. This cue looks at each pixel of the working image
through features measured against the border band (the table, as in the colour cue):

- its Lab colour's distance from the band's median, in the band's own spreads;
- its texture (gradient and local spread) over the band's, and how often the band shows that
  texture at that brightness (a back-projection of the band's histogram of the two);
- the same features averaged around it, its distance from the image centre and its lightness;
- whether it lies inside an outline of the edge cue
  (:func:`~fastorient.vision.foreground.edge_mask`, closed by :data:`ENCLOSURE_CLOSE`), and how
  far the nearest edge of that cue is: a white object on a white table is its outline.

A multilayer perceptron of OpenCV's ml module, trained only on the project's own tuning pool of
rendered scenes (:mod:`fastorient.eval.holdout.pixel_training`, ``make pixel-model``), maps
them to "object" (> 0) or "table" (< 0); four of them, each trained on its own draw of the
training pixels, and their mean decides (:class:`PixelEnsemble`). The weights ship in
:data:`MODEL_PATH`; inference is numpy. The model is evaluated on every :data:`STRIDE`-th
pixel of each row and column and its output resampled to the working image.
"""
from __future__ import annotations

import functools
import os
import warnings
from typing import Optional, Sequence

import cv2
import numpy as np

from fastorient.vision.background import band_index
from fastorient.vision.foreground import edge_gradient, edge_mask
from fastorient.vision.kernels import SQUARE

#: The features, in the model's input order.
FEATURES = (
    "L_z", "a_z", "b_z", "lab_distance", "gradient", "texture_5", "texture_11", "spread_7",
    "band_texture", "band_texture_around", "lab_distance_7", "lab_distance_17",
    "centre_distance", "lightness", "enclosed", "edge_distance", "lab_distance_33",
)
#: The shipped model (written by ``make pixel-model``).
MODEL_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "pixel_model.npz")
#: The model is evaluated on every STRIDE-th pixel of the working image (1/4 of its pixels).
STRIDE = 2
#: Band pixels read for the band's statistics: at most about this many, on a regular stride.
BAND_SAMPLES = 1500
#: Floors of the band's spreads (Lab levels; gradient and spread levels), against a flat table.
_LAB_FLOOR = np.array([3.0, 2.0, 2.0], np.float32)
_TEXTURE_FLOOR = 4.0
_SPREAD_FLOOR = 2.0
#: The closing (pixels) that joins an outline's gaps for the "enclosed" feature.
ENCLOSURE_CLOSE = 5
#: Features are clipped to +-this (a saturated pixel, a division by a floor).
_CLIP = 30.0


def _band(shape, border_fraction: float) -> np.ndarray:
    h, w = shape[:2]
    index = band_index(h, w, max(1, int(round(border_fraction * min(h, w)))))
    return index[::max(1, index.size // BAND_SAMPLES)]


def _back_projection(image: np.ndarray, channels, band_mask: np.ndarray, bins) -> np.ndarray:
    """How often the band shows each pixel's value (0..1, 1 = the band's most common bin), of
    one or two channels.

    Not three: OpenCV's Python binding turns a 3-D histogram (an (8, 8, 8) array) into an 8x8
    Mat of 8 channels, and ``calcBackProject`` then reads the wrong cells (opencv/opencv#19001,
    #29938). The band's Lab colour back-projected so was 0 at every pixel; those four features
    were dropped (the model had learned nothing from them, see README, "The learned cue")."""
    if len(channels) > 2:
        raise ValueError("a back-projection of more than two channels goes wrong in cv2")
    ranges = [0, 256] * len(channels)
    hist = cv2.calcHist([image], list(channels), band_mask, list(bins), ranges)
    peak = float(hist.max())
    hist *= 255.0 / max(peak, 1.0)
    return cv2.calcBackProject([image], list(channels), hist, ranges, 1).astype(np.float32) / 255.0


def pixel_features(work: np.ndarray, border_fraction: float, stride: int = 1) -> np.ndarray:
    """The :data:`FEATURES` of every ``stride``-th pixel of each row and column of ``work``
    (HxWx3 uint8 RGB): (H / stride)x(W / stride)xF float32."""
    h, w = work.shape[:2]
    index = _band(work.shape, border_fraction)
    band_mask = np.zeros((h, w), np.uint8)
    band_mask.reshape(-1)[index] = 1
    lab8 = cv2.cvtColor(work, cv2.COLOR_RGB2Lab)
    lab = lab8.astype(np.float32)
    samples = lab.reshape(-1, 3)[index]
    median = np.median(samples, axis=0)
    spread = np.median(np.abs(samples - median), axis=0) * 1.4826 + _LAB_FLOOR
    z = (lab - median) / spread
    distance = np.log1p(np.minimum(np.sqrt((z * z).sum(axis=2)), 20.0))
    lightness = lab[..., 0]
    grad = cv2.magnitude(cv2.Sobel(lightness, cv2.CV_32F, 1, 0, ksize=3),
                         cv2.Sobel(lightness, cv2.CV_32F, 0, 1, ksize=3))
    texture5, texture11 = cv2.blur(grad, (5, 5)), cv2.blur(grad, (11, 11))
    mean7 = cv2.blur(lightness, (7, 7))
    spread7 = cv2.sqrt(cv2.max(cv2.blur(lightness * lightness, (7, 7)) - mean7 * mean7, 0.0))
    flat = lambda a: a.reshape(-1)[index]  # noqa: E731
    level = lambda a, q: float(np.percentile(flat(a), q))  # noqa: E731
    # the band's texture at each brightness: (L, log texture) histogram back-projected
    texture_q = np.clip(np.log1p(texture5) * 40.0, 0, 255).astype(np.uint8)
    pair = cv2.merge([lab8[..., 0], texture_q])
    band_texture = _back_projection(pair, (0, 1), band_mask, (16, 16))
    centre = _centre_distance(h, w)
    # the outlines around it: whether it lies inside a closed outline sharper than the band's
    # texture (the edge cue's), and how far the nearest such edge is
    edges = edge_gradient(work, border_fraction)
    enclosed = edge_mask(work, border_fraction, ENCLOSURE_CLOSE, 0, edges)
    enclosed = cv2.blur(enclosed.astype(np.float32) / 255.0, (9, 9))
    off_edge = cv2.compare(edges[0], edges[1], cv2.CMP_LE)
    edge_distance = np.log1p(cv2.distanceTransform(off_edge, cv2.DIST_L2, 3) / 4.0)
    planes = (
        z[..., 0], z[..., 1], z[..., 2], distance,
        np.log1p(grad / (level(grad, 75) + _TEXTURE_FLOOR)),
        np.log1p(texture5 / (level(texture5, 50) + _TEXTURE_FLOOR)),
        np.log1p(texture11 / (level(texture11, 50) + _TEXTURE_FLOOR)),
        np.log1p(spread7 / (level(spread7, 50) + _SPREAD_FLOOR)),
        band_texture, cv2.blur(band_texture, (9, 9)),
        cv2.blur(distance, (7, 7)), cv2.blur(distance, (17, 17)),
        centre, lightness / 255.0, enclosed, edge_distance, cv2.blur(distance, (33, 33)),
    )
    out = np.stack([plane[::stride, ::stride] for plane in planes], axis=2)
    return np.clip(out, -_CLIP, _CLIP, out=out)


@functools.lru_cache(maxsize=4)
def _centre_distance(h: int, w: int) -> np.ndarray:
    """Each pixel's distance from the image centre, in half widths (read-only, per size)."""
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    out = np.hypot((xx - (w - 1) / 2.0) / (w / 2.0), (yy - (h - 1) / 2.0) / (w / 2.0))
    out.flags.writeable = False
    return out


class PixelModel:
    """A multilayer perceptron with OpenCV's symmetric sigmoid (``tanh(x / 2)``) on every
    layer, and its input and output scaling (the layout of ``cv2.ml.ANN_MLP``'s weights)."""

    def __init__(self, in_scale, in_shift, layers: Sequence, out_scale: float, out_shift: float,
                 features: Sequence[str] = FEATURES) -> None:
        self.in_scale = np.asarray(in_scale, np.float32)
        self.in_shift = np.asarray(in_shift, np.float32)
        self.layers = [(np.asarray(w, np.float32), np.asarray(b, np.float32)) for w, b in layers]
        self.out_scale, self.out_shift = float(out_scale), float(out_shift)
        self.features = tuple(features)
        if self.features != FEATURES:
            raise ValueError(f"the pixel model was trained on features {self.features}, "
                             f"this code computes {FEATURES}: run `make pixel-model`")
        if self.in_scale.shape != (len(FEATURES),) or self.layers[0][0].shape[0] != len(FEATURES):
            raise ValueError("the pixel model's input size is not the number of features")

    @classmethod
    def from_ann(cls, ann) -> "PixelModel":
        """The weights of a trained ``cv2.ml.ANN_MLP`` (symmetric sigmoid, alpha = beta = 1)."""
        n = len(ann.getLayerSizes().ravel())
        scale_in = ann.getWeights(0).ravel()
        layers = [(ann.getWeights(i)[:-1], ann.getWeights(i)[-1]) for i in range(1, n)]
        scale_out = ann.getWeights(n).ravel()
        return cls(scale_in[0::2], scale_in[1::2], layers, scale_out[0], scale_out[1])

    def arrays(self, prefix: str = "") -> dict:
        """The weights as named arrays (the layout of :meth:`save`), names after ``prefix``."""
        arrays = {f"{prefix}w{i}": wb[0] for i, wb in enumerate(self.layers)}
        arrays.update({f"{prefix}b{i}": wb[1] for i, wb in enumerate(self.layers)})
        arrays.update({f"{prefix}in_scale": self.in_scale, f"{prefix}in_shift": self.in_shift,
                       f"{prefix}out": np.array([self.out_scale, self.out_shift], np.float32),
                       f"{prefix}features": np.array(self.features)})
        return arrays

    @classmethod
    def from_arrays(cls, f, prefix: str = "") -> "PixelModel":
        n = sum(1 for k in f if k.startswith(f"{prefix}w") and k[len(prefix) + 1:].isdigit())
        layers = [(f[f"{prefix}w{i}"], f[f"{prefix}b{i}"]) for i in range(n)]
        out = f[f"{prefix}out"]
        return cls(f[f"{prefix}in_scale"], f[f"{prefix}in_shift"], layers, out[0], out[1],
                   tuple(str(s) for s in f[f"{prefix}features"]))

    def save(self, path) -> None:
        np.savez_compressed(path, **self.arrays())

    @classmethod
    def load(cls, path) -> "PixelModel":
        with np.load(path, allow_pickle=False) as f:
            return cls.from_arrays(f)

    def decision(self, x: np.ndarray) -> np.ndarray:
        """NxF features -> N values, > 0 for "object"."""
        a = x * self.in_scale + self.in_shift
        for weights, bias in self.layers:
            a = np.tanh(0.5 * (a @ weights + bias))
        return a[:, 0] * self.out_scale + self.out_shift

    def object_map(self, work: np.ndarray, border_fraction: float) -> np.ndarray:
        """The decision for every pixel of ``work`` (HxW float32, > 0 = object)."""
        return _object_map(self.decision, work, border_fraction)


def _object_map(decision, work: np.ndarray, border_fraction: float) -> np.ndarray:
    """``decision`` (NxF features -> N values) for every pixel of ``work``, evaluated on every
    :data:`STRIDE`-th pixel and resampled (HxW float32)."""
    h, w = work.shape[:2]
    grid = pixel_features(work, border_fraction, STRIDE)
    gh, gw = grid.shape[:2]
    values = decision(grid.reshape(gh * gw, -1)).reshape(gh, gw).astype(np.float32)
    return cv2.resize(values, (w, h), interpolation=cv2.INTER_LINEAR)


class PixelEnsemble:
    """Several :class:`PixelModel` networks, trained on different draws of the training pixels;
    the cue is their mean decision. One network's figures on the held-out pool moved by up to
    2.6 points from one draw to another (README, "Boards larger than the view, and a model of
    four networks"); their mean did better than each of its four. Its file holds each member's
    arrays after the prefix ``m<k>_``; a file of one network (no prefix) loads as one member."""

    def __init__(self, members: Sequence[PixelModel]) -> None:
        if not members:
            raise ValueError("an ensemble needs at least one network")
        self.members = list(members)

    def decision(self, x: np.ndarray) -> np.ndarray:
        """NxF features -> N values, the members' mean decision (> 0 for "object")."""
        return np.mean([m.decision(x) for m in self.members], axis=0)

    def save(self, path) -> None:
        arrays = {}
        for k, member in enumerate(self.members):
            arrays.update(member.arrays(f"m{k}_"))
        np.savez_compressed(path, **arrays)

    @classmethod
    def load(cls, path) -> "PixelEnsemble":
        with np.load(path, allow_pickle=False) as f:
            n = sum(1 for k in f.files if k.startswith("m") and k.endswith("_in_scale"))
            if n == 0:
                return cls([PixelModel.from_arrays(f)])
            return cls([PixelModel.from_arrays(f, f"m{k}_") for k in range(n)])

    def object_map(self, work: np.ndarray, border_fraction: float) -> np.ndarray:
        """The mean decision for every pixel of ``work`` (the features computed once)."""
        return _object_map(self.decision, work, border_fraction)


@functools.lru_cache(maxsize=1)
def default_model() -> Optional[PixelEnsemble]:
    """The shipped model (:data:`MODEL_PATH`), loaded once; None, with a warning, when it is
    missing or unreadable (the detector then goes on without the learned cue)."""
    try:
        return PixelEnsemble.load(MODEL_PATH)
    except (OSError, ValueError, KeyError) as err:
        warnings.warn(f"fastorient: the learned cue is off, its model {MODEL_PATH} could not be "
                      f"read ({err}); `make pixel-model` writes it", RuntimeWarning, stacklevel=2)
        return None


def warm_up(border_fraction: float) -> None:
    """Pay once, ahead of the first frame that asks the cue, what that frame pays in a new
    process: the model's loading and OpenCV's tables of its 8-bit RGB -> Lab conversion, built
    on their first use (about 160 ms here, against 7-20 ms for the cue's later frames). The
    cue runs once on a small frame of fixed noise."""
    frame = np.random.default_rng(0).integers(0, 256, (48, 64, 3), dtype=np.uint8)
    object_values(frame, border_fraction)


def object_values(work: np.ndarray, border_fraction: float,
                  model=None) -> Optional[np.ndarray]:
    """The model's (default: :func:`default_model`) decision for every pixel of ``work``
    (HxW float32, > 0 = object); None when there is no model."""
    model = model or default_model()
    return None if model is None else model.object_map(work, border_fraction)


def object_mask(values: np.ndarray) -> np.ndarray:
    """The pixels of a decision map (:func:`object_values`) that are "object" (uint8 0/255),
    opened and closed by 3x3."""
    mask = cv2.compare(values, 0.0, cv2.CMP_GT)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, SQUARE)
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, SQUARE)
