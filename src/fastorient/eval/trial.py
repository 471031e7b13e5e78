"""One simulated grasp in lock-step: SimWorld + FastOrient + ViSP servo + the grasp supervisor.

:func:`run_trial` builds (or reuses) a :class:`~fastorient.sim.world.SimWorld`, resets it to the
scene, and loops ``observe -> GraspSupervisor.update -> execute`` until the supervisor is done;
it records the truth the simulator knows (the object's long axis in the wrist image when
FastOrient measured it, held, lift) next to what the pipeline decided, as a :class:`TrialResult`.
With ``out_dir`` it also writes the pictures of the demo (wrist camera at each stage with the
FastOrient overlay, an outside view before and after) and ``result.json``.
"""
from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Optional

import cv2

from fastorient import FastOrient, Params
from fastorient.control.supervisor import GraspSupervisor, Stage, SupervisorConfig, WORK_STAGES
from fastorient.eval.lockstep import LockstepRobot
from fastorient.eval.categories import orientation_category
from fastorient.vision.axial import axial_difference
from fastorient.vision.overlay import draw_overlay

#: The keys of result.json (the demo's contract), in order.
RESULT_KEYS = ("object", "background", "approach", "true_object_angle_deg", "estimated_object_angle_deg",
               "orientation_error_deg", "servo_converged", "grasp_success", "lift_height_m", "stage_times")


@dataclass
class TrialResult:
    """One trial's outcome.

    Attributes:
        object, background, approach, yaw_deg, seed, mode: the scene and FastOrient's mode.
        round: the object has no long axis (its orientation error is not defined).
        true_object_angle_deg: the simulator's long-axis angle in the wrist image at ORIENT.
        estimated_object_angle_deg: FastOrient's 15-frame estimate (None when not found).
        orientation_error_deg: |estimate - truth| modulo 180 (None when not found or round).
        category: the paper's orientation category from ground truth (see
            :func:`fastorient.eval.categories.orientation_category`).
        spread_deg: the spread of the per-frame angles.
        n_found: ORIENT frames with a target.
        wrist_rotation_deg: the wrist rotation FastOrient chose.
        servo_converged, servo_iterations: the ViSP servo's.
        grasp_success: lifted and held at VERIFY.
        lift_height_m: the object's lift at VERIFY.
        status, reason: the supervisor's end state and why.
        stage_times: stage -> simulated seconds.
        sim_time_s: simulated seconds of the whole trial.
        wall_time_s: wall-clock seconds of the trial (scene reset included).
        renders: wrist frames the supervisor looked at (the world renders a frame only when
            something moved since the last one: ``SimWorld.renders``).
        refined_object_angle_deg: the top-down second look's long-axis angle in its image (a
            tilted approach; None when there was none or it found nothing).
        refine_rotation_deg: the wrist correction the second look made.
        target_precision: share of the pixels of FastOrient's last target at ORIENT that are
            the object's (scoring only: under 0.5 the target was not the object); None when
            nothing was found.
    """

    object: str
    background: str
    approach: str
    yaw_deg: float
    seed: int
    mode: str
    round: bool
    true_object_angle_deg: Optional[float]
    estimated_object_angle_deg: Optional[float]
    orientation_error_deg: Optional[float]
    category: str
    spread_deg: Optional[float]
    n_found: int
    wrist_rotation_deg: float
    servo_converged: bool
    servo_iterations: int
    grasp_success: bool
    lift_height_m: float
    status: str
    reason: str
    stage_times: dict = field(default_factory=dict)
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    renders: int = 0
    refined_object_angle_deg: Optional[float] = None
    refine_rotation_deg: float = 0.0
    target_precision: Optional[float] = None

    def to_dict(self) -> dict:
        """Plain JSON-able dict."""
        return asdict(self)

    def demo_json(self) -> dict:
        """The demo's result.json: exactly :data:`RESULT_KEYS`."""
        d = self.to_dict()
        return {k: d[k] for k in RESULT_KEYS}


def _deg(x) -> Optional[float]:
    return None if x is None or not math.isfinite(x) else round(math.degrees(float(x)), 3)


