"""ArmBridge (camera twist / wrist target -> UR joint velocities) without ROS: the twist is
reproduced, the limits always hold (property-based), the watchdog, closed loops, bad input;
and the node's parameter table and config/arm_bridge.yaml against BridgeConfig."""
import os
import re
from dataclasses import asdict, fields

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from fastorient.control.arm_bridge import ArmBridge, BridgeConfig
from fastorient.control.arm_kinematics import ArmChain
from fastorient.sim.robot import HOME_Q, urdf_path

URDF = urdf_path()
TIP = "wrist_camera_optical_frame" if 'name="wrist_camera_optical_frame"' in URDF.read_text() \
    else "camera_link"
CHAIN = ArmChain.from_urdf(URDF, tip=TIP)
CFG = BridgeConfig()
VMAX = CFG.velocity_scale * CHAIN.max_velocity
HOME = np.array(HOME_Q)
DT = 0.01


def _bridge(**kw):
    return ArmBridge(CHAIN, BridgeConfig(**kw))


def _base_twist(q, qdot):
    """The tip twist that ``qdot`` makes, in the tip (camera) frame."""
    _, rot = CHAIN.fk(q)
    v = CHAIN.jacobian(q) @ qdot
    return np.concatenate([rot.T @ v[:3], rot.T @ v[3:]])


def _camera_twist_for(q, v_base):
    _, rot = CHAIN.fk(q)
    return np.concatenate([rot.T @ v_base[:3], rot.T @ v_base[3:]])


def _sigma_min(q):
    return np.linalg.svd(CHAIN.jacobian(q), compute_uv=False)[-1]


# ------------------------------------------------------------ twist following
@pytest.mark.parametrize("twist", [(0.05, 0, 0, 0, 0, 0), (0, -0.1, 0.02, 0, 0, 0),
                                   (0, 0, 0, 0.2, 0, 0), (0.03, 0.02, -0.04, 0.1, -0.2, 0.3)])
def test_twist_is_reproduced_at_home(twist):
    b = _bridge()
    b.command_twist(twist, 0.0)
    out = b.update(HOME, 0.0)
    assert out.status == "twist" and out.reason == ""
    np.testing.assert_allclose(_base_twist(HOME, out.qdot), twist, atol=2e-4)


def _q_strategy(near_limits=True):
    """Joints within the limits: anywhere, often near a limit; or outside the margins only."""
    joint, m = [], CFG.joint_margin
    for lo, hi in zip(CHAIN.lower, CHAIN.upper):
        if near_limits:
            joint.append(st.one_of(st.floats(lo, hi), st.floats(lo, lo + 2 * m),
                                   st.floats(hi - 2 * m, hi)))
        else:
            joint.append(st.floats(lo + m + 1e-6, hi - m - 1e-6))
    return st.tuples(*joint).map(np.array)


def _twist_strategy():
    unit = st.tuples(*[st.floats(-1, 1)] * 3).map(np.array)
    return st.tuples(unit, unit, st.floats(0, 1), st.floats(0, 1)).map(
        lambda a: np.concatenate([_capped(a[0], a[2] * CFG.max_linear),
                                  _capped(a[1], a[3] * CFG.max_angular)]))


def _capped(direction, speed):
    n = np.linalg.norm(direction)
    return np.zeros(3) if n < 1e-9 else direction / n * speed * (1 - 1e-9)  # <= the cap


