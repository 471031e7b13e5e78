"""What ends a grasp early, stepped against a small camera model (supervisor_world): nothing in
view, nothing between the fingers, a slip, a cancel, a lost target, stage timeouts, the servo's
step limit, failed motions, joint limits, and bad input (a malformed frame, time going back).
"""
import pytest

from fastorient import FastOrient
from fastorient.control.supervisor import (MOTION_KINDS, CommandKind, GraspSupervisor, GripperState, Observation,
                                           Stage, SupervisorConfig)

from supervisor_world import DT, CameraWorld, kinds, run, run_to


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
    run_to(world, sup, Stage.VERIFY)
    world.gap = 0.0  # the squeezing fingers closed: the object fell out
    world.execute(sup.update(world.observe()))
    assert sup.result.status == Stage.ABORTED and "not held" in sup.result.reason


def test_cancel_stops_at_once_and_ends_cancelled():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run_to(world, sup, Stage.SERVO)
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
    run_to(world, sup, Stage.SERVO)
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


def test_servo_gives_up_after_its_step_limit():
    world = CameraWorld()
    cfg = SupervisorConfig(servo_max_steps=3, servo_position_tolerance=1e-9, servo_accept_error=0.0)
    sup = GraspSupervisor(cfg, FastOrient())
    run(world, sup)
    assert sup.result.status == Stage.ABORTED and "after 3 steps" in sup.result.reason
    assert sup.result.servo_iterations == 3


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


def test_malformed_frame_is_ignored():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run_to(world, sup, Stage.SERVO)
    obs = world.observe()
    obs.rgb = obs.rgb[:, :, :2].copy()  # two channels
    cmd = sup.update(obs)
    assert cmd.kind == CommandKind.HOLD and not cmd.moves


def test_time_going_backwards_is_an_error():
    world = CameraWorld()
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    sup.start(1.0)
    with pytest.raises(ValueError):
        sup.update(Observation(t=0.5))
    with pytest.raises(RuntimeError):
        GraspSupervisor(SupervisorConfig(), FastOrient()).update(Observation(t=0.0))
