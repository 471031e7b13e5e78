"""The gallery of the worst hard cases: each tile the rgb frame with the true outline in green,
the detected outline in red, the true long axis (green) and the detected one (red), titled with
the class, the case, the outcome, the IoU and the axis error.

Worst first: ``incorrect`` (by the least target share), then ``none``, then ``partial`` (by
lowest IoU), then detected cases by the largest axis error of elongated targets; at most
``per_class`` tiles of a class. The detection is run again on the few cases shown (detection
is deterministic), so workers need not send masks back.
"""
from __future__ import annotations

import math
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

GREEN, RED = (40, 230, 40), (255, 40, 40)
_RANK = {"incorrect": 0, "none": 1, "partial": 2, "complete": 3}


def badness(row: dict) -> tuple:
    """Sort key: smaller is worse."""
    rank = _RANK[row["category"]]
    if rank == 0:
        return (0, row["precision"])
    if rank == 2:
        return (2, row["iou"])
    if rank == 3:
        err = row["error_deg"] if row["elongated"] and row["error_deg"] is not None else 0.0
        return (3, -err)
    return (rank, 0.0)


def worst(results, mode: str, n: int = 16, per_class: int = 2, skip=()) -> list:
    """The ``n`` worst (meta, row) of ``mode``; detected cases within 10 degrees are not shown."""
    pairs = [(m, r[mode]) for m, r in results if mode in r and m["cls"] not in skip]
    pairs = [(m, r) for m, r in pairs if not (r["detected"] and (r["within10"] or not r["elongated"]))]
    picked, count = [], {}
    for meta, row in sorted(pairs, key=lambda mr: badness(mr[1])):
        if count.get(meta["cls"], 0) < per_class:
            count[meta["cls"]] = count.get(meta["cls"], 0) + 1
            picked.append((meta, row))
        if len(picked) == n:
            break
    return picked


def _axis(img, mask_or_centre, angle, half, colour):
    cx, cy = mask_or_centre
    dx, dy = math.cos(angle) * half, -math.sin(angle) * half
    cv2.line(img, (int(cx - dx), int(cy - dy)), (int(cx + dx), int(cy + dy)), colour, 2, cv2.LINE_AA)


def overlay(rgb: np.ndarray, target: np.ndarray, det_mask, det_angle, truth_angle) -> np.ndarray:
    """The tile image: true outline/axis in green, detected outline/axis in red."""
    img = rgb.copy()
    for mask, colour in ((target, GREEN), (det_mask, RED)):
        if mask is None or not mask.any():
            continue
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(img, contours, -1, colour, 2, cv2.LINE_AA)
    for mask, angle, colour in ((target, truth_angle, GREEN), (det_mask, det_angle, RED)):
        if mask is None or not mask.any() or angle is None or not math.isfinite(angle):
            continue
        ys, xs = np.nonzero(mask)
        half = 0.45 * max(np.ptp(xs), np.ptp(ys), 40)
        _axis(img, (xs.mean(), ys.mean()), angle, half, colour)
    return img


def gallery(picked, load, detect, path, title: str, cols: int = 4) -> Path:
    """Write the tiles of ``picked`` ((meta, row) pairs) to ``path``.

    ``load(meta)`` gives the case (rgb, target, ...); ``detect(case)`` its Detection.
    """
    path = Path(path)
    rows = max(1, math.ceil(len(picked) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.5 * rows))
    axes = np.atleast_1d(axes).ravel()
    for ax in axes:
        ax.axis("off")
    for ax, (meta, row) in zip(axes, picked):
        case = load(meta)
        det = detect(case)
        img = overlay(case.rgb, case.target, det.mask if det.found else None,
                      det.object_angle if det.found else None, meta["truth"].get("angle"))
        ax.imshow(img)
        err = "-" if row["error_deg"] is None else f"{row['error_deg']:.0f}°"
        el = meta["truth"].get("elongation")
        ax.set_title(f"{meta['cls']} / {meta['id'].rsplit('-', 1)[-1]} / {meta['objects'][meta['target']]['name']}\n"
                     f"{row['category']}, IoU {row['iou']:.2f}, error {err}, "
                     f"elong. {el if el is None else round(el, 1)}", fontsize=8)
    if not picked:
        axes[0].text(0.5, 0.5, "no failures", ha="center")
    fig.suptitle(title + "\ngreen: true outline and long axis; red: detected outline and axis", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