@settings(max_examples=300, deadline=None)
@given(q=_q_strategy(), twist=_twist_strategy(), wrist=st.one_of(st.none(), st.floats(-6, 6)))
def test_limits_always_hold(q, twist, wrist):
    b = _bridge()
    b.command_twist(twist, 0.0)
    if wrist is not None:
        b.command_wrist(wrist, 0.0)
    out = b.update(q, 0.05)
    assert out.qdot.shape == (6,) and np.all(np.isfinite(out.qdot))
    assert np.all(np.abs(out.qdot) <= VMAX * (1 + 1e-9))
    near_lo = q <= CHAIN.lower + CFG.joint_margin
    near_hi = q >= CHAIN.upper - CFG.joint_margin
    assert not np.any(near_lo & (out.qdot < 0)), out
    assert not np.any(near_hi & (out.qdot > 0)), out


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(q=_q_strategy(near_limits=False), twist=_twist_strategy())
def test_twist_direction_is_kept_away_from_limits_and_singularities(q, twist):
    m = CFG.joint_margin
    assume(np.all((q > CHAIN.lower + m) & (q < CHAIN.upper - m)))
    assume(_sigma_min(q) > 0.1)
    pos, _ = CHAIN.fk(q)
    assume(np.all(pos > np.array(CFG.workspace_min)) and np.all(pos < np.array(CFG.workspace_max)))
    assume(np.linalg.norm(twist) > 1e-3)
    b = _bridge()
    b.command_twist(twist, 0.0)
    out = b.update(q, 0.0)
    assert out.status == "twist"
    made = _base_twist(q, out.qdot)
    k = made @ twist / (twist @ twist)          # the uniform velocity scale
    assert 0 < k <= 1 + 1e-6
    assert np.linalg.norm(made - k * twist) <= 0.02 * k * np.linalg.norm(twist)
    if "scaled down to the joint velocity limits" in out.reason:
        assert np.max(np.abs(out.qdot) / VMAX) == pytest.approx(1.0)
    else:                                       # only the damping shortens it
        assert out.reason == "" and k == pytest.approx(1.0, abs=0.02)


def test_uniform_scale_keeps_the_direction():
    twist = (0.2, -0.1, 0.1, 0.5, 0.3, -0.6)
    fast, slow = _bridge(velocity_scale=1.0), _bridge(velocity_scale=0.05)
    for b in (fast, slow):
        b.command_twist(twist, 0.0)
    qf, qs = fast.update(HOME, 0.0).qdot, slow.update(HOME, 0.0).qdot
    assert np.max(np.abs(qs) / (0.05 * CHAIN.max_velocity)) == pytest.approx(1.0)
    assert qf @ qs / (np.linalg.norm(qf) * np.linalg.norm(qs)) == pytest.approx(1.0, abs=1e-12)
    assert np.linalg.norm(qs) < np.linalg.norm(qf)


# ------------------------------------------------------------------ watchdog
def test_stale_twist_stops_everything():
    b = _bridge()
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.0)
    b.command_wrist(HOME[-1] + 1.0, 0.0)
    assert np.any(b.update(HOME, 0.05).qdot != 0)
    out = b.update(HOME, 0.11)
    assert out.status == "stale twist" and np.all(out.qdot == 0)
    assert b.update(HOME, 0.12).status == "stale twist" and b.wrist_target is None
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.2)     # a fresh twist moves again
    out = b.update(HOME, 0.2)
    assert out.status == "twist" and np.any(out.qdot != 0)


def test_clock_going_back_counts_as_stale():
    b = _bridge()
    b.command_twist((0, 0, 0.05, 0, 0, 0), 10.0)
    out = b.update(HOME, 9.0)
    assert out.status == "stale twist" and np.all(out.qdot == 0)


# --------------------------------------------------------------- closed loops
def test_constant_twist_moves_the_tip_along_its_own_z():
    b = _bridge()
    q = HOME.copy()
    pos0, rot0 = CHAIN.fk(q)
    for i in range(200):                       # 2 s at 100 Hz
        t = i * DT
        b.command_twist((0, 0, 0.05, 0, 0, 0), t)
        out = b.update(q, t)
        assert out.status == "twist"
        q = q + out.qdot * DT
    pos, rot = CHAIN.fk(q)
    moved = rot0.T @ (pos - pos0)              # in the start's camera frame
    np.testing.assert_allclose(moved, [0, 0, 0.1], atol=3e-3)
    assert np.linalg.norm(rot - rot0) < 1e-2


