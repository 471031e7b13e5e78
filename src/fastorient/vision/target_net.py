"""Improved mode's learned target: a small convolutional network over the learned cue's
features (a ROS-free step).

The learned cue (:mod:`fastorient.vision.pixels`) decides each pixel alone, from features
measured against the border band. It cannot see a shape, so it seldom mends a part that the
colour cues found (a spoon's bowl without its handle, the shaded flank of a white cup), and it
does not tell the object nearest the centre from one that touches it. This network looks at
the same 17 feature planes (:data:`~fastorient.vision.pixels.FEATURES`, the working image's,
resampled to :data:`NET_SIZE`) and at each pixel's place in the frame, over a field of about
90 of its 160 pixels across, and gives two maps:

- *target*: the pixels of the object that the camera is pointed at (the one nearest the
  centre, as the scenes of its training define it);
- *object*: the pixels of any object.

It is a U-Net of four levels (12, 24, 48 and 48 channels; 3x3 convolutions, batch norm, ReLU,
max pooling and nearest upsampling; about 173,000 weights), trained with PyTorch on the
project's own tuning pool only (:mod:`fastorient.eval.holdout.net_training`,
``make target-net``; the held-out pool is never read), and run by OpenCV's dnn module from :data:`MODEL_PATH` (ONNX). Features
measured against the table, rather than the image's colours, are what lets it carry over to
tables and objects it has never seen: the same network on RGB did better on the tuning pool
and far worse on the held-out one (docs/hard_cases.md, "The learned target").
"""
from __future__ import annotations

import functools
import hashlib
import os
import threading
import warnings
from typing import Optional, Tuple

import cv2
import numpy as np

from fastorient.vision.pixels import FEATURES, pixel_features

#: The shipped network (written by ``make target-net``).
MODEL_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "target_net.onnx")
#: An environment variable naming another ONNX file to run instead of :data:`MODEL_PATH`: a
#: variant written by ``bench/train_target_net.py --out`` is measured on the pools
#: (``bench/holdout.py --target-net``) without replacing the shipped file.
NET_ENV = "FASTORIENT_TARGET_NET"
#: The network's input and output size (width, height); the features are resampled to it.
NET_SIZE = (160, 120)
#: Its input planes: the learned cue's features, then each pixel's x and y in -1..1.
N_INPUTS = len(FEATURES) + 2
#: Its output planes, in order.
OUTPUTS = ("target", "object")
#: It is trained on the working images of 640x480 frames (213x160); a working image under
#: half of NET_SIZE on either side (a frame under about 240x180) is too far from that, and
#: the network is not asked (in uniform noise of 76x94 it found a "target").
MIN_WORK_SIZE = (NET_SIZE[0] // 2, NET_SIZE[1] // 2)


@functools.lru_cache(maxsize=4)
def _coordinates(width: int, height: int) -> np.ndarray:
    """2xHxW: each pixel's x and y, -1 at the first column (row) and +1 at the last."""
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float32)
    out = np.stack([xs / (width - 1) * 2.0 - 1.0, ys / (height - 1) * 2.0 - 1.0])
    out.flags.writeable = False
    return out


def resample(planes: np.ndarray, size: Tuple[int, int] = NET_SIZE) -> np.ndarray:
    """HxWxC float32 planes -> CxH'xW' at ``size`` by area averages (OpenCV's area resampling
    takes at most four channels at a time)."""
    groups = [cv2.resize(np.ascontiguousarray(planes[..., k:k + 4]), size,
                         interpolation=cv2.INTER_AREA) for k in range(0, planes.shape[2], 4)]
    return np.concatenate([g.reshape(size[1], size[0], -1) for g in groups], axis=2).transpose(2, 0, 1)


