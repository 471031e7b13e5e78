"""The scoring rules of the hard cases, the per-class table and the report (``holdout.md``).

Rules (one frame, one detection):

- truth: the target's visible pixels in PyBullet's segmentation buffer; its long axis is
  :func:`fastorient.vision.synthetic.mask_orientation` of that mask; it is *elongated* when
  the elongation (major / minor axis) is at least 1.5;
- ``none``: nothing found;
- ``incorrect``: found, but at most half of the detected mask is the target (it is mostly the
  table, another object or a union of touching objects): counted as not detected;
- ``partial``: found, mostly the target, IoU with the target's mask under 0.5: not detected;
- ``complete``: IoU >= 0.5 (which also means more than half of the detected mask is the
  target): **detected**;
- **within 10 deg**: elongated, detected, and the axial difference between the detected and
  the true long axis at most 10 degrees. Its rate is over the elongated cases (a miss counts
  as a failure).

In the paper's terms (its Section IV, where a detection counts when the object is found, in
full or in part, and an orientation allows the grasp within 20 degrees), beside the rules above:

- *found on the target*: ``complete`` or ``partial`` (the paper's "detected", 94.8%, counts its
  partial detections);
- *axis within 10 deg* / *within 20 deg*: elongated, found on the target, and the axis within
  10 (:data:`TOLERANCE_DEG`) or 20 (:data:`PAPER_TOLERANCE_DEG`: the paper's "grasping is still
  allowed") degrees, over the elongated cases. A part with the object's axis passes these.

``covers_view`` (the object covers the whole frame, no table is seen): there is no outline and
no axis to find in that frame; a wrist controller should keep its last estimate. Its row
reports how often something is found (``found %``) and is left out of the totals.
"""
from __future__ import annotations

import math
from collections import defaultdict

import numpy as np

from fastorient.vision.axial import axial_difference

IOU_DETECTED = 0.5
TOLERANCE_DEG = 10.0
PAPER_TOLERANCE_DEG = 20.0
#: The categories of a detection on the target, in the paper's terms.
ON_TARGET = ("complete", "partial")


def score_masks(found: bool, det_mask, angle: float, target: np.ndarray, other: np.ndarray,
                truth: dict) -> dict:
    """The score row of one detection given as its mask and angle (see the module rules)."""
    row = {"found": bool(found), "iou": 0.0, "precision": 0.0, "other_share": 0.0,
           "error_deg": None, "angle": None}
    if found and det_mask is not None and det_mask.any():
        det = det_mask.astype(bool)
        inter = int((det & target).sum())
        union = int((det | target).sum())
        n = int(det.sum())
        row["iou"] = inter / union if union else 0.0
        row["precision"] = inter / n
        row["other_share"] = int((det & other).sum()) / n
        row["angle"] = float(angle)
        if truth.get("angle") is not None and math.isfinite(angle):
            row["error_deg"] = abs(math.degrees(float(axial_difference(angle, truth["angle"]))))
    if not row["found"]:
        row["category"] = "none"
    elif row["precision"] <= 0.5:
        row["category"] = "incorrect"
    elif row["iou"] < IOU_DETECTED:
        row["category"] = "partial"
    else:
        row["category"] = "complete"
    row["detected"] = row["category"] == "complete"
    row["elongated"] = bool(truth.get("elongated"))
    row["within10"] = bool(row["elongated"] and row["detected"] and row["error_deg"] is not None
                           and row["error_deg"] <= TOLERANCE_DEG)
    return row


def score_detection(det, target: np.ndarray, other: np.ndarray, truth: dict) -> dict:
    """The score row of a :class:`fastorient.Detection`."""
    return score_masks(det.found, det.mask, det.object_angle, target, other, truth)


def summarise(results, informational=()) -> dict:
    """{mode: {cls: stats, "total": stats}} from (meta, {mode: row}) pairs."""
    rows = defaultdict(lambda: defaultdict(list))
    for meta, by_mode in results:
        for mode, row in by_mode.items():
            rows[mode][meta["cls"]].append(row)
    out = {}
    for mode, by_cls in rows.items():
        out[mode] = {cls: _stats(r) for cls, r in by_cls.items()}
        scored = [r for cls, rs in by_cls.items() if cls not in informational for r in rs]
        out[mode]["total"] = _stats(scored)
    return out