@pytest.mark.parametrize("delta", [1.2, -0.4, 0.05])
def test_wrist_target_is_reached_alone_and_within_speed(delta):
    b = _bridge()
    q = HOME.copy()
    target = q[-1] + delta
    b.command_wrist(target, 0.0)
    statuses, fastest = set(), 0.0
    for i in range(500):
        out = b.update(q, i * DT)
        statuses.add(out.status)
        fastest = max(fastest, abs(out.qdot[-1]))
        assert np.all(out.qdot[:5] == 0)
        assert abs(out.qdot[-1]) <= CFG.wrist_max_speed + 1e-12
        if out.status == "idle":
            break
        assert out.qdot[-1] * delta > 0         # toward the target
        q = q + out.qdot * DT
    assert out.status == "idle" and out.reason == "wrist target reached"
    assert statuses == {"wrist", "idle"}
    assert abs(q[-1] - target) <= CFG.wrist_tolerance
    assert b.wrist_target is None and np.all(b.update(q, 6.0).qdot == 0)
    if abs(delta) * CFG.wrist_gain > CFG.wrist_max_speed:   # far: it ran at the cap
        assert fastest == pytest.approx(CFG.wrist_max_speed)
    else:
        assert fastest == pytest.approx(CFG.wrist_gain * abs(delta))


def test_wrist_speed_replaces_the_twist_rotation_about_the_optical_axis():
    b = _bridge()
    b.command_twist((0.02, 0, 0, 0, 0, -0.3), 0.0)
    b.command_wrist(HOME[-1] + 0.1, 0.0)
    out = b.update(HOME, 0.0)
    assert out.status == "twist+wrist"
    made = _base_twist(HOME, out.qdot)
    np.testing.assert_allclose(made, [0.02, 0, 0, 0, 0, CFG.wrist_gain * 0.1], atol=2e-4)
    q = HOME.copy()                             # closed loop with a zero twist streaming
    for i in range(300):
        b.command_twist((0, 0, 0, 0, 0, 0), i * DT)
        out = b.update(q, i * DT)
        q = q + out.qdot * DT
        if b.wrist_target is None:
            break
    assert b.wrist_target is None and abs(q[-1] - (HOME[-1] + 0.1)) <= CFG.wrist_tolerance
    np.testing.assert_allclose(q[:5], HOME[:5], atol=1e-3)


# ------------------------------------------------------------------ guards
def test_joint_at_its_margin_is_held_and_the_others_try():
    q = HOME.copy()
    q[2] = CHAIN.upper[2] - 0.05                # elbow inside the margin of its upper limit
    jac = CHAIN.jacobian(q)
    v = jac[:, 2] * 0.1                         # a twist that only the elbow makes (+)
    b = _bridge()
    b.command_twist(_camera_twist_for(q, v), 0.0)
    out = b.update(q, 0.0)
    assert out.status == "joint limit: elbow_joint" and "elbow_joint" in out.reason
    assert out.qdot[2] <= 0
    assert np.any(out.qdot != 0)
    b.command_twist(_camera_twist_for(q, -v), 0.0)    # away from the limit: allowed
    out = b.update(q, 0.0)
    assert out.status == "twist" and out.qdot[2] < 0


def test_motion_toward_a_singularity_stops_and_away_is_allowed():
    q = HOME.copy()
    q[4] = 0.01                                 # wrist singularity at wrist_2 = 0
    assert _sigma_min(q) < CFG.singularity_threshold
    v = CHAIN.jacobian(q)[:, 4] * 0.2
    b = _bridge()
    b.command_twist(_camera_twist_for(q, -v), 0.0)    # wrist_2 toward 0
    out = b.update(q, 0.0)
    assert out.status == "singular" and np.all(out.qdot == 0) and out.reason
    b.command_twist(_camera_twist_for(q, v), 0.0)
    out = b.update(q, 0.0)
    assert out.status == "twist" and out.qdot[4] > 0


