"""FastOrient on the simulator's wrist images agrees with the simulator's ground truth."""
import math

import pytest

from fastorient.sim.world import SimWorld
from fastorient.vision.axial import wrap_axial

vision = pytest.importorskip("fastorient.vision.detector")


@pytest.fixture(scope="module")
def world():
    w = SimWorld()
    yield w
    w.close()


@pytest.mark.parametrize("obj,background,approach,yaw", [
    ("banana", "beige", "top", 0.5), ("red_bottle", "white", "top", -1.0),
    ("red_tool", "beige", "angulated", 0.3), ("banana", "dark", "top", 1.2),
    ("red_bottle", "open_lab", "top", 0.2), ("banana", "desk", "top", -0.7),
])
def test_detected_angle_matches_ground_truth(world, obj, background, approach, yaw):
    from fastorient import FastOrient
    world.reset(obj, background, approach, yaw=yaw, seed=3)
    det = FastOrient().detect(world.camera_rgb())
    gt = world.ground_truth()
    assert det.found
    assert abs(wrap_axial(det.object_angle - gt.object_angle)) < math.radians(5)
    # What FastOrient took for the target is the object (its grey parts may be missing).
    assert (det.mask & world.object_mask()).sum() > 0.8 * det.mask.sum()
