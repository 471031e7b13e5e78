"""The ViSP moment servo (fastorient.control._visp_servo and its Python face) in closed loop.

A planar elliptical target lies in the plane z = 0 of its own frame; a pinhole camera (ViSP's
frame: x right, y down, z forward) sees it at pose cMo. Each step renders the target's outline
into a 640x480 mask (OpenCV, sub-pixel vertices), asks the servo for a camera twist and moves the
camera by the exponential of that twist over one frame period. The assertions are on the true
geometry of the simulated camera (where the target ends up in the image, the true depth, the
angle measured with OpenCV), not on the servo's own features.
"""
import math

import cv2
import numpy as np
import pytest
from scipy.linalg import expm

from hypothesis import given, settings
from hypothesis import strategies as st

from fastorient.control import _visp_servo
from fastorient.control.servo import (ServoCommand, VispMomentServo, cap_twist, desired_area_for_depth,
                                      desired_area_for_size)
from fastorient.vision.axial import wrap_axial

WIDTH, HEIGHT = 640, 480
FX = FY = 600.0
CX, CY = 319.5, 239.5
K = np.array([[FX, 0.0, CX], [0.0, FY, CY], [0.0, 0.0, 1.0]])
GRASP_DEPTH = 0.20
DT = 0.1  # a 10 Hz camera
SUBPIXEL = 4  # cv2.fillPoly fractional bits


