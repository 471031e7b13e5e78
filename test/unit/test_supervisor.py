"""The grasp supervisor's state machine, stepped against a small camera model (no simulator).

The "world" is a flat coloured ellipse seen face-on by a pinhole camera; the real FastOrient
detects it in rendered frames and the real ViSP servo drives the camera. Discrete motions finish
at once (or never, for the timeout test); twists move the camera as in bench/bench_servo.py.
"""
import dataclasses
import math

import cv2
import numpy as np
import pytest

from fastorient import FastOrient
from fastorient.control import grasp_geometry
from fastorient.control.intrinsics import Intrinsics
from fastorient.control.supervisor import (MOTION_KINDS, Command, CommandKind, GraspSupervisor, GripperState,
                                           Observation, Stage, SupervisorConfig)

W, H, F = 640, 480, 520.0
INTR = Intrinsics(F, F, (W - 1) / 2, (H - 1) / 2, W, H)
DT = 0.1


DOWN = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # optical frame looking down


class CameraWorld:
    """An ellipse (semi axes in m) at (tx, ty, tz) in the camera frame, long axis at ``angle``.

    The camera looks straight down at a table (z = 0) on which the ellipse's centre lies 2 cm
    high (SupervisorConfig.object_centre_height); Cartesian moves finish at once (or never),
    the gripper stalls on the object at a 4 cm gap.
    """

    def __init__(self, angle_deg=30.0, semi=(0.06, 0.02), offset=(0.02, -0.015), depth=0.20):
        self.tx, self.ty = offset
        self.tz = depth
        self.angle = math.radians(angle_deg)  # on screen, counter-clockwise
        self.semi = semi
        self.wrist = 0.3
        self.visible = True
        self.done_seq = -1
        self.failed_seq = -1
        self.complete_motions = True
        self.gripper = None
        self.gap = 0.14
        self.lifted = 0.0
        self.object_width = 0.04
        self.t = 0.0
        self.seq = 0
        self.log = []

    def render(self):
        img = np.full((H, W, 3), (205, 185, 150), np.uint8)  # beige
        if self.visible:
            c = (F * self.tx / self.tz + INTR.cx, F * self.ty / self.tz + INTR.cy)
            axes = (2 * F * self.semi[0] / self.tz, 2 * F * self.semi[1] / self.tz)
            cv2.ellipse(img, (c, axes, -math.degrees(self.angle)), (200, 30, 30), -1)
        return img

    def camera_position(self):
        return np.array([0.0, 0.0, self.tz + 0.02 + self.lifted])

    def observe(self, frame=True, stamp_age=0.0, repeat_seq=False):
        if frame and not repeat_seq:
            self.seq += 1
        return Observation(t=self.t, rgb=self.render() if frame else None, frame_seq=self.seq if frame else None,
                           frame_stamp=self.t - stamp_age if frame else None, intrinsics=INTR,
                           wrist_angle=self.wrist, joint_positions=(0, -1.5, -1.5, -1.5, 1.57, self.wrist),
                           camera_position=self.camera_position(), camera_rotation=DOWN, surface_z=0.0,
                           done_seq=self.done_seq, failed_seq=self.failed_seq, gripper=self.gripper,
                           gripper_opening=self.gap)

    def execute(self, cmd: Command):
        self.log.append(cmd)
        if cmd.kind == CommandKind.TWIST:
            vx, vy, vz, _, _, wz = np.asarray(cmd.twist) * DT
            self.tx, self.ty, self.tz, self.angle = self.tx - vx, self.ty - vy, self.tz - vz, self.angle + wz
        elif cmd.kind in MOTION_KINDS:
            if cmd.seq > self.done_seq and self.complete_motions:
                if cmd.kind == CommandKind.ROTATE_WRIST:
                    d = cmd.wrist_angle - self.wrist  # +d on the wrist turns the image by +d
                    self.angle += d                   # about the optical axis: the offset turns too
                    c, s = math.cos(d), math.sin(d)
                    self.tx, self.ty = c * self.tx + s * self.ty, -s * self.tx + c * self.ty
                    self.wrist = cmd.wrist_angle
                elif cmd.kind == CommandKind.CENTRE:  # across the optical axis (camera y is world -y)
                    move = np.asarray(cmd.position, dtype=float) - self.camera_position()
                    self.tx, self.ty, self.tz = self.tx - move[0], self.ty + move[1], self.tz - move[2]
                elif cmd.kind in (CommandKind.INSERT, CommandKind.BACKOFF):
                    self.tz += float(cmd.position[2] - self.camera_position()[2])
                elif cmd.kind == CommandKind.LIFT:
                    self.lifted += float(cmd.position[2] - self.camera_position()[2])
                elif cmd.kind == CommandKind.CLOSE_GRIPPER:
                    held = self.visible and self.tz < 0.1
                    self.gap = self.object_width if held else 0.0
                    self.gripper = GripperState(self.gap, 40.0, stalled=held, reached_goal=not held, seq=cmd.seq)
                self.done_seq = cmd.seq
        self.t += DT


