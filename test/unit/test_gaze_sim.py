"""The gaze user's scene: AprilTag markers a head camera detects, the surface fitted from them, more
objects on the table, and the simulated user's surface gaze landing where it looks."""
import numpy as np
import pytest

pytest.importorskip("pybullet")

from fastorient.gaze.fixation import FixationDetector  # noqa: E402
from fastorient.gaze.marker_surface import MarkerSurface  # noqa: E402
from fastorient.gaze.surface import SurfaceMap  # noqa: E402
from fastorient.sim.gaze_scene import (ExtraObject, GazeLayout, build_gaze_scene, marker_cells,  # noqa: E402
                                       parse_extra_objects)
from fastorient.sim.gaze_user import SimGazeUser  # noqa: E402

EXTRAS = [ExtraObject("red_bottle", 0.66, 0.18, -0.5), ExtraObject("phone", 0.92, -0.17, 1.0)]


@pytest.fixture(scope="module")
def world():
    from fastorient.sim.world import SimWorld
    w = SimWorld()
    yield w
    w.close()


@pytest.fixture(scope="module")
def scene(world):
    world.reset("banana", "beige", "top", yaw=0.3, seed=2)
    return build_gaze_scene(world, EXTRAS)


def test_marker_cells_are_tag36h11_with_a_black_border():
    cells = marker_cells(0)
    assert cells.shape == (8, 8)
    assert cells[0].all() and cells[-1].all() and cells[:, 0].all() and cells[:, -1].all()
    assert not np.array_equal(marker_cells(0), marker_cells(1))


def test_the_head_camera_sees_the_markers_and_the_fit_maps_the_table(scene):
    layout = scene.layout
    fit = MarkerSurface(layout.marker_corners()).fit(scene.head.render())
    assert fit is not None and len(fit.markers) >= 3, fit
    surface = SurfaceMap(layout.surface_corners())
    errors = []
    for x in np.linspace(0.45, 1.1, 5):
        for y in np.linspace(-0.35, 0.35, 5):
            p = np.array([x, y, 0.74])
            s = fit.to_surface(scene.head.pixels(scene.head.to_eye([p])))[0]
            errors.append(np.linalg.norm(surface.to_world(*s) - p))
    assert max(errors) < 0.008, f"surface map error up to {max(errors) * 1000:.1f} mm"


def test_extra_objects_rest_on_the_table_where_asked(scene):
    assert [o.name for o in scene.objects] == ["banana", "red_bottle", "phone"]
    for obj, extra in zip(scene.objects[1:], EXTRAS):
        p = scene.position(obj)
        assert np.hypot(p[0] - extra.x, p[1] - extra.y) < 0.02
        assert 0.74 < p[2] < 0.80 and abs(scene.lift(obj)) < 0.005


def test_parse_extra_objects():
    assert parse_extra_objects("pen 0.7 0.2 0.5; box 0.85 -0.2") == [
        ExtraObject("pen", 0.7, 0.2, 0.5), ExtraObject("box", 0.85, -0.2, 0.0)]
    assert parse_extra_objects("") == []
    for bad, message in (("pen 0.7", "name x y"), ("teapot 0.7 0.2", "teapot"), ("pen a b", "numbers"),
                         ("pen 3.0 0.0", "not on the table")):
        with pytest.raises(ValueError, match=message):
            parse_extra_objects(bad)


def _gaze(user, surface, t0, seconds):
    det = FixationDetector()
    fixations, points, off = {}, [], 0
    for k in range(int(seconds * 30) + 1):
        for _, batch in user.frames_until(t0 + k / 30):
            for s in batch:
                if not s.on_surf:
                    off += 1
                    continue
                if s.confidence < 0.6:
                    continue
                p = surface.to_world(s.x, s.y)
                points.append(p)
                for f in det.add(s.timestamp, p):
                    fixations[f.start] = f
    return fixations, np.array(points), off


def test_the_simulated_user_looks_where_it_means_to(scene):
    user = SimGazeUser(scene, seed=5)
    assert user.calibrate() is not None
    surface = SurfaceMap(scene.layout.surface_corners())
    user.look_at_table(0.95, -0.05)
    fixations, points, _ = _gaze(user, surface, 0.0, 3.0)
    assert len(fixations) >= 3
    centre = np.mean([f.centroid for f in fixations.values()], axis=0)
    assert np.hypot(centre[0] - 0.95, centre[1] + 0.05) < 0.03    # the calibration offset, no parallax
    user.look_at_object(2)                                          # the phone: flat, little parallax
    fixations, points, _ = _gaze(user, surface, 3.0, 3.0)
    late = [f for f in fixations.values() if f.start > 3.3]
    phone = scene.position(scene.objects[2])
    assert late and all(np.hypot(*(f.centroid[:2] - phone[:2])) < 0.06 for f in late)
    user.look_away()
    _, points, off = _gaze(user, surface, 6.0, 1.0)
    assert off > 60 and len(points) < 10                            # off the surface after the saccade


def test_the_layout_keeps_markers_away_from_the_objects():
    layout = GazeLayout()
    for mid, corners in layout.marker_corners().items():
        w, h = layout.surface_size()
        pts = corners * [w, h] + layout.surface_corners()[0][:2]
        # objects go to x 0.58-0.98, |y| <= 0.2: every marker corner is 15 cm or more from there
        dx = np.maximum(0, np.maximum(0.58 - pts[:, 0], pts[:, 0] - 0.98))
        dy = np.maximum(0, np.abs(pts[:, 1]) - 0.2)
        assert np.min(np.hypot(dx, dy)) >= 0.13, mid


def test_the_runner_calls_after_reset_on_every_reset():
    from fastorient.sim.runner import SimRunner
    runner = SimRunner(renderer="tiny")
    seen = []
    runner.after_reset = lambda spec: seen.append((spec.object, len(build_gaze_scene(
        runner.world, [ExtraObject("box", 0.7, 0.15)], markers=False).objects)))
    try:
        runner.reset_scene("phone", "white", "top", seed=1)
        runner.reset_scene("banana", "beige", "top", seed=2)
    finally:
        runner.world.close()
    assert seen == [("phone", 2), ("banana", 2)]
