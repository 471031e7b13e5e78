"""The simulated scene: names, seeds, backgrounds, the wrist camera's projection, ground truth."""
import math

import numpy as np
import pytest

from fastorient.sim.approaches import APPROACH_NAMES
from fastorient.sim.backgrounds import BACKGROUND_NAMES
from fastorient.sim.objects import OBJECT_NAMES, OBJECTS, PAPER_SIM_OBJECTS
from fastorient.sim.world import SimWorld
from fastorient.vision.axial import wrap_axial


@pytest.fixture(scope="module")
def world():
    w = SimWorld()
    yield w
    w.close()


def axial_diff(a, b):
    return abs(wrap_axial(a - b))


def test_names():
    assert BACKGROUND_NAMES == ("beige", "white", "dark", "desk", "open_lab")
    assert APPROACH_NAMES == ("top", "lateral", "angulated", "variable")
    assert OBJECT_NAMES[:5] == PAPER_SIM_OBJECTS
    assert len(OBJECT_NAMES) >= 15
    assert any(OBJECTS[n].round for n in OBJECT_NAMES) and any(OBJECTS[n].grayscale for n in OBJECT_NAMES)
    assert all(OBJECTS[n].mass > 0 and OBJECTS[n].friction > 0 for n in OBJECT_NAMES)


@pytest.mark.parametrize("kwargs,word", [
    ({"object": "bananna"}, "banana"), ({"background": "kitchen"}, "open_lab"),
    ({"approach": "side"}, "angulated"), ({"seed": -1}, "seed"),
])
def test_bad_names_raise_with_valid_list(world, kwargs, word):
    with pytest.raises(ValueError, match=word):
        world.reset(**kwargs)


def test_same_seed_same_scene_and_yaw_given(world):
    a = world.reset("red_bottle", "open_lab", "variable", seed=7)
    pos_a = world.ground_truth(with_mask=False).object_position
    cam_a = world.camera_pose().position
    b = world.reset("red_bottle", "open_lab", "variable", seed=7)
    assert a == b
    np.testing.assert_allclose(world.ground_truth(with_mask=False).object_position, pos_a, atol=1e-6)
    np.testing.assert_allclose(world.camera_pose().position, cam_a, atol=1e-6)
    c = world.reset("red_bottle", "open_lab", "variable", seed=8)
    assert c.object_xy != a.object_xy
    assert world.reset("banana", "beige", "top", yaw=0.5).yaw == 0.5


def test_intrinsics_from_projection(world):
    k, w, h = world.camera_intrinsics()
    assert (w, h) == (640, 480)
    focal = 400 / math.tan(math.radians(37.5))  # 75 deg diagonal over 800 px
    assert k[0, 0] == pytest.approx(focal, rel=1e-4) and k[1, 1] == pytest.approx(focal, rel=1e-4)
    assert (k[0, 2], k[1, 2]) == pytest.approx((319.5, 239.5))


@pytest.mark.parametrize("approach", ["top", "angulated", "lateral"])
def test_object_appears_where_projection_says(world, approach):
    world.reset("orange", "beige", approach, seed=2)
    gt = world.ground_truth()
    mask = world.object_mask()
    assert gt.visible and gt.area_px > 2000
    ys, xs = np.nonzero(mask)
    # A sphere's image centroid sits within a pixel or two of its centre's projection.
    assert abs(xs.mean() - gt.centroid_px[0]) < 3 and abs(ys.mean() - gt.centroid_px[1]) < 3
    # Distance 0.35 m from the aim point at the start of the approach.
    if approach != "lateral":
        assert gt.distance == pytest.approx(0.35, abs=0.01)


@pytest.mark.parametrize("obj,background,approach,yaw", [
    ("banana", "beige", "top", 0.4), ("red_bottle", "white", "top", -1.1),
    ("red_tool", "dark", "angulated", 1.3), ("pen", "open_lab", "variable", -0.3),
    ("phone", "desk", "top", 0.9),
])
def test_model_angle_matches_mask_angle(world, obj, background, approach, yaw):
    world.reset(obj, background, approach, yaw=yaw, seed=1)
    world.move_along_approach(0.5)
    gt = world.ground_truth()
    assert gt.visible and gt.mask_angle is not None
    assert axial_diff(gt.object_angle, gt.mask_angle) < math.radians(3)
    assert axial_diff(gt.gripper_angle, gt.object_angle + math.pi / 2) < 1e-9


