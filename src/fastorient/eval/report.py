"""report.md: the paper's numbers beside both modes, for every category and setup.

Everything in the tables is computed from the records (:mod:`fastorient.eval.aggregate`); the
paper's numbers come from :mod:`fastorient.eval.paper_numbers`. Where paper mode departs from the
paper's detected share by more than ten points in a setup, the report lists what the records
say about the misses and the reason found for it (:data:`DEPARTURE_REASONS`, written after
looking at the overlays and the scenes; shown only for setups that do depart).
"""
from __future__ import annotations

from fastorient.eval import aggregate as agg
from fastorient.eval import detection as det
from fastorient.eval import paper_numbers as paper
from fastorient.sim.objects import OBJECTS
from fastorient.sim.setups import SETUPS, UPRIGHT

MODES = ("paper", "improved")
#: Why paper mode departs from the paper in a setup (see the module docstring). Found by
#: painting frames of each setup with the paper's first step and looking at the result
#: (the numbers quoted are from those frames, mid-reach).
PAINTING = (
    "The paper paints \"black, gray and white\" pixels green before HSV but gives no ranges for it; "
    "the port paints per-channel boxes of its own (black 0-45, gray 95-170, white 200-255, "
    "`Params.paint_*`), and counts as dark only what the paper names: exact [0, 0, 0] and [95-125]. ")
DEPARTURE_REASONS = {
    "beige_top": PAINTING + (
        "Two things, depending on the light. Under dim light the simulated beige wood (about [164, 160, 120] "
        "at a gain of 0.8) lies inside the port's gray box on every channel and most of the table (71% of a "
        "red-tool frame) is painted the same green as the object's steel; under normal or bright light the "
        "wood (about [210, 195, 145]) is not painted, but it is the brightest thing in view, so Otsu on V keeps "
        "the table and drops every object darker than it (a blue pen: 88% of it above the S threshold, 0% "
        "above the V one). Which side of each Otsu threshold is the object the paper does not say; the port "
        "keeps the side above (`otsu_polarity='above'`, MATLAB's im2bw). In the records the misses do not "
        "depend on the gain (mean gain 1.01 for the misses, 0.98 for the complete ones): both ways lose about "
        "as many. So: the port's choices where the paper is silent, on a table brighter than most objects."),
    "white_top_lateral": PAINTING + (
        "The white table and backdrop fall in the white box, so the whole background turns green "
        "(100% on a spoon frame) together with the steel and white parts of the objects: grayscale objects "
        "are lost in it, coloured ones survive as partial detections."),
    "desk_lateral": PAINTING + (
        "The grey desk top (about [119, 115, 117]) is inside the gray box: 80% of a frame is painted green "
        "and the painted desk, the largest region, is taken as the target (incorrect, about 90% of the frame). "
        "The paper's own desk lost detections for the opposite reason, its dark-pixel rule firing on black "
        "items; here the rule never fires (58,000 dark pixels on that frame, under the 100,000 limit)."),
    "dark_top_lateral": PAINTING + (
        "The dark cloth (about [39, 41, 44]) is neither exact black nor 95-125 dark gray, so the dark-pixel "
        "rule does not fire (0 dark pixels counted) and the port's 0-45 black box paints the cloth green in "
        "speckles where the sensor noise crosses 45 (57% of a banana frame); the speckled cloth passes the "
        "thresholds around the object and the region nearest the centre is object and cloth together: a "
        "target that is not the object, about two thirds of the frame."),
    "open_lab_1": PAINTING + (
        "The blue-grey bench (about [107-155, 126-168, 133-172] with the light) is in or at the edge of the "
        "gray box: 46-94% of a frame is painted green, the steel parts with it (90% of a spoon); coloured "
        "objects stand out but partly, steel and white ones are lost or merged with the bench."),
    "open_lab_2": PAINTING + (
        "As Open Lab 1; the low variable approaches also see the clutter and the shelf, which the paper's "
        "pipeline (no upper area limit) can take as the target."),
}