def outline(semi_major, semi_minor, n=180):
    """3-D outline of the target in its frame (an ellipse in z = 0, long axis along x)."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.stack([semi_major * np.cos(t), semi_minor * np.sin(t), np.zeros_like(t), np.ones_like(t)])


def pose(tx=0.0, ty=0.0, tz=GRASP_DEPTH, angle=0.0, rx=0.0):
    """cMo: the target's frame seen from the camera.

    ``angle`` turns the target's long axis in the image plane, counter-clockwise as seen on
    screen (FastOrient's convention); with the image y axis down that is a negative turn about
    the optical axis. ``rx`` tilts the camera about its x axis.
    """
    rz = -angle
    cz, sz, cx_, sx = math.cos(rz), math.sin(rz), math.cos(rx), math.sin(rx)
    r_z = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    r_x = np.array([[1.0, 0.0, 0.0], [0.0, cx_, -sx], [0.0, sx, cx_]])
    c_m_o = np.eye(4)
    c_m_o[:3, :3] = r_x @ r_z
    c_m_o[:3, 3] = (tx, ty, tz)
    return c_m_o


def render(c_m_o, points):
    """The target's mask (uint8, 255 inside) as the camera at c_m_o sees it."""
    p_c = (c_m_o @ points)[:3]
    assert np.all(p_c[2] > 0.01), "target behind the camera"
    u = FX * p_c[0] / p_c[2] + CX
    v = FY * p_c[1] / p_c[2] + CY
    poly = np.round(np.stack([u, v], axis=1) * (1 << SUBPIXEL)).astype(np.int32)
    mask = np.zeros((HEIGHT, WIDTH), np.uint8)
    cv2.fillPoly(mask, [poly], 255, lineType=cv2.LINE_8, shift=SUBPIXEL)
    return mask


def image_angle(mask):
    """The target's long-axis angle in FastOrient's convention (counter-clockwise on screen)."""
    m = cv2.moments(mask, binaryImage=True)
    return -0.5 * math.atan2(2.0 * m["mu11"], m["mu20"] - m["mu02"])


def centroid(mask):
    m = cv2.moments(mask, binaryImage=True)
    return m["m10"] / m["m00"], m["m01"] / m["m00"]


def axial_diff(a, b):
    return (a - b + math.pi / 2) % math.pi - math.pi / 2


def move(c_m_o, twist, dt=DT):
    """Apply the camera twist (camera frame) for dt: cMo <- (c_old M c_new)^-1 cMo."""
    v, w = twist[:3], twist[3:]
    hat = np.zeros((4, 4))
    hat[:3, :3] = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
    hat[:3, 3] = v
    return np.linalg.inv(expm(hat * dt)) @ c_m_o


TARGET = outline(0.045, 0.015)  # a banana-sized blob: 9 cm x 3 cm
DESIRED_AREA = float((render(pose(), TARGET) > 0).sum())  # its area at grasp distance, face-on


def make_servo(**kwargs):
    kwargs.setdefault("gain", 1.0)
    kwargs.setdefault("max_linear", 0.2)
    kwargs.setdefault("max_angular", 1.0)
    kwargs.setdefault("position_tolerance", 0.0005)
    return VispMomentServo.from_k(K, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH, **kwargs)


def run(servo, c_m_o, max_steps=150, points=TARGET):
    """Close the loop until the servo reports convergence; returns (cMo, commands)."""
    commands = []
    for _ in range(max_steps):
        command = servo.step(render(c_m_o, points))
        commands.append(command)
        if command.converged:
            break
        c_m_o = move(c_m_o, command.twist)
    return c_m_o, commands


def assert_at_grasp_pose(c_m_o, points=TARGET):
    mask = render(c_m_o, points)
    u, v = centroid(mask)
    assert abs(u - CX) < 1.5 and abs(v - CY) < 1.5, (u, v)
    assert abs((mask > 0).sum() / DESIRED_AREA - 1.0) < 0.02
    return mask


@pytest.mark.parametrize("offset", [(0.06, 0.0), (-0.04, 0.05), (0.03, -0.07)])
def test_converges_from_lateral_offsets_holding_the_wrist(offset):
    c_m_o, commands = run(make_servo(), pose(*offset, angle=0.3))
    assert commands[-1].converged, f"no convergence in {len(commands)} steps"
    assert abs(c_m_o[0, 3]) < 0.002 and abs(c_m_o[1, 3]) < 0.002
    assert abs(c_m_o[2, 3] - GRASP_DEPTH) < 0.003
    mask = assert_at_grasp_pose(c_m_o)
    # Holding the wrist: no rotation at all, so the target keeps its angle in the image.
    assert all(c.twist[3] == 0.0 and c.twist[4] == 0.0 and c.twist[5] == 0.0 for c in commands)
    assert abs(axial_diff(image_angle(mask), 0.3)) < math.radians(0.5)


def test_converges_from_too_far_with_an_offset():
    start = pose(0.03, 0.02, tz=0.40)
    first = _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    initial = first.step(render(start, TARGET))
    assert initial.twist[2] > 0.0  # too far: move forward along the optical axis
    assert initial.features.an == pytest.approx(0.40, rel=0.03)  # an estimates the depth
    c_m_o, commands = run(make_servo(), start)
    assert commands[-1].converged
    assert abs(c_m_o[2, 3] - GRASP_DEPTH) < 0.003
    assert_at_grasp_pose(c_m_o)
    assert commands[-1].depth_estimate == pytest.approx(GRASP_DEPTH, abs=0.003)


def test_too_close_backs_off():
    result = _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH).step(
        render(pose(tz=0.15), TARGET))
    assert result.twist[2] < 0.0


def test_converges_with_a_tilted_camera_keeping_the_tilt():
    """The servo never rotates: a 10 degree tilt stays, the target is still centred."""
    c_m_o, commands = run(make_servo(position_tolerance=0.001), pose(0.03, 0.02, tz=0.3, rx=math.radians(10)))
    assert commands[-1].converged
    u, v = centroid(render(c_m_o, TARGET))
    assert abs(u - CX) < 2.0 and abs(v - CY) < 2.0
    assert all(c.twist[3] == 0.0 and c.twist[4] == 0.0 for c in commands)


