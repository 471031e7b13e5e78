"""ArmChain (the arm bridge's own URDF kinematics) against PyBullet, finite differences and
closed forms; and its refusals of chains it cannot handle."""
import inspect
import math

import numpy as np
import pybullet as p
import pytest

from fastorient.control.arm_kinematics import ArmChain, rpy_matrix
from fastorient.sim import urdf_model
from fastorient.sim.robot import UR10, urdf_path

URDF = urdf_path()
# The camera's optical frame is being renamed camera_link -> wrist_camera_optical_frame.
TIP = "wrist_camera_optical_frame" if 'name="wrist_camera_optical_frame"' in URDF.read_text() \
    else "camera_link"


@pytest.fixture(scope="module")
def chain():
    return ArmChain.from_urdf(URDF, tip=TIP)


@pytest.fixture(scope="module")
def robot():
    # UR10 takes a BulletClient (or, before the BulletClient change, a client id).
    if "bullet" in inspect.signature(UR10).parameters:
        from pybullet_utils.bullet_client import BulletClient
        client = BulletClient(connection_mode=p.DIRECT)
        close = lambda: client.disconnect()  # noqa: E731 (the attribute itself unsets the id)
    else:
        client = p.connect(p.DIRECT)
        close = lambda: p.disconnect(client)  # noqa: E731
    r = UR10(client)  # base_link at the world origin, no yaw: world = base frame
    yield r
    r.close()
    close()


def _random_q(n, seed):
    rng = np.random.default_rng(seed)
    lo = np.array([urdf_model.JOINT_LIMITS[j][0] for j in urdf_model.ARM_JOINTS])
    hi = np.array([urdf_model.JOINT_LIMITS[j][1] for j in urdf_model.ARM_JOINTS])
    return rng.uniform(lo, hi, size=(n, 6))


def _angle(r_a, r_b):
    """Rotation angle between two rotations, accurate near zero (from the skew part)."""
    d = r_a.T @ r_b
    s = 0.5 * np.linalg.norm([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]])
    return math.atan2(s, 0.5 * (np.trace(d) - 1))


def test_chain_reads_the_ur10_joints_and_limits(chain):
    assert chain.joint_names == urdf_model.ARM_JOINTS
    limits = np.array([urdf_model.JOINT_LIMITS[j] for j in urdf_model.ARM_JOINTS])
    np.testing.assert_allclose(chain.lower, limits[:, 0], atol=1e-6)
    np.testing.assert_allclose(chain.upper, limits[:, 1], atol=1e-6)
    np.testing.assert_allclose(chain.max_velocity, limits[:, 2], atol=1e-6)
    np.testing.assert_allclose(chain.last_axis_in_tip(), [0, 0, 1], atol=1e-9)  # optical axis


@pytest.mark.parametrize("q", list(_random_q(40, seed=1)) + [np.zeros(6)])
def test_fk_matches_pybullet(chain, robot, q):
    pos_pb, rot_pb = robot.forward(q, TIP)
    pos, rot = chain.fk(q)
    assert np.linalg.norm(pos - pos_pb) < 1e-6
    assert _angle(rot, rot_pb) < 1e-6
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("q", list(_random_q(15, seed=2)))
def test_jacobian_matches_finite_differences(chain, q):
    jac = chain.jacobian(q)
    assert jac.shape == (6, 6)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        (p1, r1), (p0, r0) = chain.fk(q + dq), chain.fk(q - dq)
        lin = (p1 - p0) / (2 * h)
        w = ((r1 - r0) / (2 * h)) @ chain.fk(q)[1].T  # dR/dq R^T = [omega]x
        ang = np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / 2
        np.testing.assert_allclose(jac[:3, i], lin, atol=1e-6)
        np.testing.assert_allclose(jac[3:, i], ang, atol=1e-6)


@pytest.mark.parametrize("q", list(_random_q(10, seed=3)))
def test_jacobian_matches_pybullet(chain, robot, q):
    robot.reset_arm(q)
    np.testing.assert_allclose(chain.jacobian(q), robot.jacobian(TIP), atol=1e-9)


def test_xml_string_and_path_give_the_same_chain(chain):
    other = ArmChain.from_urdf(URDF.read_text(), tip=TIP)
    q = _random_q(1, seed=4)[0]
    np.testing.assert_allclose(other.fk(q)[0], chain.fk(q)[0], atol=1e-15)
    assert other.joint_names == chain.joint_names


def test_other_tips_and_bases():
    tool0 = ArmChain.from_urdf(URDF, tip="tool0")
    forearm = ArmChain.from_urdf(URDF, base="upper_arm_link", tip="wrist_2_link")
    assert forearm.joint_names == ("elbow_joint", "wrist_1_joint", "wrist_2_joint")
    assert forearm.jacobian(np.zeros(3)).shape == (6, 3)
    q = _random_q(1, seed=5)[0]
    _, rot = tool0.fk(q)
    # The camera sits CAMERA_Z along the flange's z, same orientation (optical z = approach).
    cam_pos, cam_rot = ArmChain.from_urdf(URDF, tip=TIP).fk(q)
    np.testing.assert_allclose(cam_pos, tool0.fk(q)[0] + urdf_model.CAMERA_Z * rot[:, 2], atol=1e-9)
    assert _angle(cam_rot, rot) < 1e-9


