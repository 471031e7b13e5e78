"""The paper's main evaluation: 6 setups x 26 objects x 10 reaches with a hand-held camera.

One repetition (:func:`run_repetition`): the object is put down again (placement jitter), the
repetition's light and sensor are drawn (:func:`fastorient.sim.variation.draw_variation`), the
camera moves from 35 to 20 cm with the hand's shake and takes 15 frames on the way
(:func:`fastorient.sim.setups.hand_path`); FastOrient runs on the same 15 frames in both modes.
Each frame is scored against the true masks (:mod:`fastorient.eval.detection`); the trial's
detection class is *none* when FastOrient returned no estimate, else the most frequent class of
the frames where it found a target; its orientation class compares the 15-frame estimate with
the true long axis (the axial median of the true outline's axis over the frames).

A :class:`MainChunk` is one setup and object with its repetitions: the scene (background,
clutter, where the object lies) is built once for them, as the paper's operator repeated a
reach at one place. Everything is drawn from names and the repetition number, so a chunk gives
the same records in any process, in any order.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from fastorient import FastOrient, Params
from fastorient.eval.detection import (ROUND_ELONGATION, mask_axis, missing_pixels,
                                       orientation_category, score_frame, trial_category)
from fastorient.sim.scene import OBJECT_XY, TABLE
from fastorient.sim.setups import approach_for, get_setup, hand_path, nominal_yaw, stable_seed
from fastorient.sim.variation import apply_light_and_sensor, draw_variation
from fastorient.vision import steps
from fastorient.vision.axial import axial_difference, axial_median

MODES = ("paper", "improved")
REPETITIONS = 10


@dataclass(frozen=True)
class MainChunk:
    """One setup and object, with the repetitions to run."""

    setup: str
    object: str
    reps: tuple[int, ...]

    @property
    def key(self) -> str:
        return f"main/{self.setup}/{self.object}"

    def trial_ids(self) -> list[str]:
        return [trial_id(self.setup, self.object, rep, mode) for rep in self.reps for mode in MODES]


def trial_id(setup: str, object_name: str, rep: int, mode: str) -> str:
    """The trial's id in trials.jsonl."""
    return f"main/{setup}/{object_name}/r{rep:02d}/{mode}"


def main_chunks(setups, objects, reps=range(REPETITIONS)) -> list[MainChunk]:
    """Every (setup, object) with ``reps``."""
    return [MainChunk(s, o, tuple(reps)) for s in setups for o in objects]


@dataclass(eq=False)
class Frames:
    """What one repetition saw (kept only when asked for, e.g. for the gallery)."""

    rgb: list
    true: list
    shadow: list
    estimates: dict
    scores: dict


def _deg(x) -> Optional[float]:
    return None if x is None or not math.isfinite(x) else round(math.degrees(float(x)), 3)


def build_chunk_scene(world, chunk: MainChunk) -> None:
    """Lay out the chunk's background and object in a HandWorld."""
    setup = get_setup(chunk.setup)
    world.build(setup.background, chunk.object, OBJECT_XY, nominal_yaw(setup, chunk.object),
                stable_seed("clutter", setup.key))


