"""SurfaceMap: Pupil's surface coordinates onto the table through the four corners; bad corners."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient.gaze.surface import SurfaceMap, apply_homography, corners_from, homography

TABLE = [[0.45, -0.35, 0.74], [1.10, -0.35, 0.74], [1.10, 0.35, 0.74], [0.45, 0.35, 0.74]]


def test_corners_and_centre_of_a_rectangle():
    s = SurfaceMap(TABLE)
    for (x, y), corner in zip([(0, 0), (1, 0), (1, 1), (0, 1)], TABLE):
        assert s.to_world(x, y) == pytest.approx(corner, abs=1e-9)
    assert s.to_world(0.5, 0.5) == pytest.approx([0.775, 0.0, 0.74])
    assert s.to_world(0.25, 0.75) == pytest.approx([0.45 + 0.65 * 0.25, -0.35 + 0.7 * 0.75, 0.74])
    assert s.area == pytest.approx(0.65 * 0.7)


def test_a_trapezoid_is_projective_not_bilinear():
    """The centre of surface coordinates is where the diagonals cross (a homography's property)."""
    quad = [[0, 0, 0], [1, 0, 0], [0.7, 1, 0], [0.3, 1, 0]]
    s = SurfaceMap(quad)
    assert s.to_world(0.5, 0.5) == pytest.approx([0.5, 1 / 1.4 * 1.0, 0.0], abs=1e-9)  # diagonals meet at y=1/1.4
    # a straight line in surface coordinates stays straight
    pts = np.array([s.to_world(0.1 + 0.2 * k, 0.3 + 0.1 * k) for k in range(5)])
    assert np.linalg.matrix_rank(pts[1:] - pts[0], tol=1e-9) == 1


def test_a_tilted_surface_keeps_its_plane():
    rot = np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])
    corners = np.array(TABLE) @ rot.T
    s = SurfaceMap(corners)
    p = s.to_world(0.3, 0.6)
    assert abs(np.dot(p - corners[0], s.normal)) < 1e-9
    assert s.normal @ (rot @ [0, 0, 1]) == pytest.approx(1.0)


@settings(max_examples=200, deadline=None)
@given(st.floats(-0.5, 1.5), st.floats(-0.5, 1.5),
       st.lists(st.floats(-0.05, 0.05), min_size=8, max_size=8))
def test_to_surface_inverts_to_world(x, y, jitter):
    corners = np.array(TABLE)
    corners[:, :2] += np.array(jitter).reshape(4, 2)
    s = SurfaceMap(corners)
    assert s.to_surface(s.to_world(x, y)) == pytest.approx((x, y), abs=1e-7)


@pytest.mark.parametrize("corners, message", [
    ([TABLE[0], TABLE[3], TABLE[2], TABLE[1]], "counter-clockwise"),          # clockwise: wrong order
    ([TABLE[0], TABLE[2], TABLE[1], TABLE[3]], "convex"),                     # crossing
    ([TABLE[0], TABLE[1], [1.10, 0.35, 0.80], TABLE[3]], "not planar"),
    ([[0, 0, 0], [0.01, 0, 0], [0.01, 0.01, 0], [0, 0.01, 0]], "area"),
    (TABLE[:3], "12 numbers"),
    ([[0, 0, 0], [1, 0, 0], [1, 1, float("nan")], [0, 1, 0]], "finite"),
    ("table", "4 points"),
])
def test_bad_corners_are_refused(corners, message):
    with pytest.raises(ValueError, match=message):
        SurfaceMap(corners)


def test_flat_list_of_twelve_numbers():
    assert corners_from(sum(TABLE, [])).shape == (4, 3)


def test_homography_of_four_points():
    src = [[0, 0], [1, 0], [1, 1], [0, 1]]
    dst = [[10, 10], [30, 12], [28, 40], [8, 35]]
    h = homography(src, dst)
    assert apply_homography(h, src) == pytest.approx(np.array(dst, float))
    with pytest.raises(ValueError, match="line"):
        homography(src, [[0, 0], [1, 1], [2, 2], [0, 1]])
