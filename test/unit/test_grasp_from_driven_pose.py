"""Grasps that start where a user drove the camera, lock-step: the poses that failed the grasp
rostests on CI (grasp_robot_interface.test's and grasp_ur_launch.test's scenes and twists, with
the drive lengths that a loaded machine gave).

- The phone on the desk, 11.5 cm from the start: turned to the vertical it reached below the
  image and was lost in SERVO, unless ORIENT centres it before the wrist turns.
- The toothbrush seen angulated, 9.9 cm off: its white head came and went at the top border and
  the servo chased it for 60 steps, unless SERVO aims farther back once the target reaches the
  border band.
"""
import numpy as np
import pytest

from fastorient import FastOrient, Params
from fastorient.control.supervisor import Command, CommandKind, GraspSupervisor, Stage
from fastorient.eval.lockstep import LockstepRobot
from fastorient.eval.trial import default_config, make_world, warm_up_renderer


@pytest.fixture(scope="module")
def world():
    w = make_world()
    yield w
    w.close()


def grasp_after_drive(world, scene, twist, ticks, params=None, **config):
    """Drive the camera with a camera-frame twist for ``ticks`` control ticks, then grasp with
    FastOrient(``params``); the supervisor's result, its commands' kinds, and the servo's
    retargets."""
    world.reset(*scene[:3], yaw=scene[3], seed=scene[4])
    warm_up_renderer(world)
    cfg = default_config(world)
    for k, v in config.items():
        setattr(cfg, k, v)
    sup = GraspSupervisor(cfg, FastOrient(params))
    robot = LockstepRobot(world)
    drive = Command(CommandKind.TWIST, Stage.ORIENT, twist=np.array(list(twist) + [0.0, 0.0, 0.0]))
    for _ in range(ticks):
        robot.execute(drive)
    for _ in range(30):
        robot.execute(Command(CommandKind.HOLD, Stage.ORIENT))
    sup.start(world.sim_time)
    kinds = []
    while not sup.done and len(kinds) < 20000:
        cmd = sup.update(robot.observe(sup.stage, sup.wants_frame))
        kinds.append(cmd.kind)
        robot.execute(cmd)
    truth = world.ground_truth(with_mask=False)
    return sup.result, kinds, truth


def test_the_phone_is_centred_before_the_turn_and_grasped(world):
    scene, twist = ("phone", "desk", "top", 2.2, 31), (0.025, -0.02, 0.04)
    res, kinds, truth = grasp_after_drive(world, scene, twist, 135)
    assert res.success and truth.held and truth.lift_height > 0.08, res.reason
    motions = [k for k in kinds if k in (CommandKind.CENTRE, CommandKind.ROTATE_WRIST)]
    assert motions[:2] == [CommandKind.CENTRE, CommandKind.ROTATE_WRIST]
    # without the centring, the same start loses the phone in SERVO (with the colour cues alone:
    # the learned cue also finds the phone where it then lies, at the image border)
    res, kinds, _ = grasp_after_drive(world, scene, twist, 135, Params(learned_cue=False),
                                      centre_before_turn=False)
    assert not res.success and "target lost" in res.reason and CommandKind.CENTRE not in kinds


def test_the_toothbrush_at_the_border_is_servoed_from_farther_back(world):
    scene, twist = ("toothbrush", "white", "angulated", -0.7, 44), (-0.03, 0.0, 0.03)
    res, _, truth = grasp_after_drive(world, scene, twist, 140)
    assert res.success and truth.held and truth.lift_height > 0.08, res.reason
    assert res.servo_retargets >= 1
    # with no border band the servo chases the head for its 60 steps
    res, _, _ = grasp_after_drive(world, scene, twist, 140, servo_border=0.0)
    assert not res.success and "not converged" in res.reason
