"""Full lock-step grasps in the PyBullet simulator: SimWorld + FastOrient + ViSP servo + supervisor."""
import json
import math

import pytest

from fastorient.eval.categories import orientation_category
from fastorient.eval.trial import RESULT_KEYS, make_world, run_trial


@pytest.fixture(scope="module")
def world():
    w = make_world()
    yield w
    w.close()


@pytest.mark.parametrize("obj, background, approach, yaw_deg, seed", [
    ("banana", "beige", "top", 35.0, 7),
    ("red_bottle", "desk", "angulated", -60.0, 11),
])
def test_grasp_lifts_the_object_with_a_small_orientation_error(world, tmp_path, obj, background, approach,
                                                               yaw_deg, seed):
    r = run_trial(obj, background, approach, yaw=math.radians(yaw_deg), seed=seed, world=world, out_dir=tmp_path)
    assert r.status == "SUCCEEDED", r.reason
    assert r.grasp_success
    assert r.orientation_error_deg is not None and r.orientation_error_deg < 10.0
    assert r.lift_height_m > 0.08
    assert r.n_found == 15 and r.servo_converged
    assert list(r.stage_times) == ["ORIENT", "SERVO", "GRASP", "LIFT", "VERIFY"]
    saved = json.loads((tmp_path / "result.json").read_text())
    assert tuple(saved) == RESULT_KEYS
    assert saved["grasp_success"] is True and saved["object"] == obj
    for name in ("outside_before", "outside_after", "wrist_1_orient", "wrist_3_servoed", "wrist_5_lift"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000


def test_bad_names_list_the_valid_ones(world):
    with pytest.raises(ValueError, match="valid objects: banana"):
        run_trial("bananna", "beige", "top", world=world)


def test_categories_follow_the_paper():
    assert orientation_category(3.0, True, False) == "complete"
    assert orientation_category(12.0, True, False) == "affected"
    assert orientation_category(25.0, True, False) == "incorrect"
    assert orientation_category(None, False, False) == "none"
    assert orientation_category(None, True, True) == "round"