def run(world, sup, max_steps=400, **observe_kwargs):
    sup.start(world.t)
    stages = [sup.stage]
    for _ in range(max_steps):
        cmd = sup.update(world.observe(**observe_kwargs))
        world.execute(cmd)
        if sup.stage != stages[-1]:
            stages.append(sup.stage)
        if sup.done:
            break
    return stages


def kinds(world):
    return [c.kind for c in world.log]


def test_normal_path_reaches_every_stage_and_succeeds():
    # near the centre: it stays clear of the border as the view turns (no centring first)
    world = CameraWorld(angle_deg=30.0, offset=(0.008, -0.006))
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    stages = run(world, sup)
    assert stages == [Stage.ORIENT, Stage.SERVO, Stage.GRASP, Stage.LIFT, Stage.VERIFY, Stage.SUCCEEDED]
    res = sup.result
    assert res.success and res.status == Stage.SUCCEEDED and res.reason == ""
    assert abs(math.degrees(res.object_angle) - 30.0) < 2.0
    # Fingers close along image x: the wrist turned the long axis to the vertical (the short way).
    assert abs(math.degrees(res.wrist_rotation) - 60.0) < 2.0
    assert abs(abs(math.degrees(world.angle)) - 90.0) < 2.0
    assert res.servo_converged and res.servo_iterations >= 2
    assert abs(world.tx) < 0.004 and abs(world.ty) < 0.004
    order = [k for k in kinds(world) if k not in (CommandKind.HOLD, CommandKind.TWIST)]
    assert order == [CommandKind.ROTATE_WRIST, CommandKind.INSERT, CommandKind.CLOSE_GRIPPER,
                     CommandKind.LIFT, CommandKind.STOP]
    assert res.held and abs(res.grip_width - 0.04) < 1e-9 and abs(res.lift_height - 0.10) < 1e-9
    # The depth at ORIENT came from the table plane: the ellipse is 20 cm away.
    assert abs(res.look_depth - 0.20) < 0.01
    assert set(res.stage_times) == {"ORIENT", "SERVO", "GRASP", "LIFT", "VERIFY"}
    assert all(v >= 0 for v in res.stage_times.values())
    # The servo holds the wrist: no rotation about the optical axis in any twist.
    assert all(c.twist[5] == 0 for c in world.log if c.kind == CommandKind.TWIST)


@pytest.mark.parametrize("centre", [True, False])
def test_an_object_that_would_cross_the_border_once_turned_is_centred_first(centre):
    # 30 deg, its centroid (-117, +88) px off the centre: turned to the vertical it would reach
    # below the image's bottom border.
    world = CameraWorld(angle_deg=30.0, offset=(-0.045, 0.034), depth=0.20)
    sup = GraspSupervisor(SupervisorConfig(centre_before_turn=centre), FastOrient())
    seen = {}
    sup.start(world.t)
    for _ in range(400):
        cmd = sup.update(world.observe())
        if cmd.kind == CommandKind.ROTATE_WRIST and "turn" not in seen:
            seen["turn"] = (world.tx, world.ty, world.tz)
        world.execute(cmd)
        if sup.done:
            break
    assert sup.result.success, sup.result.reason
    motions = [k for k in kinds(world) if k in MOTION_KINDS]
    tx, ty, tz = seen["turn"]
    if centre:
        assert motions[:2] == [CommandKind.CENTRE, CommandKind.ROTATE_WRIST]
        # on the optical axis when the wrist turns, at the same distance along it
        assert math.hypot(tx, ty) < 0.004 and abs(tz - 0.20) < 0.004
        assert abs(sup.result.look_depth - math.sqrt(0.20 ** 2 + 0.045 ** 2 + 0.034 ** 2)) < 0.01
    else:
        assert motions[0] == CommandKind.ROTATE_WRIST and CommandKind.CENTRE not in motions
        assert math.hypot(tx, ty) > 0.05


