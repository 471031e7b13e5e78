"""The paper's published figures (Evaluation, "Results and discussion"), for the report.

Detection: 94.8% of the 1560 reaches detected (complete or partial); 56.3% complete, 2.63%
partial by shadows, 16% by illumination, 19.9% by gray parts, 5.19% none. Per setup only the
share detected is given: all with the Beige Table, White and Open Lab 1, 96% with Dark and
"Open Lab 1" (named twice; the mean of the six, 94.8%, needs the second to be Open Lab 2), 77%
with the Desk. Orientation, per detection class: complete -> all aligned; shadows 70% aligned,
30% incorrect; illumination ~50% aligned, 35% affected, 15% incorrect; gray parts ~55% / 40% /
5%; none -> none. Grasps in V-REP: 91.1%. Repeatability: "for most of the cases" within a 4
degree range over the ten repetitions; outliers within -2..2 degrees in setups 3, 5, 6 and
-4..8 degrees in the others.
"""
from __future__ import annotations

DETECTED_PCT = 94.8
DETECTION_PCT = {"complete": 56.3, "shadows": 2.63, "illumination": 16.0, "gray_parts": 19.9,
                 "none": 5.19}
DETECTED_BY_SETUP_PCT = {"beige_top": 100.0, "white_top_lateral": 100.0, "desk_lateral": 77.0,
                         "dark_top_lateral": 96.0, "open_lab_1": 100.0, "open_lab_2": 96.0}
#: Orientation shares within each detection class (aligned, affected, incorrect).
ORIENTATION_GIVEN_DETECTION = {"complete": (1.0, 0.0, 0.0), "shadows": (0.70, 0.0, 0.30),
                               "illumination": (0.50, 0.35, 0.15), "gray_parts": (0.55, 0.40, 0.05)}
GRASP_SUCCESS_PCT = 91.1
REPEATABILITY_RANGE_DEG = 4.0


def orientation_pct() -> dict:
    """The paper's overall orientation shares, from its detection shares and the splits above."""
    out = {"aligned": 0.0, "affected": 0.0, "incorrect": 0.0, "none": DETECTION_PCT["none"]}
    for cls, (al, af, inc) in ORIENTATION_GIVEN_DETECTION.items():
        out["aligned"] += DETECTION_PCT[cls] * al
        out["affected"] += DETECTION_PCT[cls] * af
        out["incorrect"] += DETECTION_PCT[cls] * inc
    return {k: round(v, 2) for k, v in out.items()}


__all__ = ["DETECTED_PCT", "DETECTION_PCT", "DETECTED_BY_SETUP_PCT", "ORIENTATION_GIVEN_DETECTION",
           "GRASP_SUCCESS_PCT", "REPEATABILITY_RANGE_DEG", "orientation_pct"]
