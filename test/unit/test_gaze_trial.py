"""Gaze teleoperation in lock-step through Pupil's network API (real sockets on loopback): the object
the simulated user looks at is the one lifted; a dwell on bare table lifts nothing."""
import numpy as np
import pytest

pytest.importorskip("pybullet")

from fastorient.eval.gaze_trial import GAZE_OBJECTS, MIN_GAP, draw_scene, run_gaze_trial  # noqa: E402


@pytest.fixture(scope="module")
def world():
    from fastorient.sim.world import SimWorld
    w = SimWorld()
    yield w
    w.close()


def test_draw_scene_is_seeded_and_keeps_objects_apart():
    for seed in range(20):
        names, extras, target = draw_scene(seed, 2 + seed % 2)
        assert (names, extras, target) == draw_scene(seed, 2 + seed % 2)
        assert len(set(names)) == len(names) == 2 + seed % 2 and set(names) <= set(GAZE_OBJECTS)
        pts = [np.array([0.78, 0.0])] + [np.array([e.x, e.y]) for e in extras]
        assert all(np.linalg.norm(a - b) >= MIN_GAP for i, a in enumerate(pts) for b in pts[i + 1:])
        assert 0 <= target < len(names)


def test_the_looked_at_object_is_grasped(world):
    r = run_gaze_trial(world, seed=3, n_objects=3, transport="zmq", timeout=40.0)
    assert r.markers and r.samples > 0 and r.accepted > 0.7 * r.samples
    assert r.success, r
    assert r.lifted == r.target and not r.wrong_object
    assert r.first_fixation_s is not None and r.fixation_to_lift_s > 0


def test_a_dwell_on_bare_table_grasps_nothing(world):
    r = run_gaze_trial(world, seed=4, n_objects=2, transport="direct", timeout=12.0, table_spot=(0.95, -0.13))
    assert r.grasps == 0 and r.lifted is None and not r.success
    assert "hovering" in r.reason and "no object" in r.reason, r.reason