def _pct(v) -> str:
    return "-" if v is None else f"{v:.1f}"


def _row(name, cells) -> str:
    return "| " + " | ".join([name] + [str(c) for c in cells]) + " |"


def _objects_section() -> list:
    lines = ["## The 26 objects", "",
             "The paper shows its 26 objects of daily living in a photograph without naming them all; "
             "the first five are its simulated ones, the rest the project's stand-ins.", "",
             "| object | round | grayscale parts | standing (lateral in setups 2 and 4) |", "|---|---|---|---|"]
    for name, spec in OBJECTS.items():
        lines.append(_row(name, ["yes" if spec.round else "", "yes" if spec.grayscale else "",
                                 "yes" if name in UPRIGHT else ""]))
    return lines + [""]


def _rules_section() -> list:
    return ["## How trials are classified (pixel rules, no inspection by eye)", "",
            f"Per frame, from the simulator's true object mask T, FastOrient's target mask A, the table pixels "
            f"in the object's cast shadow S and the object's pixels on grayscale parts G "
            f"(`fastorient.eval.detection`):", "",
            f"- a boundary tolerance of {det.TOLERANCE_PX} px: *extra* = pixels of A farther than that from T, "
            f"*missing* = pixels of T farther than that from A;",
            "- extra pixels near S are *shadow* pixels, other extra ones *background*; missing pixels in G are "
            "*gray-part* pixels, the other missing ones *illumination* (highlights, dark sides);",
            f"- **none**: no target; **incorrect**: fewer than {det.MIN_PRECISION:.0%} of A's non-shadow pixels "
            "are the object's (a target that is not the object);",
            f"- **complete**: each of the four counts at most {det.PARTIAL_FRACTION:.0%} of T's area "
            f"(or under {det.MIN_PIXELS} px); otherwise **partial**, caused by the largest of them "
            "(shadows, illumination, gray parts, or background: extra pixels of the surface or clutter, "
            "a class the paper does not have);",
            "- the trial: *none* when FastOrient returned no estimate, else the most frequent class of the "
            "frames where it found a target (ties to the worse).",
            f"- orientation: *aligned* within {det.ALIGNED_DEG:g} deg of the true long axis (the axial median of "
            f"the true outline's axis over the 15 frames), *affected* under {det.AFFECTED_DEG:g} deg, *incorrect* "
            "beyond or when the target is not the object, *none* without an estimate, *round* when the true "
            f"outline's elongation is under {det.ROUND_ELONGATION} (no long axis to align with).",
            "- IoU, precision and recall per trial are the means over the frames with a target (in trials.jsonl).",
            ""]