def test_round_target_converges():
    disc = outline(0.025, 0.025)
    servo = VispMomentServo.from_k(K, WIDTH, HEIGHT, float((render(pose(), disc) > 0).sum()), GRASP_DEPTH,
                                   gain=1.0, position_tolerance=0.0005)
    command = servo.step(render(pose(0.03, 0.0, tz=0.3), disc))
    assert command.twist[0] > 0.0  # target on the right: move right
    c_m_o, commands = run(servo, pose(0.03, 0.0, tz=0.3), points=disc)
    assert commands[-1].converged
    assert abs(c_m_o[0, 3]) < 0.002 and abs(c_m_o[2, 3] - GRASP_DEPTH) < 0.003
    assert all(np.all(c.twist[3:] == 0.0) for c in commands)


def test_caps_scale_the_twist_and_keep_its_direction():
    servo = make_servo(max_linear=0.01, max_angular=0.05)
    command = servo.step(render(pose(0.08, 0.05, tz=0.45, angle=0.2), TARGET))
    assert isinstance(command, ServoCommand)
    assert np.linalg.norm(command.raw_twist[:3]) > 0.01  # the cap was active
    assert np.linalg.norm(command.twist[:3]) <= 0.01 + 1e-12
    assert np.linalg.norm(command.twist[3:]) <= 0.05 + 1e-12
    cos = command.twist @ command.raw_twist / (np.linalg.norm(command.twist) * np.linalg.norm(command.raw_twist))
    assert cos == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(cap_twist([0.1, 0, 0, 0, 0, 0.2], 1.0, 1.0), [0.1, 0, 0, 0, 0, 0.2])
    np.testing.assert_allclose(cap_twist([0.0, 0, 0, 0, 0, 0.2], 1.0, 0.1), [0.0, 0, 0, 0, 0, 0.1])


def test_convergence_needs_settle_steps_in_a_row():
    servo = make_servo(settle_steps=3)
    at_goal = render(pose(), TARGET)
    flags = [servo.step(at_goal).converged for _ in range(3)]
    assert flags == [False, False, True]
    assert not servo.step(render(pose(0.05, 0.0), TARGET)).converged  # moved away: count restarts
    servo.reset()
    assert servo.steps == 0 and not servo.converged


def test_features_and_conventions():
    servo = _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    mask = render(pose(0.02, -0.01, angle=0.5), TARGET)
    features = servo.measure(mask)
    u, v = centroid(mask)
    assert features.u == pytest.approx(u, abs=0.05) and features.v == pytest.approx(v, abs=0.05)
    assert features.area_px == (mask > 127).sum()
    assert features.alpha == pytest.approx(-image_angle(mask), abs=1e-6)  # ViSP: clockwise on screen
    assert features.an == pytest.approx(GRASP_DEPTH, rel=0.01)
    assert features.xn == pytest.approx(0.02, abs=0.001)  # xn = xg * an: the lateral offset in metres
    # bool and uint8 masks are the same object; a strided view is copied, not misread
    assert servo.measure(mask > 0).area_px == features.area_px
    wide = np.zeros((HEIGHT, 2 * WIDTH), np.uint8)
    wide[:, ::2] = mask
    assert servo.measure(wide[:, ::2]).area_px == features.area_px


def test_desired_area_helpers_match_the_projection():
    # cv2.fillPoly also fills the pixels the outline crosses: the rendered areas run 1-3 % above
    # the ideal projection, more when the target is small, hence the 2.5 % bound.
    far = float((render(pose(tz=0.35), TARGET) > 0).sum())
    assert desired_area_for_depth(far, 0.35, GRASP_DEPTH) == pytest.approx(DESIRED_AREA, rel=0.025)
    ellipse_area = math.pi * 0.045 * 0.015
    assert desired_area_for_size(ellipse_area, GRASP_DEPTH, FX, FY) == pytest.approx(DESIRED_AREA, rel=0.025)
    with pytest.raises(ValueError):
        desired_area_for_depth(far, 0.0, GRASP_DEPTH)