def test_orientation_uses_fifteen_fresh_frames():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run(world, sup)
    assert sup.estimate.n_frames == 15 and sup.result.n_found == 15


def test_round_object_gets_no_wrist_motion():
    world = CameraWorld(semi=(0.03, 0.03))
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run(world, sup)
    assert sup.result.success and sup.result.is_round
    assert CommandKind.ROTATE_WRIST not in kinds(world)
    assert sup.result.wrist_rotation == 0.0 and world.wrist == 0.3


def test_not_found_aborts_without_wrist_motion():
    world = CameraWorld()
    world.visible = False
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    stages = run(world, sup)
    assert stages[-1] == Stage.ABORTED and "nothing in view" in sup.result.reason
    assert sup.result.failed_stage == Stage.ORIENT
    # It backed off 10 cm along the optical axis once, looked again, then refused.
    moves = [k for k in kinds(world) if k not in (CommandKind.HOLD, CommandKind.STOP)]
    assert moves == [CommandKind.BACKOFF]
    assert abs(world.tz - 0.30) < 1e-9


def test_a_target_cut_by_the_border_is_seen_after_backing_off():
    world = CameraWorld(depth=0.20)
    world.visible = False
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(world.t)
    for _ in range(400):
        cmd = sup.update(world.observe())
        world.execute(cmd)
        if cmd.kind == CommandKind.BACKOFF:
            world.visible = True  # farther back, the object is whole in view
        if sup.done:
            break
    assert sup.result.success, sup.result.reason
    assert abs(sup.result.look_depth - 0.30) < 0.02


def test_nothing_between_the_fingers_aborts_before_the_lift():
    world = CameraWorld()
    world.object_width = 0.0  # the gripper closes to 0 without stalling
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    orig = world.execute

    def execute(cmd):
        orig(cmd)
        if cmd.kind == CommandKind.CLOSE_GRIPPER:
            world.gap = 0.0
            world.gripper = GripperState(0.0, 0.0, stalled=False, reached_goal=True, seq=cmd.seq)
    world.execute = execute
    stages = run(world, sup)
    assert stages[-1] == Stage.ABORTED and sup.result.failed_stage == Stage.GRASP
    assert "nothing between the fingers" in sup.result.reason
    assert CommandKind.LIFT not in kinds(world)


def test_an_object_that_slips_out_during_verify_is_not_held():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    _run_to(world, sup, Stage.VERIFY)
    world.gap = 0.0  # the squeezing fingers closed: the object fell out
    world.execute(sup.update(world.observe()))
    assert sup.result.status == Stage.ABORTED and "not held" in sup.result.reason


def _run_to(world, sup, stage, max_steps=200):
    sup.start(world.t)
    for _ in range(max_steps):
        world.execute(sup.update(world.observe()))
        if sup.stage == stage:
            return
    raise AssertionError(f"never reached {stage}")


def test_cancel_stops_at_once_and_ends_cancelled():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    _run_to(world, sup, Stage.SERVO)
    world.execute(sup.update(world.observe()))
    sup.cancel("user let go")
    cmd = sup.update(world.observe())
    assert cmd.kind == CommandKind.STOP and not cmd.moves
    assert sup.done and sup.result.status == Stage.CANCELLED and sup.result.reason == "user let go"
    assert sup.result.failed_stage == Stage.SERVO
    assert sup.update(world.observe()).kind == CommandKind.STOP  # stays stopped


