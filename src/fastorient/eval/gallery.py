"""Galleries of overlays: the worst trials of each mode, and trials picked at random.

A trial is run again (a chunk's records depend only on its names and repetition number, so the
frames are the same ones) with its frames kept; the tile shows the frame nearest the end of the
reach whose own class is the trial's (the trial's class is its most frequent frame class), with:

- the true object outline in magenta and its true long axis as a thin white line;
- the table pixels in the object's cast shadow outlined in light blue;
- FastOrient's target in cyan, its object axis in blue and the gripper axis in yellow
  (:func:`fastorient.vision.overlay.draw_overlay`);
- the title: trial, detection class, orientation class and error.

Worst first: a target that is not the object, then nothing found, then partial detections by
lowest IoU, then complete ones by largest orientation error; at most two of a setup.
"""
from __future__ import annotations

import math
import random
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fastorient.eval.detection import mask_axis  # noqa: E402
from fastorient.eval.main_eval import MainChunk, build_chunk_scene, make_detectors, run_repetition  # noqa: E402
from fastorient.vision.overlay import draw_overlay  # noqa: E402

_RANK = {"incorrect": 0, "none": 1, "complete": 3}


def _badness(r: dict) -> tuple:
    rank = _RANK.get(r["detection"], 2)
    if rank == 0:
        return (0, -(r.get("detected_frac") or 0.0))
    if rank == 2:
        return (2, r.get("iou") or 0.0)
    return (rank, -(r.get("error_deg") or 0.0))


def worst(records: list, mode: str, n: int = 8, per_setup: int = 2) -> list:
    """The ``n`` worst main-evaluation records of ``mode`` (see the module docstring)."""
    picked, count = [], {}
    for r in sorted((r for r in records if r.get("kind") == "main" and r["mode"] == mode), key=_badness):
        if count.get(r["setup"], 0) >= per_setup:
            continue
        count[r["setup"]] = count.get(r["setup"], 0) + 1
        picked.append(r)
        if len(picked) == n:
            break
    return picked


def sample(records: list, n: int = 8, seed: int = 0) -> list:
    """``n`` main-evaluation records picked at random (seeded)."""
    pool = sorted((r for r in records if r.get("kind") == "main"), key=lambda r: r["trial_id"])
    return random.Random(seed).sample(pool, min(n, len(pool)))


_FRAMES: dict = {}


def _frames(world, record: dict, detectors: dict):
    key = (id(world), record["setup"], record["object"], record["rep"])
    if key not in _FRAMES:      # both modes' tiles of a reach come from one re-run
        if len(_FRAMES) > 24:
            _FRAMES.clear()
        chunk = MainChunk(record["setup"], record["object"], (record["rep"],))
        build_chunk_scene(world, chunk)
        _FRAMES[key] = run_repetition(world, chunk, record["rep"], detectors, keep_frames=True)[1]
    return _FRAMES[key]


def overlay(world, record: dict, detectors: dict):
    """(tile image, that frame's FrameScore, frame index) of a main-evaluation record (re-run
    in ``world``)."""
    frames = _frames(world, record, detectors)
    est = frames.estimates[record["mode"]]
    scores = frames.scores[record["mode"]]
    # the last frame of the trial's own class (the class is the most frequent one)
    k = next((i for i in reversed(range(len(scores))) if scores[i].category == record["detection"]),
             len(scores) - 1)
    img = frames.rgb[k].copy()
    true, shadow = frames.true[k], frames.shadow[k]
    for mask, colour in ((shadow, (120, 200, 255)), (true, (255, 0, 255))):
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(img, contours, -1, colour, 1, cv2.LINE_AA)
    img = draw_overlay(img, est.detections[k])
    angle, _ = mask_axis(true)
    if true.any() and math.isfinite(angle):
        ys, xs = np.nonzero(true)
        c = (xs.mean(), ys.mean())
        d = 0.45 * max(np.ptp(xs), np.ptp(ys), 20)
        p0 = (int(c[0] - d * math.cos(angle)), int(c[1] + d * math.sin(angle)))
        p1 = (int(c[0] + d * math.cos(angle)), int(c[1] - d * math.sin(angle)))
        cv2.line(img, p0, p1, (255, 255, 255), 1, cv2.LINE_AA)
    return img, scores[k], k


def gallery(world, records: list, path: Path, title: str, detectors=None, cols: int = 4) -> Path:
    """A grid of overlays of ``records`` written to ``path`` (PNG)."""
    detectors = detectors or make_detectors()
    rows = max(1, math.ceil(len(records) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.4 * cols, 4.1 * rows))
    axes = np.atleast_1d(axes).ravel()
    for ax in axes:
        ax.axis("off")
    for ax, r in zip(axes, records):
        image, frame_score, k = overlay(world, r, detectors)
        ax.imshow(image)
        err = "-" if r.get("error_deg") is None else f"{r['error_deg']:.1f} deg"
        ax.set_title(f"{r['setup']} / {r['object']} / r{r['rep']:02d} / {r['mode']}\n"
                     f"trial: detection {r['detection']}, orientation {r['orientation']} ({err})\n"
                     f"this frame ({k + 1}/15): {frame_score.category}, IoU {frame_score.iou:.2f}", fontsize=7)
    fig.suptitle(title + "\nmagenta: true outline, white: true axis, light blue: cast shadow, "
                 "cyan: FastOrient's target, blue/yellow: its object/gripper axes", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (4.1 * rows)), h_pad=1.0)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


__all__ = ["worst", "sample", "overlay", "gallery"]