def _pct(k, n):
    return 100.0 * k / n if n else float("nan")


def _stats(rows) -> dict:
    n = len(rows)
    el = [r for r in rows if r["elongated"]]
    cats = defaultdict(int)
    for r in rows:
        cats[r["category"]] += 1
    errs = [r["error_deg"] for r in el if r["detected"] and r["error_deg"] is not None]

    def axis_within(tolerance):
        return _pct(sum(r["category"] in ON_TARGET and r["error_deg"] is not None
                        and r["error_deg"] <= tolerance for r in el), len(el))

    return {"n": n, "found_pct": _pct(sum(r["found"] for r in rows), n),
            "on_target_pct": _pct(sum(r["category"] in ON_TARGET for r in rows), n),
            "axis10_pct": axis_within(TOLERANCE_DEG), "axis20_pct": axis_within(PAPER_TOLERANCE_DEG),
            "detected_pct": _pct(sum(r["detected"] for r in rows), n),
            "elongated_n": len(el), "within10_pct": _pct(sum(r["within10"] for r in el), len(el)),
            "median_error_deg": float(np.median(errs)) if errs else float("nan"),
            "categories": dict(cats)}


def _f(v) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.1f}"


def table(summary: dict, classes, informational=()) -> str:
    """The per-class table (markdown, also readable in a terminal)."""
    modes = [m for m in ("improved", "paper") if m in summary]
    head = "| class | n | " + " | ".join(
        f"{m} detected % | {m} elongated n | {m} within 10° %" for m in modes) + " |"
    lines = [head, "|" + "---|" * (2 + 3 * len(modes))]
    for cls in list(classes) + ["total"]:
        if not any(cls in summary[m] for m in modes):
            continue
        first = summary[modes[0]][cls]
        label = cls + (" (found %, not in total)" if cls in informational else "")
        cells = []
        for m in modes:
            s = summary[m][cls]
            det = s["found_pct"] if cls in informational else s["detected_pct"]
            cells += [_f(det), str(s["elongated_n"]), _f(s["within10_pct"])]
        name = f"**{label}**" if cls == "total" else label
        lines.append(f"| {name} | {first['n']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def paper_terms_table(summary: dict, classes, informational=()) -> str:
    """The per-class figures in the paper's terms (module docstring), informational classes
    left out."""
    modes = [m for m in ("improved", "paper") if m in summary]
    head = "| class | n | " + " | ".join(
        f"{m} found on the target % | {m} axis within 10° % | {m} within 20° %" for m in modes) + " |"
    lines = [head, "|" + "---|" * (2 + 3 * len(modes))]
    for cls in [c for c in classes if c not in informational] + ["total"]:
        if not any(cls in summary[m] for m in modes):
            continue
        cells = []
        for m in modes:
            s = summary[m][cls]
            cells += [_f(s["on_target_pct"]), _f(s["axis10_pct"]), _f(s["axis20_pct"])]
        name = f"**{cls}**" if cls == "total" else cls
        lines.append(f"| {name} | {summary[modes[0]][cls]['n']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def categories_table(summary: dict, classes) -> str:
    """How the misses split (none / incorrect / partial) per class and mode."""
    lines = ["| class | mode | complete | partial | incorrect | none | median error (deg) |",
             "|---|---|---|---|---|---|---|"]
    for cls in list(classes) + ["total"]:
        for m in ("improved", "paper"):
            s = summary.get(m, {}).get(cls)
            if s:
                c = s["categories"]
                lines.append(f"| {cls} | {m} | {c.get('complete', 0)} | {c.get('partial', 0)} | "
                             f"{c.get('incorrect', 0)} | {c.get('none', 0)} | {_f(s['median_error_deg'])} |")
    return "\n".join(lines)