def test_lost_target_holds_then_aborts():
    world = CameraWorld()
    cfg = SupervisorConfig(lost_frames=4)
    sup = GraspSupervisor(cfg, FastOrient())
    _run_to(world, sup, Stage.SERVO)
    world.visible = False
    cmds = []
    for _ in range(10):
        cmds.append(sup.update(world.observe()))
        world.execute(cmds[-1])
        if sup.done:
            break
    assert sup.result.status == Stage.ABORTED and "lost" in sup.result.reason
    assert len(cmds) == 4
    assert all(not c.moves for c in cmds)


def test_timeout_aborts_with_a_reason():
    world = CameraWorld()
    world.complete_motions = False  # the arm never reports the wrist rotation done
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    stages = run(world, sup, max_steps=400)
    assert stages[-1] == Stage.ABORTED
    assert "timeout in ORIENT" in sup.result.reason
    limit = sup.config.timeouts[Stage.ORIENT]
    assert limit <= sup.result.stage_times["ORIENT"] <= limit + 2.0  # + the frames it waited for


@pytest.mark.parametrize("how", ["old_stamp", "repeated_seq", "no_frame"])
def test_stale_frames_never_move_and_finally_abort(how):
    world = CameraWorld()
    cfg = SupervisorConfig(stale_after=0.3, stale_timeout=1.0)
    sup = GraspSupervisor(cfg, FastOrient())
    _run_to(world, sup, Stage.SERVO)
    kwargs = {"old_stamp": {"stamp_age": 0.5}, "repeated_seq": {"repeat_seq": True},
              "no_frame": {"frame": False}}[how]
    cmds = []
    for _ in range(30):
        cmds.append(sup.update(world.observe(**kwargs)))
        world.execute(cmds[-1])
        if sup.done:
            break
    assert all(not c.moves for c in cmds)
    assert sup.result.status == Stage.ABORTED and "stale" in sup.result.reason


def test_malformed_frame_is_ignored():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    _run_to(world, sup, Stage.SERVO)
    obs = world.observe()
    obs.rgb = obs.rgb[:, :, :2].copy()  # two channels
    cmd = sup.update(obs)
    assert cmd.kind == CommandKind.HOLD and not cmd.moves


def test_failed_motion_and_joint_limits_abort():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(0.0)
    for _ in range(40):
        cmd = sup.update(world.observe())
        world.t += DT
        if cmd.kind in MOTION_KINDS:
            break
    assert cmd.kind == CommandKind.CENTRE  # the first motion (65 px off the centre, 312 px long)
    world.failed_seq = cmd.seq
    assert sup.update(world.observe()).kind == CommandKind.STOP
    assert sup.result.status == Stage.ABORTED and "could not be done" in sup.result.reason

    world = CameraWorld()
    cfg = SupervisorConfig(joint_lower=(-6.0,) * 6, joint_upper=(6.0,) * 6)
    sup = GraspSupervisor(cfg, FastOrient())
    sup.start(0.0)
    obs = world.observe()
    obs.joint_positions = (0.0, 0.0, 0.0, 0.0, 0.0, 5.999)
    assert sup.update(obs).kind == CommandKind.STOP
    assert "joint limits" in sup.result.reason


def test_time_going_backwards_is_an_error():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(1.0)
    with pytest.raises(ValueError):
        sup.update(Observation(t=0.5))
    with pytest.raises(RuntimeError):
        GraspSupervisor(SupervisorConfig(), FastOrient()).update(Observation(t=0.0))


def test_tilted_camera_goes_to_a_top_down_pregrasp_across_the_object():
    # A camera 60 degrees down looks at a rod lying along world y on a table at z = 0.
    world = CameraWorld(angle_deg=0.0, offset=(0.0, 0.0))
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    el = math.radians(60)
    z = np.array([math.cos(el), 0.0, -math.sin(el)])       # travel along +x, downward
    y = -np.array([math.sin(el), 0.0, math.cos(el)])
    rot = np.column_stack([np.cross(y, z), y, z])
    pos = np.array([0.0, 0.0, 0.0]) - 0.20 * z + np.array([0.0, 0.0, 0.02])
    sup.start(0.0)
    for _ in range(20):
        obs = world.observe()
        obs.camera_position, obs.camera_rotation, obs.surface_z = pos, rot, 0.0
        cmd = sup.update(obs)
        world.execute(cmd)
        if cmd.kind == CommandKind.PREGRASP:
            break
    assert cmd.kind == CommandKind.PREGRASP and sup.result is None
    assert grasp_geometry.tilt_from_vertical(cmd.rotation) < 1e-6
    # The ellipse lies along image x = world y: the fingers (camera x) close along world x.
    assert abs(abs(cmd.rotation[0, 0]) - 1.0) < 0.05
    assert abs(cmd.position[2] - (0.02 + sup.config.pregrasp_height)) < 0.03 and abs(cmd.position[1]) < 0.01