class _Pictures:
    """Collects the wrist frame at each stage (with the overlay) and the outside views."""

    def __init__(self, out_dir: Path):
        self.out = out_dir
        self.out.mkdir(parents=True, exist_ok=True)
        self.written = []

    def wrist(self, name, rgb, detection=None, caption=""):
        img = draw_overlay(rgb, detection) if detection is not None else rgb.copy()
        if caption:
            cv2.putText(img, caption, (10, img.shape[0] - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.6,
                        (255, 255, 255), 3, cv2.LINE_AA)
            cv2.putText(img, caption, (10, img.shape[0] - 12), cv2.FONT_HERSHEY_SIMPLEX, 0.6,
                        (0, 0, 0), 1, cv2.LINE_AA)
        self.save(name, img)

    def save(self, name, rgb):
        path = self.out / f"{name}.png"
        cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        self.written.append(path)


#: Where along each approach (0 = 35 cm, 1 = 20 cm) the evaluation's scripted approach stops
#: before the grasp starts and FastOrient measures. The lateral camera looks horizontally from
#: 8 cm above the table, so at 20 cm the object sits on the bottom edge of the image (cut off,
#: and farther from the centre than background items on the horizon); at 29 cm it is whole and
#: the nearest region to the centre. From above, a 17 cm banana turned along the image's short
#: side no longer fits at 20 cm; at 24.5 cm it does.
REACH_FRACTION = {"top": 0.7, "angulated": 0.7, "variable": 0.7, "lateral": 0.4}


def warm_up_renderer(world) -> None:
    """Draw once after a reset: the eglRenderer's first draw after bodies were removed and made
    can differ slightly from the next ones, which would make a trial depend on the one before."""
    pose = world.camera_pose()
    world.camera.render(pose.position, pose.rotation, segmentation=False)


def default_config(world) -> SupervisorConfig:
    """SupervisorConfig defaults with the simulated arm's joint limits and base position."""
    return SupervisorConfig(joint_lower=tuple(world.robot.lower), joint_upper=tuple(world.robot.upper),
                            robot_xy=tuple(float(v) for v in world.robot.base_position[:2]))


def make_world(gui: bool = False):
    """A SimWorld (imported here so that importing this module stays light)."""
    from fastorient.sim.world import SimWorld
    return SimWorld(gui=gui)


def run_trial(object: str, background: str, approach: str, yaw: Optional[float] = None, seed: int = 0,
              paper: bool = False, out_dir=None, world=None, config: Optional[SupervisorConfig] = None,
              gui: bool = False) -> TrialResult:
    """Run one grasp in the simulator, lock-step.

    Args:
        object, background, approach: scene names (ValueError listing the valid ones).
        yaw: the object's yaw on the table (rad); None draws it from ``seed``.
        seed: places the object (and clutter).
        paper: FastOrient in the paper's mode instead of the improved one.
        out_dir: write pictures and result.json there (None: nothing written).
        world: a SimWorld to reuse (it is reset; it stays open); None opens and closes one.
        config: supervisor settings (None: defaults with the world's joint limits).
        gui: open PyBullet's GUI (only when ``world`` is None).

    Returns:
        TrialResult.
    """
    wall0 = time.perf_counter()
    own = world is None
    if own:
        world = make_world(gui=gui)
    try:
        return _run(world, object, background, approach, yaw, seed, paper, out_dir, config, wall0)
    finally:
        if own:
            world.close()


def _run(world, object, background, approach, yaw, seed, paper, out_dir, config, wall0):
    spec = world.reset(object, background, approach, yaw=yaw, seed=seed)
    warm_up_renderer(world)
    if config is None:
        config = default_config(world)
    detector = FastOrient(Params(mode="paper") if paper else None)
    sup = GraspSupervisor(config, detector)
    pics = _Pictures(Path(out_dir)) if out_dir is not None else None
    captured = {}

    def on_frame(stage, rgb):
        if pics is not None and (stage != Stage.ORIENT or sup.estimate is None):
            captured.setdefault(stage, rgb)   # the first frame of ORIENT and of SERVO
            captured[(stage, "last")] = rgb

    if pics is not None:
        pics.save("outside_before", world.outside_rgb())
        pics.wrist("wrist_0_start", world.camera_rgb(), caption="start of the approach (35 cm)")
    # The paper's scripted approach: a step of the evaluation, before the grasp (which starts
    # from wherever the camera is).
    world.move_along_approach(REACH_FRACTION.get(world.approach.name, 1.0))
    robot = LockstepRobot(world, on_frame=on_frame)
    truth = truth_for = target_precision = None
    sup.start(world.sim_time)
    stage = sup.stage
    steps = 0
    while not sup.done:
        obs = robot.observe(sup.stage, sup.wants_frame)
        cmd = sup.update(obs)
        if sup.estimate is not None and sup.estimate is not truth_for:
            # The camera has not moved since the frames (a retry measures again further back).
            truth, truth_for = world.ground_truth(with_mask=False), sup.estimate
            target_precision = _target_precision(world, sup.estimate)
        if pics is not None and sup.stage != stage:
            _stage_picture(pics, world, stage, sup, captured)
        stage = sup.stage
        robot.execute(cmd)
        steps += 1
        if steps > 20000:  # the supervisor's timeouts end a trial long before this
            sup.cancel("runaway trial")
    if truth is None:
        truth = world.ground_truth(with_mask=False)
    res = sup.result
    gt_final = world.ground_truth(with_mask=False)
    success = bool(res.success and gt_final.held and gt_final.lift_height >= 0.8 * config.lift_height)
    true_angle = truth.object_angle
    est_angle = res.object_angle if res.found and math.isfinite(res.object_angle) else None
    err = None
    if est_angle is not None and math.isfinite(true_angle) and not truth.round:
        err = abs(math.degrees(axial_difference(est_angle, true_angle)))
    result = TrialResult(
        object=spec.object, background=spec.background, approach=spec.approach,
        yaw_deg=round(math.degrees(spec.yaw), 3), seed=spec.seed, mode="paper" if paper else "improved",
        round=bool(truth.round), true_object_angle_deg=_deg(true_angle),
        estimated_object_angle_deg=_deg(est_angle),
        orientation_error_deg=None if err is None else round(err, 3),
        category=orientation_category(err, res.found, truth.round),
        spread_deg=_deg(res.spread) if res.found else None, n_found=res.n_found,
        wrist_rotation_deg=round(math.degrees(res.wrist_rotation), 3),
        servo_converged=bool(res.servo_converged), servo_iterations=int(res.servo_iterations),
        grasp_success=success, lift_height_m=round(float(gt_final.lift_height), 4),
        status=res.status.value, reason=res.reason,
        stage_times={k: round(v, 3) for k, v in res.stage_times.items()},
        sim_time_s=round(world.sim_time, 3), wall_time_s=0.0, renders=robot.renders,
        refined_object_angle_deg=_deg(res.refined_object_angle) if res.refined else None,
        refine_rotation_deg=round(math.degrees(res.refine_rotation), 3),
        target_precision=None if target_precision is None else round(target_precision, 4))
    if pics is not None:
        pics.wrist("wrist_6_end", world.camera_rgb(),
                   caption=f"{result.status}: {'lifted and held' if success else result.reason}")
        pics.save("outside_after", world.outside_rgb())
    result.wall_time_s = round(time.perf_counter() - wall0, 3)
    if pics is not None:
        (pics.out / "result.json").write_text(json.dumps(result.demo_json(), indent=2) + "\n")
        (pics.out / "trial.json").write_text(json.dumps(result.to_dict(), indent=2) + "\n")
    return result


def _target_precision(world, estimate) -> Optional[float]:
    """Share of the last found ORIENT target's pixels on the object (truth, for scoring)."""
    last = next((d for d in reversed(estimate.detections) if d.found and d.mask is not None), None)
    if last is None:
        return None
    mask = world.object_mask()
    return float((last.mask & mask).sum()) / max(int(last.mask.sum()), 1)


def _stage_picture(pics, world, finished, sup, captured):
    """The picture for a stage that has just ended."""
    res = sup._info
    if finished == Stage.ORIENT and sup.estimate is not None and Stage.ORIENT in captured:
        frame = captured[(Stage.ORIENT, "last")]
        det = sup.estimate.detections[-1]
        pics.wrist("wrist_1_orient", frame, det,
                   caption=f"ORIENT: object {math.degrees(res.object_angle):.1f} deg, "
                           f"wrist {math.degrees(res.wrist_rotation):+.1f} deg")
    elif finished == Stage.SERVO and Stage.SERVO in captured:
        first = captured[Stage.SERVO]
        pics.wrist("wrist_2_rotated", first, sup.detector.detect(first),
                   caption="top-down pre-grasp, fingers across the axis" if res.top_down
                   else "after the wrist rotation")
        pics.wrist("wrist_3_servoed", captured[(Stage.SERVO, "last")], sup.last_detection,
                   caption=f"SERVO: {res.servo_iterations} steps, "
                           f"{'converged' if res.servo_converged else 'not converged'}")
    elif finished == Stage.GRASP:
        pics.wrist("wrist_4_grasp", world.camera_rgb(), caption="GRASP: inserted and closed")
    elif finished == Stage.LIFT:
        pics.wrist("wrist_5_lift", world.camera_rgb(), caption="LIFT: raised 10 cm")


__all__ = ["TrialResult", "run_trial", "RESULT_KEYS", "WORK_STAGES"]