def run_repetition(world, chunk: MainChunk, rep: int, detectors: dict,
                   keep_frames: bool = False) -> tuple[list[dict], Optional[Frames]]:
    """One repetition in a world built by :func:`build_chunk_scene`: a record per mode."""
    t0, c0 = time.perf_counter(), time.process_time()
    setup = get_setup(chunk.setup)
    seed = stable_seed("main", setup.key, chunk.object, rep)
    var = draw_variation(seed)
    yaw0 = nominal_yaw(setup, chunk.object)
    world.place((OBJECT_XY[0] + var.dx, OBJECT_XY[1] + var.dy), yaw0 + math.radians(var.dyaw_deg))
    approach = approach_for(setup, chunk.object)
    poses = hand_path(approach, world.object_centre(), TABLE.top_z, var.shake, chunk.object)
    light = var.light_direction
    rendered, images, trues, shadows, axes = [], [], [], [], []
    for k, (pos, rot) in enumerate(poses):
        frame = world.render(pos, rot, light)
        shadow = world.cast_shadow(frame, light)
        true = world.object_mask(frame)
        images.append(apply_light_and_sensor(frame.rgb, var, shadow, k))
        rendered.append(frame)
        trues.append(true)
        shadows.append(shadow)
        axes.append(mask_axis(true))
    true_angles = [a for a, _ in axes if math.isfinite(a)]
    truth = axial_median(true_angles) if true_angles else float("nan")
    elong = [e for _, e in axes if math.isfinite(e)]
    round_in_view = bool(elong) and float(np.median(elong)) < ROUND_ELONGATION
    records, estimates, all_scores = [], {}, {m: [] for m in MODES}
    for mode in MODES:
        estimates[mode] = detectors[mode].combine(detectors[mode].detect(img) for img in images)
    for k, (frame, true, shadow) in enumerate(zip(rendered, trues, shadows)):
        # Which object pixels each mode missed; the grayscale-part test (a nearest-part search
        # per pixel) runs once per frame on the pixels either mode missed, and each mode takes
        # its own (the test is per pixel, so this gives what one call per mode gave).
        masks, missing = {}, {}
        for mode in MODES:
            det = estimates[mode].detections[k]
            masks[mode] = det.mask if det.found else None
            missing[mode] = missing_pixels(true, masks[mode])
        either = missing[MODES[0]] | missing[MODES[1]]
        gray_either = world.gray_parts(frame, either) if either.any() else either
        for mode in MODES:
            gray = gray_either & missing[mode]
            all_scores[mode].append(score_frame(true, masks[mode], shadow, gray))
    for mode in MODES:
        est, scores = estimates[mode], all_scores[mode]
        cats = [s.category for s in scores]
        n_wrong = cats.count("incorrect")
        wrong = est.found and n_wrong * 2 > est.n_found
        err = signed = None
        if est.found and math.isfinite(truth):
            signed = math.degrees(float(axial_difference(est.object_angle, truth)))
            err = abs(signed)
        found_scores = [s for s in scores if s.category != "none"]
        dark = None
        if mode == "paper":   # the paper's dark-pixel rule: no grayscale painting but white
            p = detectors[mode].params
            limit = p.pixels(p.dark_count_fraction, images[0].shape[0] * images[0].shape[1])
            dark = sum(int(steps.dark_pixel_count(img, p) > limit) for img in images)

        def mean(attr):
            return round(float(np.mean([getattr(s, attr) for s in found_scores])), 4) if found_scores else None

        records.append({
            "trial_id": trial_id(setup.key, chunk.object, rep, mode), "kind": "main",
            "setup": setup.key, "setup_number": setup.number, "background": setup.background,
            "approach": approach, "object": chunk.object, "rep": rep, "mode": mode, "seed": seed,
            "round_object": bool(world.object_spec.round), "round_in_view": round_in_view,
            "detection": trial_category([c for c in cats if c != "none"]) if est.found else "none",
            "frame_categories": {c: cats.count(c) for c in sorted(set(cats))},
            "orientation": orientation_category(err, est.found, wrong, round_in_view),
            "n_found": est.n_found, "estimate_deg": _deg(est.object_angle) if est.found else None,
            "truth_deg": _deg(truth), "error_deg": None if err is None else round(err, 3),
            "signed_error_deg": None if signed is None else round(signed, 3),
            "spread_deg": _deg(est.spread) if est.found else None,
            "iou": mean("iou"), "precision": mean("precision"), "recall": mean("recall"),
            "extra_shadow": mean("extra_shadow"), "extra_background": mean("extra_background"),
            "missing_gray": mean("missing_gray"), "missing_light": mean("missing_light"),
            "object_px": int(np.median([s.object_px for s in scores])),
            "detected_frac": round(float(np.mean([s.detected_px for s in found_scores])) / images[0][..., 0].size, 4)
            if found_scores else None,
            "dark_rule_frames": dark,
            "light_elevation_deg": round(var.light_elevation_deg, 1),
            "light_azimuth_deg": round(var.light_azimuth_deg, 1), "gain": round(var.gain, 3),
            "wall_time_s": 0.0,
        })
    wall = round((time.perf_counter() - t0) / len(MODES), 3)
    cpu = round((time.process_time() - c0) / len(MODES), 3)
    for r in records:
        r["wall_time_s"], r["cpu_time_s"] = wall, cpu
    frames = Frames(images, trues, shadows, estimates, all_scores) if keep_frames else None
    return records, frames


def make_detectors() -> dict:
    """One FastOrient per mode."""
    return {"paper": FastOrient(Params(mode="paper")), "improved": FastOrient()}


def run_main_chunk(world, chunk: MainChunk, detectors: Optional[dict] = None) -> list[dict]:
    """Every repetition of a chunk (records in repetition order, paper mode first)."""
    detectors = detectors or make_detectors()
    build_chunk_scene(world, chunk)
    out = []
    for rep in chunk.reps:
        out.extend(run_repetition(world, chunk, rep, detectors)[0])
    return out


__all__ = ["MainChunk", "MODES", "REPETITIONS", "main_chunks", "trial_id", "build_chunk_scene",
           "run_repetition", "run_main_chunk", "make_detectors", "Frames"]