def _run_with_camera(world, sup, frame_every, max_steps=2000):
    """Run with a camera that delivers a new frame every ``frame_every`` updates."""
    sup.start(world.t)
    for i in range(max_steps):
        world.execute(sup.update(world.observe(frame=i % frame_every == 0)))
        if sup.done:
            break


def test_a_slow_camera_does_not_time_out_orient_or_servo():
    # 0.83 Hz: the 15 ORIENT frames take 18 s (over ORIENT's 15 s) and every servo step 1.2 s
    # (the servo's twist is kept 0.25 s after each frame, then the arm holds still).
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(total_timeout=120.0), FastOrient())
    _run_with_camera(world, sup, frame_every=12)
    assert sup.result.success, sup.result.reason
    assert sup.result.stage_times["ORIENT"] > sup.config.timeouts[Stage.ORIENT]
    assert sup.estimate.n_frames == 15


def test_the_whole_grasp_has_a_time_limit():
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(total_timeout=5.0), FastOrient())
    _run_with_camera(world, sup, frame_every=8)
    assert sup.result.status == Stage.ABORTED and "more than 5 s" in sup.result.reason
    assert 5.0 < world.t <= 5.0 + 2 * DT


def test_a_camera_that_stops_in_orient_still_aborts_without_motion():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(stale_timeout=1.0), FastOrient())
    _run_to(world, sup, Stage.ORIENT)
    for _ in range(5):  # a few frames, then none
        world.execute(sup.update(world.observe()))
    cmds = []
    for _ in range(40):
        cmds.append(sup.update(world.observe(frame=False)))
        world.execute(cmds[-1])
        if sup.done:
            break
    assert sup.result.status == Stage.ABORTED and "stale" in sup.result.reason
    assert all(not c.moves for c in cmds)
    assert world.t < 5.0  # long before ORIENT's own timeout


def test_servo_gives_up_after_its_step_limit():
    world = CameraWorld()
    cfg = SupervisorConfig(servo_max_steps=3, servo_position_tolerance=1e-9, servo_accept_error=0.0)
    sup = GraspSupervisor(cfg, FastOrient())
    run(world, sup)
    assert sup.result.status == Stage.ABORTED and "after 3 steps" in sup.result.reason
    assert sup.result.servo_iterations == 3


