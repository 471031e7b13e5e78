"""Training of the learned target's network (:mod:`fastorient.vision.target_net`) on the
tuning pool, with PyTorch (``make target-net``; PyTorch and onnx are needed here only).

Only the project's own scenes, as for the learned cue (:mod:`.pixel_training`):

- the ``tuning`` pool at :data:`TRAINING_SEEDS` (its procedural tables, its photographs that the
  held-out pool never uses, its objects), :data:`CASES_PER_CLASS` scenes of each class but
  ``covers_view``; the tuning results are reported on seed 0, which it does not see;
- the unit tests' generator at the learned cue's seeds (:func:`.pixel_training.synthetic_frames`):
  generated scenes, gray objects on its desk, and empty tables, whose target map is empty.

Each frame gives the network's input (:func:`~fastorient.vision.target_net.net_input`) and two
masks at :data:`~fastorient.vision.target_net.NET_SIZE`: the target's pixels and every object's.
The loss is the binary cross-entropy of both maps plus the Dice loss of the target map. The
frames are flipped left-right and up-down at random (the features and the coordinates are
flipped together, so the centre stays the centre). Training is seeded; whether a second run
gives the same bytes was not checked (PyTorch's CPU kernels do not promise the same sums), and
the shipped file is from one run.

    python bench/train_target_net.py          # make target-net
"""
from __future__ import annotations

import time
from typing import Iterable, Tuple

import cv2
import numpy as np

from fastorient.eval.holdout.pixel_training import working_image
from fastorient.vision import target_net

#: The tuning pool's seeds and scenes per class that the network is trained on.
TRAINING_SEEDS = (1, 2)
CASES_PER_CLASS = 240
#: Left out: no table in view.
LEFT_OUT = ("covers_view",)
#: The U-Net's channels at each level, and the training's schedule.
CHANNELS = (12, 24, 48, 48)
EPOCHS = 14
BATCH = 16
LEARNING_RATE = 3e-3
WEIGHT_DECAY = 1e-4
SEED = 0


def masks(target: np.ndarray, other: np.ndarray) -> np.ndarray:
    """2xHxW uint8 (0..255, area averages at NET_SIZE) of the target and of every object."""
    size = target_net.NET_SIZE
    t = cv2.resize(target.astype(np.uint8) * 255, size, interpolation=cv2.INTER_AREA)
    o = cv2.resize((target | other).astype(np.uint8) * 255, size, interpolation=cv2.INTER_AREA)
    return np.stack([t, o])


def frame_example(rgb: np.ndarray, target: np.ndarray, other: np.ndarray,
                  border_fraction: float) -> Tuple[np.ndarray, np.ndarray]:
    """``(input, masks)`` of one frame: the network's input without its coordinate planes
    (F x H x W float16) and :func:`masks`."""
    x = target_net.net_input(working_image(rgb), border_fraction)[0, :-2]
    return x.astype(np.float16), masks(target, other)


def build(frames: Iterable[Tuple[np.ndarray, np.ndarray, np.ndarray]], border_fraction: float
          ) -> Tuple[np.ndarray, np.ndarray]:
    """Stack :func:`frame_example` of ``(rgb, target, other)`` frames (bool masks)."""
    xs, ys = [], []
    for rgb, target, other in frames:
        x, y = frame_example(rgb, target, other, border_fraction)
        xs.append(x)
        ys.append(y)
    return np.stack(xs), np.stack(ys)


