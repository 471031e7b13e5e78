"""One teleoperated grasp in lock-step: a scripted user drives, the wrist follows, the grasp grasps.

What bringup_teleop_sim.launch runs, on one thread, in simulated time, without ROS:

    UserModel (Joy at joy_rate) -> JoystickMapper -> TeleopArbiter -> camera twist -> ArmBridge
        -> SimDriver (joint velocities);
    each wrist frame (camera_rate) -> FastOrient.detect -> AutoWrist (+ the grasp button's
        GraspView) ; AutoWrist.command (auto_wrist_rate) -> the bridge's wrist target;
    the grasp press -> a GraspSupervisor from the current pose through LockstepRobot (its own
        frames, executor, the same kind of bridge and driver), as grasp_supervisor_node does.

The user (:class:`~fastorient.teleop.user_model.UserModel`) is the only reader of the
simulator's truth (``world.ground_truth``: where the object is in the image, how far, how far
off the wrist is): it stands for the user's eyes. Nothing on the grasp path reads it; the truth
also scores the trial (held and lifted ``lift_threshold`` m).

teleop_node's timer (a repeat of the held stick between Joy messages) is not modelled: Joy comes
every 0.05 s, within the bridge's 0.1 s twist watchdog.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, replace
from typing import Optional, Tuple

import numpy as np

from fastorient import FastOrient
from fastorient.control import grasp_geometry
from fastorient.control.arm_bridge import BridgeConfig
from fastorient.control.supervisor import GraspSupervisor, Stage
from fastorient.control.wrist import WristLimits
from fastorient.eval.lockstep import LockstepRobot
from fastorient.eval.trial import default_config
from fastorient.sim.scene import TABLE
from fastorient.teleop.arbiter import GraspView, TeleopArbiter
from fastorient.teleop.auto_wrist import AutoWrist, AutoWristConfig, JointHistory, Observation
from fastorient.teleop.input_counter import InputCounter
from fastorient.teleop.joystick import JoystickConfig, JoystickMapper
from fastorient.teleop.user_model import Percept, UserConfig, UserModel

CONTROL_RATE = 60.0   #: [Hz] lock-step ticks (LockstepRobot's control period)


@dataclass
class TeleopTrialResult:
    """One teleoperated trial.

    Attributes:
        object, background, approach, yaw_deg, seed: the scene.
        auto_wrist: automatic wrist control was on.
        user_seed: the user model's seed; reaction_time_s: its reaction time.
        start_offset_m: (x, y) camera offset from the approach start in the camera frame.
        success: held and lifted ``lift_threshold`` (truth) after a succeeded grasp.
        lift_time_s: [simulated s] from the start until the object was first held that high.
        first_press_s: [simulated s] until the first grasp press.
        sim_time_s, wall_time_s: the trial's simulated and wall-clock seconds.
        inputs, stick_onsets, button_presses, presses_*: the user's inputs (InputCounter).
        grasp_presses: grasp button presses that reached the arbiter; refused: those refused.
        wrist_error_at_press_deg: |the true gripper angle in the image| at the first press
            (0 = the fingers close across the object); None for a round object.
        distance_at_press_m: camera to object at the first press (truth).
        end: "lifted", "gave_up" (the user ran out of attempts), "not_held" (the supervisor
            reported success, the truth shows no lift) or "timeout".
        grasp_reason: the last grasp's outcome ("" = succeeded; none = no grasp).
        frames: wrist frames FastOrient saw while the user drove.
    """

    object: str
    background: str
    approach: str
    yaw_deg: float
    seed: int
    auto_wrist: bool
    user_seed: int
    reaction_time_s: float
    start_offset_m: Tuple[float, float]
    success: bool = False
    lift_time_s: Optional[float] = None
    first_press_s: Optional[float] = None
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    inputs: int = 0
    stick_onsets: int = 0
    button_presses: int = 0
    presses_deadman: int = 0
    presses_grasp: int = 0
    presses_wrist: int = 0
    presses_toggle: int = 0
    presses_cancel: int = 0
    grasp_presses: int = 0
    refused: int = 0
    wrist_error_at_press_deg: Optional[float] = None
    distance_at_press_m: Optional[float] = None
    end: str = "timeout"
    grasp_reason: str = "none"
    frames: int = 0

    def to_dict(self) -> dict:
        return asdict(self)


def auto_wrist_limits(chain, bridge: BridgeConfig = BridgeConfig()) -> WristLimits:
    """wrist_3's limits less the bridge's margin, as auto_wrist_node takes them from the URDF."""
    return WristLimits(chain.lower[-1] + bridge.joint_margin, chain.upper[-1] - bridge.joint_margin,
                       chain.max_velocity[-1])


def offset_start(world, dx: float, dy: float) -> bool:
    """Move the camera (x right, y down, metres) from its approach start, same rotation (set-up).

    Returns False (the camera stays) when the pose is out of reach or too low over the table.
    """
    if dx == 0.0 and dy == 0.0:
        return True
    pose = world.camera_pose()
    target = pose.position + pose.rotation[:, 0] * dx + pose.rotation[:, 1] * dy
    q = world.robot.inverse(target, pose.rotation, q_seed=world.robot.arm_q())
    if q is None or world.robot.lowest_link_height(q) < TABLE.top_z + 0.07:
        return False
    world.robot.reset_arm(q)
    world.step(30)
    return True


def user_percept(world, t: float, grasp: str) -> Percept:
    """What the user sees (the simulator's truth: the user's eyes)."""
    gt = world.ground_truth(with_mask=False)
    _, w, h = world.camera_intrinsics()
    cu, cv = gt.centroid_px
    error = math.nan if gt.round or not math.isfinite(gt.gripper_angle) else gt.gripper_angle
    return Percept(t=t, visible=bool(gt.visible), offset=((cu - w / 2) / (h / 2), (cv - h / 2) / (h / 2)),
                   distance=float(gt.distance), wrist_error=error, grasp=grasp)


def _ray_distance(det, intrinsics, position, rotation) -> Optional[float]:
    """Camera to the table along the ray through the centroid (auto_wrist_node's distance rule)."""
    ray = grasp_geometry.pixel_ray(det.centroid[0], det.centroid[1], intrinsics, rotation)
    hit = grasp_geometry.intersect_plane_z(position, ray, TABLE.top_z)
    return None if hit is None else float(np.linalg.norm(hit - position))


def _observation(det, robot) -> Observation:
    intr = robot.intrinsics
    if not (det.found and math.isfinite(det.gripper_angle) and math.isfinite(det.object_angle)):
        return Observation(found=False, image_size=(intr.width, intr.height))
    pos, rot = robot.camera_pose()
    return Observation(found=True, gripper_angle=float(det.gripper_angle), is_round=bool(det.is_round),
                       centroid=(float(det.centroid[0]), float(det.centroid[1])), area=float(det.area),
                       bbox_size=(float(det.bbox[2]), float(det.bbox[3])),
                       image_size=(intr.width, intr.height), distance=_ray_distance(det, intr, pos, rot))


def _physics(robot) -> None:
    """One control tick of physics, the bridge updated every ``bridge_steps`` (as LockstepRobot)."""
    w = robot.world
    done = 0
    while done < robot.n_steps:
        n = min(robot.bridge_steps, robot.n_steps - done)
        out = robot.bridge.update(w.robot.arm_q(), w.sim_time)
        robot.driver.command_velocity(out.qdot, w.sim_time)
        robot.driver.step(n)
        done += n


def run_teleop_trial(world, object: str, background: str, approach: str, seed: int, auto_wrist: bool,
                     user_seed: int = 0, start_offset=(0.0, 0.0), user_config: Optional[UserConfig] = None,
                     pad: Optional[JoystickConfig] = None, auto_wrist_config: Optional[AutoWristConfig] = None,
                     detector=None, max_time: float = 60.0, camera_rate: float = 15.0,
                     joy_rate: float = 20.0, auto_wrist_rate: float = 20.0, lift_threshold: float = 0.08,
                     grasp_view_timeout: float = 0.5, yaw: Optional[float] = None) -> TeleopTrialResult:
    """Run one teleoperated trial on ``world`` (a SimWorld; it is reset to the scene).

    Args:
        object, background, approach, seed: the scene (the object's yaw is drawn from ``seed``).
        auto_wrist: automatic wrist control on (the user works with it) or off (wrist buttons).
        user_seed: seeds the user model (its reaction time, gains, noise).
        start_offset: (x, y) [m] camera offset from the approach start (camera frame).
        user_config: the user's habits (its ``auto_wrist`` is set from ``auto_wrist``).
        pad: the pad layout (JoystickConfig; default the Xbox pad's).
        auto_wrist_config: AutoWrist's settings (its limits are replaced by the URDF's).
        detector: a FastOrient (default: the improved mode).
        max_time: [simulated s] the trial's limit.
        camera_rate, joy_rate, auto_wrist_rate: [Hz] divisors of CONTROL_RATE (rounded).
        lift_threshold: [m] the truth's lift for success.
        grasp_view_timeout: teleop_node's: the grasp button needs a found result this recent.
        yaw: [rad] the object's yaw (None: drawn from ``seed``).
    """
    wall0 = time.perf_counter()
    spec = world.reset(object, background, approach, yaw=yaw, seed=seed)
    offset = tuple(float(v) for v in start_offset)
    if not offset_start(world, *offset):
        offset = (0.0, 0.0)
    pad = pad or JoystickConfig()
    detector = detector or FastOrient()
    robot = LockstepRobot(world)
    aw_cfg = replace(auto_wrist_config or AutoWristConfig(), limits=auto_wrist_limits(robot.chain))
    user = UserModel(replace(user_config or UserConfig(), auto_wrist=bool(auto_wrist)), pad,
                     seed=user_seed, auto_wrist_at_start=bool(auto_wrist))
    counter, mapper = InputCounter(pad), JoystickMapper(pad)
    arbiter, view = TeleopArbiter(auto_wrist=bool(auto_wrist)), GraspView(grasp_view_timeout)
    aw, joints = AutoWrist(aw_cfg, enabled=bool(auto_wrist)), JointHistory()
    res = TeleopTrialResult(object=spec.object, background=spec.background, approach=spec.approach,
                            yaw_deg=round(math.degrees(spec.yaw), 3), seed=spec.seed,
                            auto_wrist=bool(auto_wrist), user_seed=int(user_seed),
                            reaction_time_s=round(user.reaction_time, 3), start_offset_m=offset)
    every = {name: max(1, int(round(CONTROL_RATE / rate)))
             for name, rate in (("frame", camera_rate), ("joy", joy_rate), ("aw", auto_wrist_rate))}
    sup_config = default_config(world)
    sup, grasp_state, t0, tick = None, "idle", world.sim_time, 0
    while world.sim_time - t0 <= max_time:
        t = world.sim_time
        joints.add(t, float(world.robot.arm_q()[5]))
        if sup is None and tick % every["frame"] == 0:
            det = detector.detect(world.camera_rgb())
            res.frames += 1
            view.observe(det.found, det.gripper_angle if det.found else math.nan, t)
            aw.observe(_observation(det, robot), joints.at(t), t)
        if sup is None and tick % every["aw"] == 0:
            out = aw.command(joints.latest(), t, every["aw"] / CONTROL_RATE)
            target = out.setpoint if out.setpoint is not None else (math.nan if out.cancel else None)
            if target is not None:
                try:
                    robot.bridge.command_wrist(target, t)
                except ValueError:
                    pass   # refused: the bridge stopped (auto_wrist_node logs it the same way)
        if tick % every["joy"] == 0:
            joy = user.step(user_percept(world, t - t0, grasp_state))
            counter.add(joy.axes, joy.buttons)
            decision = arbiter.step(mapper.update(joy.axes, joy.buttons, t), None, view.problem(t))
            if decision.auto_wrist_changed:
                aw.set_enabled(arbiter.auto_wrist)
            if decision.refused:
                res.grasp_presses += 1
                res.refused += 1
                grasp_state = "refused"
            if decision.twist is not None and sup is None:
                try:
                    robot.bridge.command_twist([*decision.twist, 0.0, 0.0, decision.wrist_rate], t)
                except ValueError:
                    pass
            if decision.start_grasp:
                res.grasp_presses += 1
                if res.first_press_s is None:
                    gt = world.ground_truth(with_mask=False)
                    res.first_press_s = round(t - t0, 3)
                    res.distance_at_press_m = round(float(gt.distance), 4)
                    if not gt.round:
                        res.wrist_error_at_press_deg = round(math.degrees(abs(gt.gripper_angle)), 2)
                # grasp_supervisor_node: a new supervisor and executor per goal, from here.
                robot = LockstepRobot(world)
                sup = GraspSupervisor(sup_config, detector)
                sup.start(world.sim_time)
                aw.set_paused(True)
                grasp_state = "running"
            elif decision.cancel_grasp and sup is not None:
                sup.cancel("cancelled by the user")
            if user.done:
                res.end = "gave_up" if user.phase == "gave_up" else res.end
                break
        if sup is not None:
            cmd = sup.update(robot.observe(sup.stage, sup.wants_frame))
            robot.execute(cmd)
            if res.lift_time_s is None and sup.stage in (Stage.LIFT, Stage.VERIFY, Stage.SUCCEEDED):
                gt = world.ground_truth(with_mask=False)
                if gt.held and gt.lift_height >= lift_threshold:
                    res.lift_time_s = round(world.sim_time - t0, 3)
            if sup.done:
                gt = world.ground_truth(with_mask=False)
                claimed = bool(sup.result.success)
                ok = bool(claimed and gt.held and gt.lift_height >= lift_threshold)
                res.grasp_reason = sup.result.reason
                arbiter.grasp_finished()
                aw.set_paused(False)
                grasp_state = "succeeded" if sup.result.success else "failed"
                sup = None
                if ok:
                    res.success, res.end = True, "lifted"
                    break
                res.lift_time_s = None    # lifted for a moment and dropped: not a lift
                if claimed:
                    res.end = "not_held"  # the supervisor says held, the truth disagrees
                    break
        else:
            _physics(robot)
        tick += 1
    for key, value in counter.summary().items():
        setattr(res, key, value)
    res.sim_time_s = round(world.sim_time - t0, 3)
    res.wall_time_s = round(time.perf_counter() - wall0, 3)
    return res


__all__ = ["TeleopTrialResult", "run_teleop_trial", "user_percept", "offset_start", "auto_wrist_limits",
           "CONTROL_RATE"]
