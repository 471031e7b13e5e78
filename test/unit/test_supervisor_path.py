"""The grasp supervisor's normal path, stepped against a small camera model (supervisor_world):
the stages in order and the motions each makes, for objects off-centre, round, cut by the
border, seen from a tilted camera or replaced mid-servo by another region.
"""
import math

import numpy as np
import pytest

from fastorient import FastOrient
from fastorient.control import grasp_geometry
from fastorient.control.supervisor import MOTION_KINDS, CommandKind, GraspSupervisor, Stage, SupervisorConfig

from supervisor_world import F, H, INTR, W, CameraWorld, kinds, run, run_to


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


def test_servo_aims_anew_when_another_region_takes_over():
    # Mid-servo the target's image area drops to a quarter (another, smaller part of the object
    # is now the region nearest the centre): the goal area is set anew, the grasp goes on.
    world = CameraWorld(angle_deg=30.0)
    sup = GraspSupervisor(SupervisorConfig(), FastOrient())
    run_to(world, sup, Stage.SERVO)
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
