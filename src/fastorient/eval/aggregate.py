"""Figures from trials.jsonl records: shares per category, setup and mode; repeatability; grasps.

Pure functions of the records (dicts as :mod:`fastorient.eval.main_eval` and
:mod:`fastorient.eval.grasp_test` write them), so the report and the plots agree with the file.
"""
from __future__ import annotations

from collections import Counter, defaultdict
from typing import Iterable, Optional

import numpy as np

from fastorient.eval.detection import DETECTION_CATEGORIES, ORIENTATION_CATEGORIES
from fastorient.sim.setups import SETUP_KEYS

DETECTED = ("complete", "shadows", "illumination", "gray_parts", "background")


def main_records(records: Iterable[dict], mode: Optional[str] = None, setup: Optional[str] = None) -> list:
    return [r for r in records if r.get("kind") == "main" and (mode is None or r["mode"] == mode)
            and (setup is None or r["setup"] == setup)]


def shares(records: list, key: str, categories) -> dict:
    """{category: % of records} (0 for absent ones); {} for no records."""
    if not records:
        return {}
    c = Counter(r[key] for r in records)
    return {k: 100.0 * c.get(k, 0) / len(records) for k in categories}


def detection_shares(records: list) -> dict:
    """Detection shares plus ``detected`` (complete or partial, the paper's "detected")."""
    s = shares(records, "detection", DETECTION_CATEGORIES)
    if s:
        s["detected"] = sum(s[k] for k in DETECTED)
    return s


def orientation_shares(records: list) -> dict:
    return shares(records, "orientation", ORIENTATION_CATEGORIES)


def orientation_given_detection(records: list) -> dict:
    """{detection class: (n, orientation shares)} as the paper splits them."""
    out = {}
    for cls in DETECTION_CATEGORIES:
        sub = [r for r in records if r["detection"] == cls]
        if sub:
            out[cls] = (len(sub), orientation_shares(sub))
    return out


def relative_angles(records: list) -> dict:
    """{(setup, object): relative angles (deg)} over the repetitions, like the paper's boxplots.

    Each repetition's estimate minus the object's true angle in it (the placement changes a
    little between repetitions), then minus the median of that over the repetitions, so every
    box starts from zero; wrapped into [-90, 90).
    """
    groups = defaultdict(list)
    for r in records:
        if r.get("signed_error_deg") is not None and r["detection"] != "incorrect":
            groups[(r["setup"], r["object"])].append(float(r["signed_error_deg"]))
    out = {}
    for key, values in groups.items():
        v = np.asarray(values)
        med = float(np.median(v))
        out[key] = list((v - med + 90.0) % 180.0 - 90.0)
    return out


def repeatability_summary(records: list, limit_deg: float = 4.0) -> dict:
    """Per setup: objects with at least 3 estimates, median range, share within ``limit_deg``."""
    rel = relative_angles(records)
    round_objects = {r["object"] for r in records if r.get("round_object")}
    out = {}
    for setup in SETUP_KEYS:
        ranges = {o: float(np.ptp(v)) for (s, o), v in rel.items() if s == setup and len(v) >= 3}
        elongated = {o: x for o, x in ranges.items() if o not in round_objects}
        if not ranges:
            continue
        out[setup] = {
            "objects": len(ranges),
            "median_range_deg": float(np.median(list(ranges.values()))),
            "within_pct": 100.0 * sum(x <= limit_deg for x in ranges.values()) / len(ranges),
            "elongated_within_pct": (100.0 * sum(x <= limit_deg for x in elongated.values()) / len(elongated))
            if elongated else None,
            "max_range_deg": max(ranges.values()),
            "worst_object": max(ranges, key=ranges.get),
        }
    return out


def grasp_records(records: Iterable[dict], variant: Optional[str] = None, mode: Optional[str] = None) -> list:
    return [r for r in records if r.get("kind") == "grasp" and (variant is None or r["variant"] == variant)
            and (mode is None or r["mode"] == mode)]


def grasp_summary(records: list) -> dict:
    """Grasp shares (%) of a group: possible (the paper's check) and lifted (held at 8 cm)."""
    if not records:
        return {}
    n = len(records)
    return {"trials": n,
            "possible_pct": 100.0 * sum(bool(r["grasp_possible"]) for r in records) / n,
            "lifted_pct": 100.0 * sum(bool(r["grasp_success"]) for r in records) / n,
            "found_pct": 100.0 * sum(bool(r["found"]) for r in records) / n}


def departures(records: list, paper_by_setup: dict, threshold: float = 10.0) -> list:
    """Setups where paper mode's detected share is more than ``threshold`` points from the
    paper's, with what the records say about the misses."""
    out = []
    for setup, paper_pct in paper_by_setup.items():
        sub = main_records(records, "paper", setup)
        if not sub:
            continue
        det = detection_shares(sub)
        diff = det["detected"] - paper_pct
        if abs(diff) <= threshold:
            continue
        missed = [r for r in sub if r["detection"] in ("none", "incorrect")]
        wrong = [r for r in missed if r["detection"] == "incorrect"]
        by_object = Counter(r["object"] for r in missed)
        dark = [r["dark_rule_frames"] for r in sub if r.get("dark_rule_frames") is not None]
        out.append({
            "setup": setup, "paper_pct": paper_pct, "paper_mode_pct": det["detected"], "diff": diff,
            "none_pct": det["none"], "incorrect_pct": det["incorrect"],
            "wrong_target_area_pct": 100.0 * float(np.mean([r["detected_frac"] for r in wrong]))
            if wrong else None,
            "dark_rule_pct": 100.0 * float(np.mean(dark)) / 15.0 if dark else None,
            "most_missed": by_object.most_common(6),
            "missed_grayscale_pct": 100.0 * sum(r["object"] in _GRAYSCALE for r in missed) / len(missed)
            if missed else None,
        })
    return out


def _grayscale_objects() -> set:
    from fastorient.sim.objects import OBJECTS
    return {n for n, s in OBJECTS.items() if s.grayscale}


_GRAYSCALE = _grayscale_objects()


__all__ = ["main_records", "shares", "detection_shares", "orientation_shares",
           "orientation_given_detection", "relative_angles", "repeatability_summary",
           "grasp_records", "grasp_summary", "departures", "DETECTED"]