def make_net(n_features: int = len(target_net.FEATURES), channels=CHANNELS):
    """The U-Net (a ``torch.nn.Module`` taking the N x N_INPUTS x H x W input); its input
    normalisation (the training features' means and spreads) is part of the network."""
    import torch
    from torch import nn
    from torch.nn import functional as F

    def block(i, o):
        return nn.Sequential(nn.Conv2d(i, o, 3, padding=1), nn.BatchNorm2d(o), nn.ReLU(inplace=True),
                             nn.Conv2d(o, o, 3, padding=1), nn.BatchNorm2d(o), nn.ReLU(inplace=True))

    class UNet(nn.Module):
        def __init__(self):
            super().__init__()
            c = channels
            self.register_buffer("mean", torch.zeros(1, n_features, 1, 1))
            self.register_buffer("spread", torch.ones(1, n_features, 1, 1))
            self.e0, self.e1 = block(n_features + 2, c[0]), block(c[0], c[1])
            self.e2, self.e3 = block(c[1], c[2]), block(c[2], c[3])
            self.d2, self.d1 = block(c[3] + c[2], c[2]), block(c[2] + c[1], c[1])
            self.d0 = block(c[1] + c[0], c[0])
            self.out = nn.Conv2d(c[0], len(target_net.OUTPUTS), 1)

        def forward(self, x):
            f, xy = x[:, :n_features], x[:, n_features:]
            x = torch.cat([(f - self.mean) / self.spread, xy], 1)
            e0 = self.e0(x)
            e1 = self.e1(F.max_pool2d(e0, 2))
            e2 = self.e2(F.max_pool2d(e1, 2))
            e3 = self.e3(F.max_pool2d(e2, 2))

            def up(a):
                return F.interpolate(a, scale_factor=2, mode="nearest")
            d2 = self.d2(torch.cat([up(e3), e2], 1))
            d1 = self.d1(torch.cat([up(d2), e1], 1))
            return self.out(self.d0(torch.cat([up(d1), e0], 1)))

    return UNet()


def train(x: np.ndarray, y: np.ndarray, epochs: int = EPOCHS, log=print):
    """Fit :func:`make_net` to inputs ``x`` (N x F x H x W, no coordinate planes) and masks
    ``y`` (N x 2 x H x W uint8); return the network (in eval mode)."""
    import torch
    from torch.nn import functional as F
    torch.manual_seed(SEED)
    rng = np.random.default_rng(SEED)
    # channels-last halves the time of a step on the CPU (measured: 11 against 22 ms a frame)
    net = make_net(x.shape[1]).to(memory_format=torch.channels_last)
    sample = x[::max(1, len(x) // 300)].astype(np.float32)
    net.mean.copy_(torch.from_numpy(sample.mean(axis=(0, 2, 3))).view(1, -1, 1, 1))
    net.spread.copy_(torch.from_numpy(sample.std(axis=(0, 2, 3)) + 1e-3).view(1, -1, 1, 1))
    opt = torch.optim.AdamW(net.parameters(), LEARNING_RATE, weight_decay=WEIGHT_DECAY)
    n_batches = max(1, len(x) // BATCH)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, LEARNING_RATE, total_steps=epochs * n_batches)
    xy = torch.from_numpy(np.array(target_net._coordinates(*target_net.NET_SIZE)))
    t0 = time.time()
    for epoch in range(epochs):
        net.train()
        order = rng.permutation(len(x))
        total = 0.0
        for b in range(n_batches):
            idx = np.sort(order[b * BATCH:(b + 1) * BATCH])
            xb, yb = x[idx].astype(np.float32), y[idx].astype(np.float32) / 255.0
            if rng.random() < 0.5:
                xb, yb = xb[..., ::-1], yb[..., ::-1]
            if rng.random() < 0.5:
                xb, yb = xb[:, :, ::-1], yb[:, :, ::-1]
            xt = torch.cat([torch.from_numpy(np.ascontiguousarray(xb)),
                            xy.expand(len(idx), -1, -1, -1)], 1).contiguous(
                                memory_format=torch.channels_last)
            yt = torch.from_numpy(np.ascontiguousarray(yb))
            logits = net(xt)
            p, g = torch.sigmoid(logits[:, 0]), yt[:, 0]
            dice = 1 - (2 * (p * g).sum((1, 2)) + 1) / (p.sum((1, 2)) + g.sum((1, 2)) + 1)
            loss = F.binary_cross_entropy_with_logits(logits, yt) + dice.mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += loss.item()
        log(f"epoch {epoch + 1}/{epochs}: loss {total / n_batches:.4f}, {time.time() - t0:.0f} s")
    return net.to(memory_format=torch.contiguous_format).eval()


def export(net, path: str) -> None:
    """Write ``net`` as ONNX (opset 13, which OpenCV's dnn module reads)."""
    import torch
    blob = torch.zeros(1, target_net.N_INPUTS, target_net.NET_SIZE[1], target_net.NET_SIZE[0])
    torch.onnx.export(net, blob, path, opset_version=13, dynamo=False,
                      input_names=["features"], output_names=["logits"])