def test_rpy_is_fixed_axis_roll_pitch_yaw():
    rng = np.random.default_rng(6)
    for rpy in rng.uniform(-math.pi, math.pi, size=(20, 3)):
        ref = np.array(p.getMatrixFromQuaternion(p.getQuaternionFromEuler(rpy))).reshape(3, 3)
        np.testing.assert_allclose(rpy_matrix(*rpy), ref, atol=1e-12)
    # Roll alone turns about x: y goes to z.
    np.testing.assert_allclose(rpy_matrix(math.pi / 2, 0, 0) @ [0, 1, 0], [0, 0, 1], atol=1e-12)


PLANAR = """<robot name="planar">
  <link name="base"/><link name="a"/><link name="b"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/><axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" velocity="1.5" effort="10"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 -1"/>
    <limit lower="-2" upper="2.5" velocity="2" effort="10"/></joint>
  <joint name="end" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="0.5 0 0" rpy="0 0 0.3"/></joint>
</robot>"""


@pytest.mark.parametrize("q1, q2", [(0.0, 0.0), (0.4, -1.1), (-2.0, 2.2)])
def test_planar_arm_closed_form(q1, q2):
    arm = ArmChain.from_urdf(PLANAR, base="base", tip="tip")
    assert arm.joint_names == ("j1", "j2")
    np.testing.assert_allclose(arm.lower, [-3, -2])
    np.testing.assert_allclose(arm.upper, [3, 2.5])
    np.testing.assert_allclose(arm.max_velocity, [1.5, 2])
    pos, rot = arm.fk([q1, q2])
    a = q1 - q2                      # j2 turns about -z
    np.testing.assert_allclose(pos, [math.cos(q1) + 0.5 * math.cos(a),
                                     math.sin(q1) + 0.5 * math.sin(a), 0.5], atol=1e-12)
    yaw = a + 0.3
    np.testing.assert_allclose(rot, rpy_matrix(0, 0, yaw), atol=1e-12)
    jac = arm.jacobian([q1, q2])
    np.testing.assert_allclose(jac[:, 0], [-pos[1], pos[0], 0, 0, 0, 1], atol=1e-12)
    # j2 turns about -z: its linear column is -(z x lever), lever = 0.5 (cos a, sin a).
    np.testing.assert_allclose(jac[:, 1], [0.5 * math.sin(a), -0.5 * math.cos(a), 0, 0, 0, -1],
                               atol=1e-12)


@pytest.mark.parametrize("kwargs, match", [
    (dict(tip="no_such_link"), "no tip link 'no_such_link'"),
    (dict(base="world"), "no base link 'world'"),
    (dict(tip="left_finger_link"), "'left_finger_joint'.*'prismatic'"),
    (dict(base="tool0", tip="upper_arm_link"), "not below 'tool0'"),
    (dict(tip=TIP, n_joints=7), "has 6 revolute joints, expected 7"),
    (dict(base="gripper_base_link", tip=TIP), "has 0 revolute joints"),
])
def test_chains_it_cannot_use_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ArmChain.from_urdf(URDF, **kwargs)


@pytest.mark.parametrize("edit, match", [
    (lambda s: s.replace('name="j2" type="revolute"', 'name="j2" type="continuous"'),
     "'j2'.*'continuous'"),
    (lambda s: s.replace('<limit lower="-2" upper="2.5" velocity="2" effort="10"/>', ""),
     "'j2' has no <limit>"),
    (lambda s: s.replace('velocity="2"', 'velocity="0"'), "velocity limit"),
    (lambda s: s.replace('lower="-2" upper="2.5"', 'lower="2" upper="-2"'), "lower <= upper"),
    (lambda s: s.replace('axis xyz="0 0 -1"', 'axis xyz="0 0 0"'), "zero axis"),
    (lambda s: s.replace('xyz="1 0 0"', 'xyz="1 0"'), "origin xyz"),
    (lambda s: s.replace("</robot>", ""), "not valid XML"),
    (lambda s: s.replace("<robot", "<rubbish").replace("</robot>", "</rubbish>"), "not <robot>"),
])
def test_bad_urdf_is_refused_with_the_reason(edit, match):
    with pytest.raises(ValueError, match=match):
        ArmChain.from_urdf(edit(PLANAR), base="base", tip="tip")


def test_missing_file_and_bad_q(chain, tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        ArmChain.from_urdf(str(tmp_path / "none.urdf"))
    for bad in ([0.0] * 5, [0, 0, 0, 0, 0, float("nan")], np.zeros((2, 6))):
        with pytest.raises(ValueError, match="6 finite joint angles"):
            chain.fk(bad)
        with pytest.raises(ValueError, match="6 finite joint angles"):
            chain.jacobian(bad)
