"""The hand-held camera's scene: true masks, cast shadows, gray parts (fastorient.sim.hand_scene),
and one repetition of the main evaluation scored from them (fastorient.eval.main_eval)."""
import math

import numpy as np
import pytest

from fastorient.eval.main_eval import MainChunk, build_chunk_scene, make_detectors, run_repetition
from fastorient.sim.hand_scene import HandWorld, is_gray
from fastorient.sim.objects import OBJECTS
from fastorient.sim.scene import OBJECT_XY, TABLE
from fastorient.sim.setups import look_rotation


@pytest.fixture(scope="module")
def world():
    w = HandWorld()
    yield w
    w.close()


def top_view(world, height=0.25):
    c = world.object_centre()
    return c + np.array([0.0, 0.0, height]), look_rotation((0.0, 0.0, -1.0))


def test_the_scene_has_no_robot_and_the_true_mask_is_the_object(world):
    world.build("white", "banana", OBJECT_XY, 0.3, 1)
    assert world.robot is None
    pos, rot = top_view(world)
    frame = world.render(pos, rot, (0.0, 0.0, 1.0))
    mask = world.object_mask(frame)
    assert 2000 < mask.sum() < 60000
    ys, xs = np.nonzero(mask)
    assert abs(xs.mean() - 320) < 40 and abs(ys.mean() - 240) < 40
    assert frame.depth[mask].mean() == pytest.approx(0.25 - 0.01, abs=0.02)


def test_a_sphere_is_drawn_at_its_own_size_whatever_was_drawn_before(world):
    """The renderer keeps the first shape made from a mesh file: the orange (3.7 cm) and the apple
    (3.8 cm) must not share one, or the second comes out at the first one's size."""
    def area(name):
        world.build("white", name, OBJECT_XY, 0.0, 1)
        pos, rot = top_view(world)
        return int(world.object_mask(world.render(pos, rot, (0.0, 0.0, 1.0))).sum())

    apple, orange, apple_again = area("apple"), area("orange"), area("apple")
    assert apple == apple_again
    # areas go with the radius squared: (3.7 / 3.8)^2 = 0.948
    assert orange / apple == pytest.approx((0.037 / 0.038) ** 2, abs=0.015)


def test_the_cast_shadow_falls_away_from_the_light(world):
    world.build("white", "orange", OBJECT_XY, 0.0, 1)
    pos, rot = top_view(world)
    light = np.array([math.cos(math.radians(40)), 0.0, math.sin(math.radians(40))])  # from +x
    frame = world.render(pos, rot, light)
    shadow = world.cast_shadow(frame, light)
    obj = world.object_mask(frame)
    assert shadow.sum() > 500 and not (shadow & obj).any()
    # +x (away from the operator) is image up: the shadow lies below the object in the image
    assert np.nonzero(shadow)[0].mean() > np.nonzero(obj)[0].mean() + 5
    assert not world.cast_shadow(frame, (0.0, 0.0, 1.0))[:100].any()


def test_gray_parts_are_the_steel_ones(world):
    spec = OBJECTS["red_tool"]
    assert [is_gray(p.rgba) for p in spec.parts] == [False, True, True, True]
    world.build("beige", "red_tool", OBJECT_XY, 0.0, 1)
    pos, rot = top_view(world)
    frame = world.render(pos, rot, (0.0, 0.0, 1.0))
    obj = world.object_mask(frame)
    gray = world.gray_parts(frame)
    assert gray.any() and (gray <= obj).all()
    red = frame.rgb[obj & ~gray].astype(int)
    steel = frame.rgb[gray].astype(int)
    assert (red[:, 0] - red[:, 1]).mean() > 80          # the handle is red
    assert np.abs(steel[:, 0] - steel[:, 2]).mean() < 25   # the shaft is gray


def test_world_runs_a_grasp_scene_after_a_hand_scene(world):
    world.build("dark", "banana", OBJECT_XY, 0.0, 1)
    spec = world.reset("banana", "dark", "top", seed=3)
    assert world.robot is not None and spec.object == "banana"
    assert world.camera_rgb().shape == (480, 640, 3)


def test_one_repetition_is_scored_in_both_modes_and_is_reproducible(world):
    chunk = MainChunk("beige_top", "banana", (0,))
    det = make_detectors()
    build_chunk_scene(world, chunk)
    recs, frames = run_repetition(world, chunk, 0, det, keep_frames=True)
    assert [r["mode"] for r in recs] == ["paper", "improved"]
    assert len(frames.rgb) == 15
    # frames differ: the hand moves on the way in
    assert np.abs(frames.rgb[0].astype(int) - frames.rgb[14]).mean() > 5
    imp = recs[1]
    assert imp["detection"] == "complete" and imp["orientation"] == "aligned" and imp["iou"] > 0.8
    assert imp["trial_id"] == "main/beige_top/banana/r00/improved"
    build_chunk_scene(world, MainChunk("dark_top_lateral", "can", (0,)))   # something else between
    build_chunk_scene(world, chunk)
    again, _ = run_repetition(world, chunk, 0, det)
    strip = [{k: v for k, v in r.items() if k not in ("wall_time_s", "cpu_time_s")} for r in recs]
    assert strip == [{k: v for k, v in r.items() if k not in ("wall_time_s", "cpu_time_s")} for r in again]
    other, _ = run_repetition(world, chunk, 1, det)
    assert other[1]["truth_deg"] != imp["truth_deg"]      # placed again: another angle
    assert TABLE.top_z < world.object_centre()[2] < TABLE.top_z + 0.05