def test_slowed_between_one_and_two_thresholds():
    q = HOME.copy()
    q[4] = 0.07                                 # sigma_min about 0.029: in the slow band
    sigma = _sigma_min(q)
    assert CFG.singularity_threshold < sigma < 2 * CFG.singularity_threshold
    v = -CHAIN.jacobian(q)[:, 4] * 0.1
    b = _bridge(singularity_threshold=1e-9)     # no guard: the plain DLS
    g = _bridge()
    for x in (b, g):
        x.command_twist(_camera_twist_for(q, v), 0.0)
    free, guarded = b.update(q, 0.0), g.update(q, 0.0)
    factor = (sigma - CFG.singularity_threshold) / CFG.singularity_threshold
    np.testing.assert_allclose(guarded.qdot, free.qdot * factor, atol=1e-9)
    assert "slowed near a singularity" in guarded.reason


def test_workspace_box_removes_outward_motion():
    pos, rot = CHAIN.fk(HOME)
    top = tuple(pos + [1.0, 1.0, -0.01])        # the tip is 1 cm above the box's top
    b = _bridge(workspace_max=top)
    up = np.array([0.03, -0.02, 0.05])          # up and sideways, in the base frame
    b.command_twist(_camera_twist_for(HOME, np.r_[up, 0, 0, 0]), 0.0)
    out = b.update(HOME, 0.0)
    assert out.status == "workspace" and "+z" in out.reason
    lin = CHAIN.jacobian(HOME)[:3] @ out.qdot
    assert lin[2] <= 1e-12
    np.testing.assert_allclose(lin[:2], up[:2], atol=2e-4)   # the rest is kept
    b.command_twist(_camera_twist_for(HOME, np.r_[0, 0, -0.05, 0, 0, 0]), 0.0)
    out = b.update(HOME, 0.0)                   # back into the box: allowed
    assert out.status == "twist"
    assert (CHAIN.jacobian(HOME)[:3] @ out.qdot)[2] == pytest.approx(-0.05, abs=2e-4)


def test_workspace_rotation_cannot_push_the_tip_out():
    pos, _ = CHAIN.fk(HOME)
    b = _bridge(workspace_max=tuple(pos + [1.0, 1.0, -0.01]))
    for w in np.eye(3) * 0.5:                    # pure rotations, which move the joints only
        b.command_twist(np.r_[0, 0, 0, w], 0.0)
        out = b.update(HOME, 0.0)
        assert (CHAIN.jacobian(HOME)[:3] @ out.qdot)[2] <= 1e-12


# --------------------------------------------------------------- bad input
@pytest.mark.parametrize("twist, match", [
    ((0, 0, float("nan"), 0, 0, 0), "6 finite"),
    ((0, 0, 0.01, 0, 0), "6 finite"),
    ((0, 0, 0, 0, 0, float("inf")), "6 finite"),
    ("fast", "6 finite"),
    ((0.2, 0.2, 0, 0, 0, 0), "linear speed 0.283 m/s exceeds the cap 0.25"),
    ((0, 0, 0, 0.8, 0.8, 0), "angular speed 1.131 rad/s exceeds the cap 1"),
])
def test_bad_twist_is_refused_and_stops(twist, match):
    b = _bridge()
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.0)
    b.command_wrist(HOME[-1] + 1.0, 0.0)
    with pytest.raises(ValueError, match=match):
        b.command_twist(twist, 0.01)
    out = b.update(HOME, 0.02)
    assert out.status == "refused" and np.all(out.qdot == 0) and re.search(match, out.reason)


@pytest.mark.parametrize("angle", [7.0, -6.25, float("inf"), "left"])
def test_out_of_range_wrist_target_is_refused_and_stops(angle):
    b = _bridge()
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.0)
    with pytest.raises(ValueError, match="wrist target"):
        b.command_wrist(angle, 0.0)
    out = b.update(HOME, 0.01)
    assert out.status == "refused" and np.all(out.qdot == 0)


def test_nan_wrist_target_cancels_it():
    b = _bridge()
    b.command_wrist(1.0, 0.0)
    assert b.update(HOME, 0.0).status == "wrist"
    b.command_wrist(float("nan"), 0.1)
    out = b.update(HOME, 0.1)
    assert out.status == "idle" and np.all(out.qdot == 0) and b.wrist_target is None


@pytest.mark.parametrize("q", [HOME[:5], np.r_[HOME, 0.0], np.r_[HOME[:5], np.nan],
                               np.r_[HOME[:5], np.inf], None, "q"])