def net_input(work: np.ndarray, border_fraction: float) -> np.ndarray:
    """The network's input for a working image (HxWx3 uint8 RGB): 1 x :data:`N_INPUTS` x
    NET_SIZE[1] x NET_SIZE[0] float32."""
    features = resample(pixel_features(work, border_fraction))
    return np.concatenate([features, _coordinates(*NET_SIZE)])[None].astype(np.float32)


class TargetNet:
    """The network of an ONNX file, run by ``cv2.dnn``. A ``cv2.dnn.Net`` holds its input and
    its buffers, so one call runs at a time (a node's image callback and its estimate service
    run on threads of their own)."""

    def __init__(self, path: str = MODEL_PATH) -> None:
        if not os.path.isfile(path):
            raise OSError(f"no such file: {path}")
        self.path = path
        self._lock = threading.Lock()
        self._net = cv2.dnn.readNetFromONNX(path)
        probe = self.logits(np.zeros((1, N_INPUTS, NET_SIZE[1], NET_SIZE[0]), np.float32))
        if probe.shape != (len(OUTPUTS), NET_SIZE[1], NET_SIZE[0]):
            raise ValueError(f"the network in {path} gives {probe.shape}, not "
                             f"{(len(OUTPUTS), NET_SIZE[1], NET_SIZE[0])}: run `make target-net`")

    def logits(self, blob: np.ndarray) -> np.ndarray:
        """The network's output planes (len(OUTPUTS) x H x W logits) for an input blob."""
        with self._lock:
            self._net.setInput(blob)
            return self._net.forward()[0].copy()

    def maps(self, work: np.ndarray, border_fraction: float) -> np.ndarray:
        """The target and object decisions at every pixel of ``work`` (2 x H x W float32,
        logits resampled to the working image; > 0 = target, object)."""
        out = self.logits(net_input(work, border_fraction))
        h, w = work.shape[:2]
        return np.stack([cv2.resize(plane, (w, h), interpolation=cv2.INTER_LINEAR) for plane in out])


def network_path() -> str:
    """The network file that :func:`default_net` loads: :data:`NET_ENV`'s, or else
    :data:`MODEL_PATH`."""
    return os.environ.get(NET_ENV) or MODEL_PATH


def describe_network() -> str:
    """:func:`network_path` and the first 12 hex digits of its file's SHA-256, for reports."""
    path = network_path()
    try:
        with open(path, "rb") as fh:
            return f"{path} (sha256 {hashlib.sha256(fh.read()).hexdigest()[:12]})"
    except OSError as err:
        return f"{path} (unreadable: {err.strerror})"


@functools.lru_cache(maxsize=1)
def default_net() -> Optional[TargetNet]:
    """The network of :func:`network_path` (the shipped one unless :data:`NET_ENV` names
    another), loaded once; None, with a warning, when it is missing or unreadable (the detector
    then goes on without it)."""
    path = network_path()
    try:
        return TargetNet(path)
    except (OSError, ValueError, cv2.error) as err:
        warnings.warn(f"fastorient: the learned target is off, its network {path} could "
                      f"not be read ({err}); `make target-net` writes it", RuntimeWarning,
                      stacklevel=2)
        return None


def target_maps(work: np.ndarray, border_fraction: float, net=None) -> Optional[np.ndarray]:
    """:meth:`TargetNet.maps` of ``net`` (default: :func:`default_net`); None without one, or
    when ``work`` is smaller than :data:`MIN_WORK_SIZE`."""
    h, w = work.shape[:2]
    if w < MIN_WORK_SIZE[0] or h < MIN_WORK_SIZE[1]:
        return None
    net = net or default_net()
    return None if net is None else net.maps(work, border_fraction)


def warm_up(border_fraction: float) -> None:
    """Load the network and run it once on a small frame of fixed noise, ahead of the first
    frame that asks it (cf. :func:`fastorient.vision.pixels.warm_up`)."""
    frame = np.random.default_rng(0).integers(0, 256, MIN_WORK_SIZE[::-1] + (3,), dtype=np.uint8)
    target_maps(frame, border_fraction)
