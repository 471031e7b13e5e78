"""The paper's robot simulation: 5 objects x 5 backgrounds x 3 approaches x 10 repetitions.

Two variants of each grasp, from the same scene (the object's yaw and placement drawn from the
repetition's seed):

- ``paper_method``, the paper's own (Fig. 4): the arm reaches from 35 to 20 cm along the
  approach while the wrist camera takes 15 frames on the way; FastOrient's median angle turns
  the wrist; then the arm reaches in to the object and closes, without visual servoing. The
  reach (the approach line and where it ends) is scripted, as the paper's V-REP arm was: it is
  the evaluation's stand-in for the operator's reach, and only the wrist comes from FastOrient.
  Both modes run from the same approach (the simulator's state is saved after it and restored
  for each mode). Scored two ways: the paper's check, the fingers' closing axis across the
  object's long axis (within :data:`ACROSS_TOLERANCE_DEG` of perpendicular, any axis for a round
  object), and a physical one: closed, lifted 10 cm and still held at 8 cm.
- ``full_pipeline``, the project's grasp (:func:`fastorient.eval.trial.run_trial`: the
  supervisor, the ViSP servo, the second look from above, through the robot interface in
  lock-step; nothing in it reads the simulator's truth).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from fastorient.control.wrist import wrist_target
from fastorient.eval.trial import run_trial, warm_up_renderer
from fastorient.eval.detection import (AFFECTED_DEG, ALIGNED_DEG, MIN_PRECISION,
                                       orientation_category)
from fastorient.sim.objects import PAPER_SIM_OBJECTS, long_axis_endpoints
from fastorient.sim.physics import TIME_STEP
from fastorient.sim.scene import TABLE
from fastorient.sim.setups import stable_seed
from fastorient.vision.axial import axial_difference

GRASP_BACKGROUNDS = ("beige", "white", "dark", "desk", "open_lab")
GRASP_APPROACHES = ("top", "lateral", "angulated")
GRASP_VARIANTS = ("paper_method", "full_pipeline")
#: The fingers' closing axis within this of perpendicular to the long axis: a grasp is possible
#: (the paper's "grasping is still allowed" below 20 degrees).
ACROSS_TOLERANCE_DEG = AFFECTED_DEG
#: Fingertips beyond the grasp point (m), kept above the table on the reach in.
FINGERTIP_BEYOND_TCP = 0.025
LIFT = 0.10
#: Repetitions per task: a grasp builds its scene again each repetition, so small tasks cost
#: nothing and keep both workers busy to the end of a run.
CHUNK_REPS = 5
#: The wrist turn and the reach in give up once the arm, short of its end, has come no closer for
#: this long (s): a finger jammed on the table, the fingertips on it or pushing the object.
#: Waiting longer changes nothing but the run time.
STALL_S = 0.25


@dataclass(frozen=True)
class GraspChunk:
    """One object, background, approach and variant, with the repetitions to run."""

    variant: str
    object: str
    background: str
    approach: str
    reps: tuple[int, ...]
    modes: tuple[str, ...] = ("paper", "improved")

    @property
    def key(self) -> str:
        return f"grasp/{self.variant}/{self.object}/{self.background}/{self.approach}"

    def trial_ids(self) -> list[str]:
        return [f"{self.key}/r{rep:02d}/{mode}" for rep in self.reps for mode in self.modes]


def grasp_chunks(reps=range(10), objects=PAPER_SIM_OBJECTS, backgrounds=GRASP_BACKGROUNDS,
                 approaches=GRASP_APPROACHES, variants=GRASP_VARIANTS,
                 full_modes=("improved",)) -> list[GraspChunk]:
    """Every cell of the grid for each variant (the full pipeline in ``full_modes``), in tasks of
    at most :data:`CHUNK_REPS` repetitions."""
    reps = tuple(reps)
    out = []
    for variant in variants:
        modes = ("paper", "improved") if variant == "paper_method" else tuple(full_modes)
        for o in objects:
            for b in backgrounds:
                for a in approaches:
                    for i in range(0, len(reps), CHUNK_REPS):
                        out.append(GraspChunk(variant, o, b, a, reps[i:i + CHUNK_REPS], modes))
    return out


def grasp_seed(object_name: str, background: str, approach: str, rep: int) -> int:
    """The scene seed of a repetition (the same for both variants)."""
    return stable_seed("grasp", object_name, background, approach, rep) % (2 ** 31)


def _approach_with_frames(world, n_frames: int, speed: float = 0.15) -> list[np.ndarray]:
    """Move 35 -> 20 cm along the approach, rendering ``n_frames`` evenly on the way, the last
    at the end once the arm has settled (with the segmentation buffer that scores it)."""
    start = world.camera_pose()
    target = world.approach.camera_position(1.0)
    steps = max(n_frames, int(np.linalg.norm(target - start.position) / speed / TIME_STEP / 4))
    frames, due = [], 1
    for i in range(1, steps + 1):
        s = i / steps
        q = world._ik(start.position + s * (target - start.position), start.rotation,
                      seeds=[world.robot.arm_target])
        if q is None:
            break
        world.robot.set_arm_target(q)
        world.step(4)
        if i * n_frames >= due * steps and due < n_frames:
            frames.append(world.camera_rgb())
            due += 1
    world._wait_arm(5.0)
    world.camera_segmentation()            # one render for the last frame and the true mask
    while len(frames) < n_frames:          # (an unreachable end: the rest from where it stopped)
        frames.append(world.camera_rgb())
    return frames


def _restore(world, state: int, q_arm, steps: int) -> None:
    world.bullet.restoreState(stateId=state)
    world.robot.set_arm_target(q_arm)
    world.open_gripper(wait=False)
    world.steps = steps
    world._frame_cache = None


def _reach_in(world, centre) -> bool:
    """Move the grasp point to the object's centre along the camera's axis (fingertips clear)."""
    cam = world.camera_pose()
    tcp, _ = world.robot.link_pose("tcp_link")
    axis = cam.rotation[:, 2]
    ahead = float(np.dot(tcp - cam.position, axis))
    goal = np.asarray(centre, float).copy()
    goal[2] = max(goal[2], TABLE.top_z + FINGERTIP_BEYOND_TCP * abs(axis[2]) + 0.005)
    return world.move_camera_linear(goal - axis * ahead, speed=0.2, timeout=2.0,
                                    stall_time=STALL_S)


def _across_deg(world, round_object: bool) -> float:
    """Angle (deg) between the fingers' closing axis and the object's long axis (90 = across)."""
    if round_object:
        return 90.0
    ends = long_axis_endpoints(world.bullet, world.object_id, world.object_spec)
    axis = ends[1] - ends[0]
    axis /= np.linalg.norm(axis)
    closing = world.camera_pose().rotation[:, 0]
    return math.degrees(math.acos(min(1.0, abs(float(np.dot(axis, closing))))))


def run_paper_method(world, chunk: GraspChunk, rep: int, detectors: dict) -> list[dict]:
    """The paper's method on one repetition: a record per mode (see the module docstring)."""
    t0, c0 = time.perf_counter(), time.process_time()
    seed = grasp_seed(chunk.object, chunk.background, chunk.approach, rep)
    spec = world.reset(chunk.object, chunk.background, chunk.approach, seed=seed)
    warm_up_renderer(world)
    frames = _approach_with_frames(world, detectors["paper"].params.n_frames)
    truth = world.ground_truth(with_mask=False)
    true_mask = world.object_mask()
    centre = long_axis_endpoints(world.bullet, world.object_id, world.object_spec).mean(axis=0)
    q_arm, steps = world.robot.arm_q().copy(), world.steps
    wrist_now = float(q_arm[5])
    state = world.bullet.saveState()
    records = []
    try:
        for mode in chunk.modes:
            _restore(world, state, q_arm, steps)
            det = detectors[mode]
            est = det.combine(det.detect(f) for f in frames)
            last = next((d for d in reversed(est.detections) if d.found), None)
            precision = None
            if last is not None:
                precision = float((last.mask & true_mask).sum()) / max(int(last.mask.sum()), 1)
            wrong = precision is not None and precision < MIN_PRECISION
            err = None
            if est.found and math.isfinite(truth.object_angle):
                err = abs(math.degrees(float(axial_difference(est.object_angle, truth.object_angle))))
            cmd = wrist_target(wrist_now, est.gripper_angle, found=est.found,
                               is_round=bool(est.is_round),
                               limits=_limits(world))
            if cmd.move:
                world.set_wrist_angle(cmd.target, timeout=3.0, stall_time=STALL_S)
            across = _across_deg(world, truth.round)
            possible = bool(est.found and not wrong and across >= 90.0 - ACROSS_TOLERANCE_DEG)
            reached = _reach_in(world, centre)
            world.close_gripper()
            world.lift(LIFT)
            gt = world.ground_truth(with_mask=False)
            lifted = bool(gt.held and gt.lift_height >= 0.8 * LIFT)
            records.append({
                "trial_id": f"{chunk.key}/r{rep:02d}/{mode}", "kind": "grasp",
                "variant": chunk.variant, "object": chunk.object, "background": chunk.background,
                "approach": chunk.approach, "rep": rep, "mode": mode, "seed": seed,
                "yaw_deg": round(math.degrees(spec.yaw), 3), "round": bool(truth.round),
                "found": bool(est.found), "wrong_target": bool(wrong),
                "estimate_deg": round(math.degrees(est.object_angle), 3) if est.found else None,
                "truth_deg": round(math.degrees(truth.object_angle), 3)
                if math.isfinite(truth.object_angle) else None,
                "error_deg": None if err is None else round(err, 3),
                "orientation": orientation_category(err, est.found, wrong, bool(truth.round)),
                "wrist_rotation_deg": round(math.degrees(cmd.rotation), 3),
                "across_deg": round(across, 2), "grasp_possible": possible, "reached": bool(reached),
                "held": bool(gt.held), "lift_height_m": round(float(gt.lift_height), 4),
                "grasp_success": lifted, "wall_time_s": 0.0,
            })
    finally:
        world.bullet.removeState(state)
    wall = round((time.perf_counter() - t0) / len(chunk.modes), 3)
    cpu = round((time.process_time() - c0) / len(chunk.modes), 3)
    for r in records:
        r["wall_time_s"], r["cpu_time_s"] = wall, cpu
    return records