@pytest.mark.parametrize("bad", [
    np.zeros((HEIGHT, WIDTH), np.uint8),               # empty: no target
    np.full((HEIGHT, WIDTH), 100, np.uint8),           # everything below the threshold
    np.zeros((HEIGHT, WIDTH, 3), np.uint8),            # colour image
    np.zeros((HEIGHT // 2, WIDTH), np.uint8),          # wrong size
    np.zeros((HEIGHT, WIDTH), np.float32),             # wrong dtype
    np.zeros((HEIGHT, WIDTH), np.int64),
])
def test_bad_masks_raise_value_error(bad):
    servo = make_servo()
    with pytest.raises(ValueError):
        servo.step(bad)
    assert servo.steps == 0


def test_bad_arguments_raise_value_error():
    mask = render(pose(), TARGET)
    servo = _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    with pytest.raises(ValueError):
        servo.step(mask, depth=-1.0)
    with pytest.raises(ValueError):
        servo.set_desired(0.0, GRASP_DEPTH)
    for kwargs in ({"lambda_": 0.0}, {"lambda_": float("nan")}, {"threshold": 255},
                   {"min_area_px": 0.5}):
        with pytest.raises(ValueError):
            _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH, **kwargs)
    with pytest.raises(ValueError):
        _visp_servo.MomentServo(-FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    with pytest.raises(ValueError):
        VispMomentServo.from_k(np.zeros((3, 3)), WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    with pytest.raises(ValueError):
        VispMomentServo.from_k(K[:2], WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    with pytest.raises(ValueError):
        make_servo(max_linear=0.0)
    with pytest.raises(ValueError):
        VispMomentServo(object(), DESIRED_AREA, GRASP_DEPTH)


def test_step_result_has_the_three_position_features():
    servo = _visp_servo.MomentServo(FX, FY, CX, CY, WIDTH, HEIGHT, DESIRED_AREA, GRASP_DEPTH)
    result = servo.step(render(pose(0.02, -0.01, tz=0.3), TARGET))
    assert result.error.shape == (3,) and result.twist.shape == (6,)
    assert np.all(result.twist[3:] == 0.0)
    assert result.error_norm == pytest.approx(float(np.linalg.norm(result.error)), rel=1e-12)
    assert result.rank == 3
    command = make_servo().step(render(pose(0.02, -0.01, tz=0.3), TARGET))
    assert command.error_vector.shape == (3,)
    with pytest.raises(TypeError):
        make_servo().step(render(pose(), TARGET), object_angle=0.3)  # no angle servoing
    with pytest.raises(TypeError):
        make_servo(adaptive_gain=(2.0, 0.5, 10.0))


SEAM = [math.pi / 2, -math.pi / 2, 0.0, -0.0, math.pi, -math.pi, 3 * math.pi / 2, -3 * math.pi / 2,
        math.nextafter(-math.pi / 2, 0.0), math.nextafter(math.pi / 2, 1.0), 1e6 * math.pi + math.pi / 2]


@pytest.mark.parametrize("angle", SEAM)
def test_compiled_wrap_axial_is_the_python_one_at_the_seams(angle):
    got = _visp_servo.wrap_axial(angle)
    assert got == wrap_axial(angle)  # the same arithmetic: bit for bit
    assert -math.pi / 2 < got <= math.pi / 2


def test_compiled_wrap_axial_ends_and_non_finite():
    assert _visp_servo.wrap_axial(math.pi / 2) == math.pi / 2
    assert _visp_servo.wrap_axial(-math.pi / 2) == math.pi / 2
    assert _visp_servo.wrap_axial(math.pi) == pytest.approx(0.0, abs=1e-15)
    for bad in (float("nan"), float("inf"), -float("inf")):
        assert math.isnan(_visp_servo.wrap_axial(bad)) and math.isnan(wrap_axial(bad))


@settings(max_examples=500, deadline=None)
@given(st.floats(min_value=-20.0, max_value=20.0, allow_nan=False))
def test_compiled_wrap_axial_agrees_with_python(angle):
    got = _visp_servo.wrap_axial(angle)
    assert abs(got - wrap_axial(angle)) <= 1e-12
    assert -math.pi / 2 < got <= math.pi / 2