def test_malformed_joints_give_zero(q):
    b = _bridge()
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.0)
    out = b.update(q, 0.0)
    assert out.status == "invalid joints" and np.all(out.qdot == 0) and out.qdot.shape == (6,)
    assert b.update(HOME, 0.01).status == "twist"     # the twist itself is still valid


def test_idle_stop_and_bad_time():
    b = _bridge()
    out = b.update(HOME, 0.0)
    assert out.status == "idle" and np.all(out.qdot == 0)
    b.command_twist((0, 0, 0.05, 0, 0, 0), 0.0)
    b.stop()
    assert b.update(HOME, 0.0).status == "idle" and np.all(b.update(HOME, 0.0).qdot == 0)
    for bad in (float("nan"), None):
        with pytest.raises(ValueError, match="time"):
            b.command_twist((0, 0, 0, 0, 0, 0), bad)
        with pytest.raises(ValueError, match="time"):
            b.update(HOME, bad)


@pytest.mark.parametrize("kw, match", [
    (dict(damping=0.0), "damping"), (dict(velocity_scale=1.5), "velocity_scale"),
    (dict(twist_timeout=float("nan")), "twist_timeout"), (dict(joint_margin=-0.1), "joint_margin"),
    (dict(max_linear=float("inf")), "max_linear"), (dict(wrist_gain="fast"), "wrist_gain"),
    (dict(workspace_min=(0, 0, 2)), "workspace"), (dict(workspace_max=(1, 1)), "workspace"),
])
def test_bad_config_is_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        BridgeConfig(**kw)


def test_wrist_speed_above_the_urdf_limit_is_refused():
    with pytest.raises(ValueError, match="wrist_max_speed"):
        _bridge(wrist_max_speed=CHAIN.max_velocity[-1] + 0.1)


# ------------------------------------------------- node parameters and YAML
def _node():
    pytest.importorskip("rospy")
    pytest.importorskip("std_msgs.msg")
    from fastorient.ros import arm_bridge_node
    return arm_bridge_node


def test_node_parameters_are_the_config_fields_with_the_same_defaults():
    node = _node()
    values = node.read_params(node.PARAMS, lambda name, default: default)
    assert node.bridge_config(values) == BridgeConfig()
    for f in fields(BridgeConfig):
        assert f.name in node.PARAMS
    assert values["joints"] == list(CHAIN.joint_names) and values["camera_frame"] == \
        "wrist_camera_optical_frame"


def test_node_picks_its_joints_by_name():
    node = _node()
    names = ["left_finger_joint"] + list(reversed(CHAIN.joint_names)) + ["right_finger_joint"]
    positions = [0.07] + list(range(6))[::-1] + [0.07]
    np.testing.assert_array_equal(node.pick_joints(names, positions, CHAIN.joint_names),
                                  np.arange(6.0))
    with pytest.raises(ValueError, match="lacks wrist_3_joint"):
        node.pick_joints(names[:1] + names[2:], positions[:1] + positions[2:], CHAIN.joint_names)
    assert node.status_line("twist", "") == "twist"
    assert node.status_line("workspace", "why") == "workspace (why)"


CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "arm_bridge.yaml")
ENTRY = re.compile(r"^  (?:# )?(\w+): ([^#\s][^#]*?)\s*(?:#.*)?$")


def test_config_yaml_lists_every_parameter_with_its_default():
    yaml = pytest.importorskip("yaml")
    node = _node()
    data = yaml.safe_load(open(CONFIG))
    assert set(data) == {"arm_bridge_node"}
    entries = {}
    for line in open(CONFIG):
        m = ENTRY.match(line.rstrip("\n"))
        if m:
            entries[m.group(1)] = yaml.safe_load(m.group(2))
    assert set(entries) == set(node.PARAMS)
    for key, value in entries.items():
        default = node.PARAMS[key].default
        assert value == (pytest.approx(default) if isinstance(default, float) else default), key
    assert asdict(BridgeConfig())["workspace_min"] == tuple(entries["workspace_min"])