def test_reachable_surface_mask_of_a_level_camera():
    # Looking horizontally from 8 cm above the table: above the horizon nothing is reachable,
    # just below it the table is too far, further down it is within reach.
    rot = np.column_stack([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])  # z along +x, y down
    mask = grasp_geometry.reachable_surface_mask(INTR, (0.0, 0.0, 0.08), rot, 0.0, 0.5)
    assert mask.shape == (H, W)
    assert not mask[:int(INTR.cy)].any()
    row = int(INTR.cy + F * 0.08 / 0.5)  # the table row at 0.5 m
    assert not mask[row - 12, W // 2] and mask[row + 12, W // 2] and mask[H - 1].all()
    down = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    assert grasp_geometry.reachable_surface_mask(INTR, (0.0, 0.0, 0.3), down, 0.0, 0.5).all()


def test_tilted_view_looks_again_from_above_and_corrects_the_wrist():
    # The camera model does not change the view at the pre-grasp, so the second look from above
    # sees the ellipse still along image x: the fingers (image x) must turn across it.
    world = CameraWorld(angle_deg=0.0, offset=(0.0, 0.0))
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    el = math.radians(60)
    z = np.array([math.cos(el), 0.0, -math.sin(el)])
    y = -np.array([math.sin(el), 0.0, math.cos(el)])
    rot = np.column_stack([np.cross(y, z), y, z])
    pos = -0.20 * z + np.array([0.0, 0.0, 0.02])
    sup.start(0.0)
    seen = []
    for _ in range(400):
        obs = world.observe()
        if CommandKind.PREGRASP not in seen:  # the camera model then looks from above
            obs.camera_position, obs.camera_rotation, obs.surface_z = pos, rot, 0.0
        cmd = sup.update(obs)
        world.execute(cmd)
        seen.append(cmd.kind)
        if sup.done:
            break
    motions = [k for k in seen if k not in (CommandKind.HOLD, CommandKind.TWIST)]
    assert motions[:2] == [CommandKind.PREGRASP, CommandKind.ROTATE_WRIST]
    res = sup.result
    assert res.success and res.top_down and res.refined
    assert abs(math.degrees(res.refined_object_angle)) < 2.0
    assert abs(abs(math.degrees(res.refine_rotation)) - 90.0) < 2.0
    assert abs(abs(math.degrees(world.angle)) - 90.0) < 2.0
    assert sup.refined_estimate.n_frames == sup.config.refine_frames


def test_servo_aims_anew_when_another_region_takes_over():
    # Mid-servo the target's image area drops to a quarter (another, smaller part of the object
    # is now the region nearest the centre): the goal area is set anew, the grasp goes on.
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    _run_to(world, sup, Stage.SERVO)
    for _ in range(3):
        world.execute(sup.update(world.observe()))
    goal = sup.servo_stage.servo.desired_area_px
    world.semi = (world.semi[0] / 2, world.semi[1] / 2)
    for _ in range(300):
        world.execute(sup.update(world.observe()))
        if sup.done:
            break
    assert sup.result.success, sup.result.reason
    assert sup.result.servo_retargets == 1
    assert sup.servo_stage.servo.desired_area_px < 0.6 * goal  # a quarter of the area, aimed closer


def test_a_missing_camera_pose_holds_the_grasp_until_tf_is_back():
    # tf drops out as ORIENT decides and as SERVO converges: nothing that needs the pose starts
    # (no wrist turn, no final approach; the image-based servo may go on), then the grasp goes on.
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(world.t)
    window, gaps, held_in = 0, 0, set()
    for _ in range(600):
        obs = world.observe()
        if window == 0 and gaps == 0 and sup.stage == Stage.ORIENT and len(sup._frames) == 14:
            window = 5
        if window == 0 and gaps == 5 and sup.stage == Stage.SERVO and sup.servo_stage is not None \
                and sup.servo_stage.error < 0.005:
            window = 8
        if window:
            obs.camera_position = obs.camera_rotation = None
        cmd = sup.update(obs)
        if window:
            assert cmd.kind not in MOTION_KINDS, cmd
            assert sup.stage != Stage.ORIENT or not cmd.moves, cmd
            held_in.add(sup.stage)
            window -= 1
            gaps += 1
        world.execute(cmd)
        if sup.done:
            break
    assert gaps == 13 and {Stage.ORIENT, Stage.GRASP} <= held_in, (gaps, held_in)
    assert sup.result.success, sup.result.reason


class LaggingCamera(CameraWorld):
    """A camera whose frames arrive ``lag`` updates after they were taken (a renderer or a
    network in between), one new frame per update, stamped when it was taken."""

    def __init__(self, lag, **kwargs):
        super().__init__(**kwargs)
        self.lag = lag
        self.taken = []   # (t, frame) in the order taken

    def observe(self, frame=True, stamp_age=0.0, repeat_seq=False):
        self.taken.append((self.t, self.render()))
        obs = super().observe(frame=False)
        if len(self.taken) <= self.lag:
            return obs
        stamp, rgb = self.taken[-1 - self.lag]
        self.seq += 1
        return dataclasses.replace(obs, rgb=rgb, frame_seq=self.seq, frame_stamp=stamp)


@pytest.mark.parametrize("lag", [0, 1, 2, 4])
def test_servo_steps_on_frames_taken_after_its_last_twist(lag):
    # Frames up to 0.4 s late: each servo step waits for a frame that shows its last twist, so
    # latency slows the servo down but does not make it overshoot or run out of steps.
    world = LaggingCamera(lag)
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run(world, sup, max_steps=1500)
    assert sup.result.success, sup.result.reason
    assert sup.result.servo_iterations <= 20, sup.result.servo_iterations
