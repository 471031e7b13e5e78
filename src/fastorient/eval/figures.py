"""The report's plots (PNG, matplotlib's Agg backend), like the paper's Figures 5 and 6.

- ``detection_by_setup.png``: stacked bars of the detection classes per setup, paper mode and
  improved mode side by side, the paper's detected share per setup as a black tick;
- ``orientation_by_setup.png``: the same for the orientation classes;
- ``repeatability_<setup>.png``: per object, a boxplot of the ten repetitions' relative angles
  (round objects in blue, as in the paper), one panel per mode;
- ``grasp.png``: grasp shares per background and approach, per variant and mode, with the
  paper's 91.1%.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from fastorient.eval import aggregate as agg  # noqa: E402
from fastorient.eval.detection import ORIENTATION_CATEGORIES  # noqa: E402
from fastorient.eval.paper_numbers import (DETECTED_BY_SETUP_PCT, GRASP_SUCCESS_PCT,  # noqa: E402
                                           REPEATABILITY_RANGE_DEG)
from fastorient.sim.setups import SETUPS  # noqa: E402

DETECTION_COLOURS = {"complete": "#2e7d32", "shadows": "#6d4c41", "illumination": "#fbc02d",
                     "gray_parts": "#9e9e9e", "background": "#ff8a65", "incorrect": "#c62828",
                     "none": "#212121"}
ORIENTATION_COLOURS = {"aligned": "#2e7d32", "affected": "#fbc02d", "incorrect": "#c62828",
                       "none": "#212121", "round": "#1e88e5"}
MODES = ("paper", "improved")


def _stacked(ax, records, key, colours, title, paper_ticks=None):
    labels, x = [], 0.0
    for setup in SETUPS:
        for j, mode in enumerate(MODES):
            sub = agg.main_records(records, mode, setup.key)
            s = agg.shares(sub, key, colours)
            bottom = 0.0
            for cat, colour in colours.items():
                v = s.get(cat, 0.0)
                ax.bar(x, v, 0.8, bottom=bottom, color=colour,
                       label=cat.replace("_", " ") if x == 0 else None, edgecolor="white", linewidth=0.3)
                bottom += v
            ax.text(x, 101, "P" if mode == "paper" else "I", ha="center", fontsize=7)
            if paper_ticks and j == 0 and setup.key in paper_ticks:
                ax.plot([x - 0.45, x + 1.45], [paper_ticks[setup.key]] * 2, color="black", lw=2)
            x += 1.0
        labels.append((x - 1.5, f"{setup.number}. {setup.title.split(' (')[0]}"))
        x += 0.6
    ax.set_xticks([p for p, _ in labels], [t for _, t in labels], rotation=20, ha="right", fontsize=8)
    ax.set_ylim(0, 108)
    ax.set_ylabel("% of reaches")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, ncol=4, loc="lower left", framealpha=0.9)


def detection_figure(records, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(10, 4.8))
    _stacked(ax, records, "detection", DETECTION_COLOURS,
             "Detection per setup (P = paper mode, I = improved); black line: the paper's detected share",
             DETECTED_BY_SETUP_PCT)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def orientation_figure(records, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(10, 4.8))
    _stacked(ax, records, "orientation", {c: ORIENTATION_COLOURS[c] for c in ORIENTATION_CATEGORIES},
             "Orientation per setup (P = paper mode, I = improved)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def repeatability_figures(records, folder: Path) -> list:
    out = []
    round_objects = {r["object"] for r in records if r.get("round_object")}
    for setup in SETUPS:
        panels = []
        for mode in MODES:
            rel = agg.relative_angles(agg.main_records(records, mode, setup.key))
            panels.append((mode, sorted((o, v) for (s, o), v in rel.items() if s == setup.key)))
        if not any(p for _, p in panels):
            continue
        fig, axes = plt.subplots(2, 1, figsize=(11, 6.4), sharex=False)
        for ax, (mode, items) in zip(axes, panels):
            if not items:
                ax.set_visible(False)
                continue
            names = [o for o, _ in items]
            bp = ax.boxplot([v for _, v in items], patch_artist=True, widths=0.6,
                            flierprops={"markersize": 3})
            for patch, name in zip(bp["boxes"], names):
                patch.set_facecolor("#64b5f6" if name in round_objects else "#e0e0e0")
            ax.axhspan(-REPEATABILITY_RANGE_DEG / 2, REPEATABILITY_RANGE_DEG / 2, color="#c8e6c9", zorder=0)
            ax.axhline(0, color="black", lw=0.6)
            ax.set_xticks(range(1, len(names) + 1), names, rotation=45, ha="right", fontsize=7)
            ax.set_ylabel("relative angle (deg)")
            lo = min(-10.0, min(min(v) for _, v in items) - 2)
            hi = max(10.0, max(max(v) for _, v in items) + 2)
            ax.set_ylim(max(lo, -90), min(hi, 90))
            ax.set_title(f"{setup.number}. {setup.title}: {mode} mode (blue: round objects; green band: 4 deg)",
                         fontsize=9)
        fig.tight_layout()
        path = folder / f"repeatability_{setup.key}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        out.append(path)
    return out


def grasp_figure(records, path: Path) -> Path | None:
    groups = []
    for variant, modes in (("paper_method", MODES), ("full_pipeline", MODES)):
        for mode in modes:
            sub = agg.grasp_records(records, variant, mode)
            if sub:
                groups.append((f"{variant.replace('_', ' ')}\n{mode}", sub))
    if not groups:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3))
    for ax, key in zip(axes, ("background", "approach")):
        values = sorted({r[key] for _, sub in groups for r in sub})
        width = 0.8 / len(groups)
        for i, (label, sub) in enumerate(groups):
            ys = [agg.grasp_summary([r for r in sub if r[key] == v]).get("lifted_pct", 0.0) for v in values]
            ax.bar([j + i * width for j in range(len(values))], ys, width, label=label.replace("\n", ", "))
        ax.axhline(GRASP_SUCCESS_PCT, color="black", ls="--", lw=1, label="paper (V-REP) 91.1%")
        ax.set_xticks([j + 0.4 - width / 2 for j in range(len(values))], values)
        ax.set_ylim(0, 105)
        ax.set_ylabel("lifted and held (%)")
        ax.set_title(f"Grasps by {key}", fontsize=10)
    handles, labels = axes[0].get_legend_handles_labels()   # below both plots: no bar hidden
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def all_figures(records, folder: Path) -> list:
    """Every plot into ``folder`` (created); returns the paths written."""
    folder.mkdir(parents=True, exist_ok=True)
    out = []
    if agg.main_records(records):
        out += [detection_figure(records, folder / "detection_by_setup.png"),
                orientation_figure(records, folder / "orientation_by_setup.png")]
        out += repeatability_figures(records, folder)
    g = grasp_figure(records, folder / "grasp.png")
    if g is not None:
        out.append(g)
    return out


__all__ = ["all_figures", "detection_figure", "orientation_figure", "repeatability_figures",
           "grasp_figure"]