def test_backgrounds_look_like_their_names(world):
    means = {}
    for name in BACKGROUND_NAMES:
        world.reset("banana", name, "top", yaw=0.0, seed=0)
        rgb = world.camera_rgb().astype(float)
        table = rgb[world.camera_segmentation() == world._tables[name]]
        means[name] = table.mean(axis=0)
        if name == "desk":
            dark = (rgb.max(axis=2) < 40).mean()
            assert dark > 0.03, "the desk's black items are in view"
        if name == "open_lab":
            assert len(np.unique(world.camera_segmentation())) >= 4, "clutter in view"
    r, g, b = means["beige"]
    assert r > g > b and r > 170
    assert means["white"].min() > 215
    assert means["dark"].max() < 70


def test_wrist_rotation_turns_the_image(world):
    world.reset("red_bottle", "beige", "top", yaw=0.3, seed=0)
    before = world.ground_truth()
    world.set_wrist_angle(world.wrist_angle() + math.radians(30))
    after = world.ground_truth()
    # Turning wrist_3 by +30 deg turns the scene by +30 deg on screen (image_sign +1).
    assert axial_diff(after.object_angle, before.object_angle + math.radians(30)) < math.radians(1)
    world.set_wrist_angle(world.wrist_angle() - before.gripper_angle - math.radians(30))
    assert abs(wrap_axial(world.ground_truth().gripper_angle)) < math.radians(1)


def test_scripted_approach(world):
    world.reset("banana", "beige", "top", seed=0)
    assert world.move_along_approach(1.0)
    assert world.ground_truth().distance == pytest.approx(0.20, abs=0.01)


def test_a_jammed_wrist_turn_gives_up_once_it_stalls(world):
    """From the lateral approach's end, turning the wrist 90 deg jams a finger on the table:
    without stall_time the turn waits out its timeout; with it, it gives up soon after it stops."""
    def turn(**kw):
        world.reset("banana", "beige", "lateral", seed=0)
        world.move_along_approach(1.0)
        t0 = world.sim_time
        ok = world.set_wrist_angle(world.wrist_angle() + math.radians(90), timeout=3.0, **kw)
        return ok, world.sim_time - t0

    ok, waited = turn()
    ok_stall, stalled = turn(stall_time=0.25)
    assert not ok and not ok_stall
    assert waited == pytest.approx(3.0, abs=0.01)
    assert stalled < 1.5


def test_object_pose_and_hide_object(world):
    world.reset("banana", "beige", "top", yaw=0.4, seed=0)
    pos, quat = world.object_pose()
    gt = world.ground_truth()
    assert pos.shape == (3,) and len(quat) == 4
    np.testing.assert_allclose(pos, gt.object_position, atol=1e-12)
    np.testing.assert_allclose(quat, gt.object_quaternion, atol=1e-12)
    assert gt.area_px > 0
    world.hide_object()
    world.step(60)
    hidden, _ = world.object_pose()
    assert hidden[2] < -10  # far below the floor and still there (mass 0: it does not fall)
    np.testing.assert_allclose(hidden, world.object_pose()[0])
    assert not world.object_mask().any() and not world.is_held()
    hidden_gt = world.ground_truth()
    assert not hidden_gt.visible and hidden_gt.area_px == 0
    world.reset("banana", "beige", "top", yaw=0.4, seed=0)  # brings it back where it was
    np.testing.assert_allclose(world.object_pose()[0], pos, atol=1e-6)
    assert world.object_mask().any()


def test_standing_clutter_keeps_out_of_the_approach_lane():
    # The open lab's boxes and cans never stand where the palm and open fingers pass on the way
    # from the robot's side to the object (flat papers may: the fingers pass over them).
    import pybullet as p
    from pybullet_utils.bullet_client import BulletClient

    from fastorient.sim.backgrounds import _CORRIDOR_HALF_WIDTH, Table, build_background
    bullet = BulletClient(connection_mode=p.DIRECT)
    try:
        table = Table()
        for seed in range(40):
            obj = (0.8 + 0.02 * (seed % 5), -0.05 + 0.01 * (seed % 7))
            ids = build_background(bullet, "open_lab", obj, seed, table)
            for body in ids:
                lo, hi = bullet.getAABB(body)
                standing = hi[2] - table.top_z > 0.01 and hi[2] < table.top_z + 0.3
                in_lane = lo[0] < obj[0] + 0.05 - 1e-3 and hi[1] > obj[1] - _CORRIDOR_HALF_WIDTH + 1e-3 \
                    and lo[1] < obj[1] + _CORRIDOR_HALF_WIDTH - 1e-3
                assert not (standing and in_lane), (seed, body, lo, hi)
            for body in ids:
                bullet.removeBody(body)
    finally:
        bullet.disconnect()
