"""The grasp supervisor with frames and poses late, stale, slow or missing, stepped against a
small camera model (supervisor_world): stale frames never move the arm, a slow or lagging
camera still succeeds, the whole grasp has a time limit, a missing camera pose holds it.
"""
import dataclasses

import pytest

from fastorient import FastOrient
from fastorient.control.supervisor import MOTION_KINDS, GraspSupervisor, Stage, SupervisorConfig

from supervisor_world import DT, CameraWorld, run, run_to, run_with_camera


@pytest.mark.parametrize("how", ["old_stamp", "repeated_seq", "no_frame"])
def test_stale_frames_never_move_and_finally_abort(how):
    world = CameraWorld()
    cfg = SupervisorConfig(stale_after=0.3, stale_timeout=1.0)
    sup = GraspSupervisor(cfg, FastOrient())
    run_to(world, sup, Stage.SERVO)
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


def test_a_camera_that_stops_in_orient_still_aborts_without_motion():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(stale_timeout=1.0), FastOrient())
    run_to(world, sup, Stage.ORIENT)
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


def test_a_slow_camera_does_not_time_out_orient_or_servo():
    # 0.83 Hz: the 15 ORIENT frames take 18 s (over ORIENT's 15 s) and every servo step 1.2 s
    # (the servo's twist is kept 0.25 s after each frame, then the arm holds still).
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(total_timeout=120.0), FastOrient())
    run_with_camera(world, sup, frame_every=12)
    assert sup.result.success, sup.result.reason
    assert sup.result.stage_times["ORIENT"] > sup.config.timeouts[Stage.ORIENT]
    assert sup.estimate.n_frames == 15


def test_the_whole_grasp_has_a_time_limit():
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(total_timeout=5.0), FastOrient())
    run_with_camera(world, sup, frame_every=8)
    assert sup.result.status == Stage.ABORTED and "more than 5 s" in sup.result.reason
    assert 5.0 < world.t <= 5.0 + 2 * DT


def test_a_missing_camera_pose_holds_the_grasp_until_tf_is_back():
    # tf drops out as ORIENT decides and as SERVO converges: nothing that needs the pose starts
    # (no wrist turn, no final approach; the image-based servo may go on), then the grasp goes on.
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(world.t)
    window, gaps, held_in = 0, 0, set()
    for _ in range(600):
        obs = world.observe()
        if window == 0 and gaps == 0 and sup.stage == Stage.ORIENT and len(sup._looked) == 14:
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


class CountingDetector(FastOrient):
    """FastOrient that keeps every frame it is asked to detect in."""

    def __init__(self):
        super().__init__()
        self.frames = []

    def detect(self, rgb, search_mask=None):
        self.frames.append(rgb)
        return super().detect(rgb, search_mask)


def test_orient_detects_each_frame_on_the_tick_it_comes_and_decides_as_estimate_does():
    # All 15 detections in the tick of the 15th frame took 0.6-1.7 s on a loaded Debian 13
    # machine, a tick in which nothing else was watched (grasp_robot_interface.test's stall).
    world = CameraWorld()
    det = CountingDetector()
    sup = GraspSupervisor(SupervisorConfig(), det)
    run_to(world, sup, Stage.ORIENT)
    per_tick = []
    while sup.estimate is None and not sup.done:
        before = len(det.frames)
        world.execute(sup.update(world.observe()))
        per_tick.append(len(det.frames) - before)
    assert sup.estimate is not None and sup.estimate.n_frames == 15
    assert max(per_tick) == 1 and len(det.frames) == 15
    reference = FastOrient().estimate(det.frames[-15:], search_mask=sup._search)
    assert sup.estimate.object_angle == reference.object_angle
    assert sup.estimate.n_found == reference.n_found == 15