def _limits(world):
    from fastorient.control.wrist import WristLimits
    return WristLimits(lower=float(world.robot.lower[5]) + 0.05, upper=float(world.robot.upper[5]) - 0.05)


def run_full_pipeline(world, chunk: GraspChunk, rep: int) -> list[dict]:
    """The project's grasp on one repetition, a record per mode."""
    seed = grasp_seed(chunk.object, chunk.background, chunk.approach, rep)
    out = []
    for mode in chunk.modes:
        c0 = time.process_time()
        r = run_trial(chunk.object, chunk.background, chunk.approach, seed=seed,
                      paper=(mode == "paper"), world=world).to_dict()
        r["cpu_time_s"] = round(time.process_time() - c0, 3)
        cat = r.pop("category")
        err = r["orientation_error_deg"]
        found = r["estimated_object_angle_deg"] is not None
        wrong = r["target_precision"] is not None and r["target_precision"] < MIN_PRECISION
        r.update({"trial_id": f"{chunk.key}/r{rep:02d}/{mode}", "kind": "grasp",
                  "variant": chunk.variant, "rep": rep, "found": found, "wrong_target": wrong,
                  "error_deg": err, "legacy_category": cat,
                  "orientation": orientation_category(err, found, wrong, r["round"]),
                  "grasp_possible": bool(r["grasp_success"])})
        out.append(r)
    return out


def run_grasp_chunk(world, chunk: GraspChunk, detectors: dict) -> list[dict]:
    """Every repetition of a chunk."""
    out = []
    for rep in chunk.reps:
        if chunk.variant == "paper_method":
            out.extend(run_paper_method(world, chunk, rep, detectors))
        else:
            out.extend(run_full_pipeline(world, chunk, rep))
    return out


__all__ = ["GraspChunk", "grasp_chunks", "grasp_seed", "run_paper_method", "run_full_pipeline",
           "run_grasp_chunk", "GRASP_BACKGROUNDS", "GRASP_APPROACHES", "GRASP_VARIANTS",
           "ACROSS_TOLERANCE_DEG", "ALIGNED_DEG"]
