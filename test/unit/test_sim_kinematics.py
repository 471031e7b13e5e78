"""The simulated UR10's kinematics against the published UR10 DH model (numpy, independent)."""
import math

import numpy as np
import pybullet as p
import pytest
from pybullet_utils.bullet_client import BulletClient

from fastorient.sim import urdf_model
from fastorient.sim.robot import UR10

# Published UR10 standard DH parameters (Universal Robots), written out here on purpose.
D = [0.1273, 0.0, 0.0, 0.163941, 0.1157, 0.0922]
A = [0.0, -0.612, -0.5723, 0.0, 0.0, 0.0]
ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]


def dh_fk(q):
    t = np.eye(4)
    for qi, d, a, al in zip(q, D, A, ALPHA):
        ct, st, ca, sa = math.cos(qi), math.sin(qi), math.cos(al), math.sin(al)
        t = t @ np.array([[ct, -st * ca, st * sa, a * ct],
                          [st, ct * ca, -ct * sa, a * st],
                          [0, sa, ca, d],
                          [0, 0, 0, 1]])
    return t


@pytest.fixture(scope="module")
def robot():
    bullet = BulletClient(connection_mode=p.DIRECT)
    base = (0.3, -0.2, 0.74)
    r = UR10(bullet, base, base_yaw=0.4)
    yield r
    r.close()
    bullet.disconnect()


JOINT_SETS = [
    (0, 0, 0, 0, 0, 0),
    (0.3, -1.2, 1.1, -0.7, 1.5, 0.2),
    (-2.0, -2.5, -1.8, 2.2, -0.9, 3.0),
    (1.0, -0.5, 2.5, 0.4, 0.3, -4.0),
    (5.5, 1.2, -0.3, -5.0, 2.9, 6.0),
]


@pytest.mark.parametrize("q", JOINT_SETS)
def test_tool0_matches_dh(robot, q):
    # tool0 relative to base_link, from PyBullet, equals the DH chain's frame 6.
    base_pos = robot.base_position
    base_rot = np.array(p.getMatrixFromQuaternion(robot.base_quat)).reshape(3, 3)
    pos, rot = robot.forward(q, "tool0")
    rel_pos = base_rot.T @ (pos - base_pos)
    rel_rot = base_rot.T @ rot
    expected = dh_fk(q)
    np.testing.assert_allclose(rel_pos, expected[:3, 3], atol=1e-6)
    np.testing.assert_allclose(rel_rot, expected[:3, :3], atol=1e-6)


def test_joint_limits_are_the_ur10s():
    deg = math.degrees
    lim = urdf_model.JOINT_LIMITS
    assert [round(deg(lim[n][2])) for n in urdf_model.ARM_JOINTS] == [120, 120, 180, 180, 180, 180]
    assert all(lim[n][0] == -2 * math.pi and lim[n][1] == 2 * math.pi for n in urdf_model.ARM_JOINTS)


def test_urdf_file_is_the_generated_one():
    from fastorient.sim.robot import urdf_path
    text = urdf_path().read_text()
    assert text == urdf_model.build_urdf().replace("><", ">\n<")


def test_camera_between_fingers_looking_along_tool_z(robot):
    q = JOINT_SETS[1]
    tool_pos, tool_rot = robot.forward(q, "tool0")
    cam_pos, cam_rot = robot.forward(q, urdf_model.CAMERA_OPTICAL_FRAME)
    np.testing.assert_allclose(cam_rot, tool_rot, atol=1e-6)
    np.testing.assert_allclose(cam_pos - tool_pos, tool_rot[:, 2] * urdf_model.CAMERA_Z, atol=1e-6)


def test_inverse_kinematics_round_trip(robot):
    q = np.array(JOINT_SETS[1])
    pos, rot = robot.forward(q)
    sol = robot.inverse(pos + np.array([0.02, -0.01, 0.03]), rot, q_seed=q)
    assert sol is not None
    got_pos, got_rot = robot.forward(sol)
    np.testing.assert_allclose(got_pos, pos + np.array([0.02, -0.01, 0.03]), atol=1e-3)
    np.testing.assert_allclose(got_rot, rot, atol=1e-2)