def _detection_tables(records) -> list:
    classes = ("detected",) + det.DETECTION_CATEGORIES
    paper_overall = dict(paper.DETECTION_PCT, detected=paper.DETECTED_PCT)
    lines = ["## Detection (6 setups x 26 objects x 10 reaches)", "", "### All setups", "",
             "| class | paper | paper mode | improved mode |", "|---|---|---|---|"]
    s = {m: agg.detection_shares(agg.main_records(records, m)) for m in MODES}
    for c in classes:
        lines.append(_row(c.replace("_", " "), [_pct(paper_overall.get(c)), _pct(s["paper"].get(c)),
                                                 _pct(s["improved"].get(c))]))
    n = {m: len(agg.main_records(records, m)) for m in MODES}
    lines += ["", f"Reaches: paper mode {n['paper']}, improved mode {n['improved']}. "
              "The paper has no *background* or *incorrect* class (0 there).", "", "### Per setup", "",
              "| setup | mode | detected (paper) | detected | complete | shadows | illumination | gray parts "
              "| background | incorrect | none |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for setup in SETUPS:
        for m in MODES:
            sh = agg.detection_shares(agg.main_records(records, m, setup.key))
            if not sh:
                continue
            lines.append(_row(f"{setup.number}. {setup.title}", [m, _pct(paper.DETECTED_BY_SETUP_PCT[setup.key])]
                              + [_pct(sh[c]) for c in classes]))
    return lines + ["", "The paper gives per setup only the share detected.", ""]


def _orientation_tables(records) -> list:
    p = paper.orientation_pct()
    lines = ["## Orientation", "", "### All setups", "",
             "| class | paper (from its detection split) | paper mode | improved mode |", "|---|---|---|---|"]
    s = {m: agg.orientation_shares(agg.main_records(records, m)) for m in MODES}
    for c in det.ORIENTATION_CATEGORIES:
        lines.append(_row(c, [_pct(p.get(c)), _pct(s["paper"].get(c)), _pct(s["improved"].get(c))]))
    lines += ["", "### Within each detection class (aligned / affected / incorrect / round %)", "",
              "| detection class | paper | paper mode (n) | improved mode (n) |", "|---|---|---|---|"]
    split = {m: agg.orientation_given_detection(agg.main_records(records, m)) for m in MODES}
    for c in det.DETECTION_CATEGORIES:
        given = paper.ORIENTATION_GIVEN_DETECTION.get(c)
        pcell = " / ".join(f"{100 * v:.0f}" for v in given) if given else ("none" if c == "none" else "-")
        cells = [pcell]
        for m in MODES:
            if c in split[m]:
                k, sh = split[m][c]
                cells.append(" / ".join(f"{sh[x]:.0f}" for x in ("aligned", "affected", "incorrect", "round"))
                             + f" ({k})")
            else:
                cells.append("-")
        lines.append(_row(c.replace("_", " "), cells))
    lines += ["", "### Per setup (aligned / affected / incorrect / none / round %)", "",
              "| setup | paper mode | improved mode |", "|---|---|---|"]
    for setup in SETUPS:
        cells = []
        for m in MODES:
            sh = agg.orientation_shares(agg.main_records(records, m, setup.key))
            cells.append(" / ".join(f"{sh[c]:.0f}" for c in det.ORIENTATION_CATEGORIES) if sh else "-")
        lines.append(_row(f"{setup.number}. {setup.title}", cells))
    return lines + [""]


def _departures(records) -> list:
    lines = ["## Where paper mode departs from the paper by more than 10 points", ""]
    deps = agg.departures(records, paper.DETECTED_BY_SETUP_PCT)
    if not deps:
        return lines + ["Nowhere: paper mode's detected share is within 10 points of the paper's in every setup.", ""]
    for d in deps:
        setup = next(s for s in SETUPS if s.key == d["setup"])
        facts = [f"paper {d['paper_pct']:.0f}%, paper mode {d['paper_mode_pct']:.1f}% ({d['diff']:+.1f} points)",
                 f"none {d['none_pct']:.1f}%, a target that is not the object {d['incorrect_pct']:.1f}%"]
        if d["wrong_target_area_pct"] is not None:
            facts.append(f"those wrong targets cover {d['wrong_target_area_pct']:.0f}% of the frame on average")
        if d["dark_rule_pct"] is not None:
            facts.append(f"the paper's dark-pixel rule (only white painted) held in {d['dark_rule_pct']:.0f}% of the frames")
        if d["missed_grayscale_pct"] is not None:
            facts.append(f"{d['missed_grayscale_pct']:.0f}% of the misses are objects with grayscale parts")
        facts.append("most missed: " + ", ".join(f"{o} ({k})" for o, k in d["most_missed"]))
        lines += [f"**{setup.number}. {setup.title}**: " + "; ".join(facts) + ".", ""]
        if d["setup"] in DEPARTURE_REASONS:
            lines += ["Why: " + DEPARTURE_REASONS[d["setup"]], ""]
    return lines


def _repeatability(records) -> list:
    lines = ["## Repeatability (10 reaches per object and setup)", "",
             "Relative angle: each reach's estimate minus the object's true angle in it, minus the median of that "
             "over the ten (boxes start from zero, as the paper's); trials whose target is not the object left out.",
             "", "| setup | mode | objects | median range (deg) | within 4 deg (all / elongated) | largest range |",
             "|---|---|---|---|---|---|"]
    for m in MODES:
        rep = agg.repeatability_summary(agg.main_records(records, m))
        for setup in SETUPS:
            r = rep.get(setup.key)
            if r is None:
                continue
            lines.append(_row(f"{setup.number}. {setup.title}", [
                m, r["objects"], f"{r['median_range_deg']:.2f}",
                f"{r['within_pct']:.0f}% / {_pct(r['elongated_within_pct'])}%",
                f"{r['max_range_deg']:.1f} ({r['worst_object']})"]))
    return lines + ["", "The paper: \"for most of the cases, the variability ... is within a 4 degree range or less\"; "
                    "outliers within -2..2 deg in setups 3, 5 and 6, -4..8 deg in the others.", ""]


def _grasps(records) -> list:
    lines = ["## Grasp test (5 objects x 5 backgrounds x 3 approaches x 10)", "",
             "*Possible*: the paper's check, the fingers' closing axis within 20 deg of perpendicular to the "
             "object's long axis after the wrist turn (any axis for a round object), the target being the object. "
             "*Lifted*: closed, lifted 10 cm and still held at 8 cm (physics).", "",
             "| variant | mode | trials | found | possible | lifted | paper (V-REP) |", "|---|---|---|---|---|---|---|"]
    groups = []
    for variant in ("paper_method", "full_pipeline"):
        for m in MODES:
            sub = agg.grasp_records(records, variant, m)
            if sub:
                groups.append((variant, m, sub))
                g = agg.grasp_summary(sub)
                possible = _pct(g["possible_pct"]) if variant == "paper_method" else "-"
                lines.append(_row(variant.replace("_", " "), [m, g["trials"], _pct(g["found_pct"]), possible,
                                                              _pct(g["lifted_pct"]), f"{paper.GRASP_SUCCESS_PCT}"]))
    for key in ("approach", "background", "object"):
        if not groups:
            break
        values = sorted({r[key] for _, _, sub in groups for r in sub})
        lines += ["", f"By {key} (lifted %; possible % for the paper's method):", "",
                  "| " + key + " | " + " | ".join(f"{v.replace('_', ' ')} {m}" for v, m, _ in groups) + " |",
                  "|---|" + "---|" * len(groups)]
        for value in values:
            cells = []
            for variant, _, sub in groups:
                g = agg.grasp_summary([r for r in sub if r[key] == value])
                if not g:
                    cells.append("-")
                    continue
                cells.append(f"{_pct(g['lifted_pct'])}" + (f" ({_pct(g['possible_pct'])})"
                                                          if variant == "paper_method" else ""))
            lines.append(_row(value, cells))
    return lines + [""]


def render_report(records: list, meta: dict, figures: list) -> str:
    """The whole report (Markdown)."""
    lines = ["# FastOrient: the paper's evaluation, simulated", "",
             f"Command: `{meta.get('command', '')}`. Trials in trials.jsonl: {len(records)}. "
             f"This run: {meta.get('written', 0)} trials in {meta.get('wall_s', 0):.0f} s with "
             f"{meta.get('workers', 1)} worker(s){meta.get('note', '')}.", "",
             "The paper's camera was on the operator's fist: here a hand-held camera reaches from 35 to 20 cm "
             "(15 frames on the way, minimum-jerk timing, hand sway and tremor), with light direction, intensity "
             "and colour, a window gradient, cast shadows, sensor exposure and noise, and the object's placement "
             "drawn anew for each repetition (`fastorient.sim.variation`). FastOrient runs in both modes on the "
             "same frames.", ""]
    lines += _detection_tables(records) + _departures(records) + _orientation_tables(records)
    lines += _repeatability(records) + _grasps(records) + _rules_section() + _objects_section()
    if figures:
        lines += ["## Figures", ""] + [f"![{f.stem}](figures/{f.name})" for f in figures] + [""]
    return "\n".join(lines) + "\n"


__all__ = ["render_report", "DEPARTURE_REASONS"]
