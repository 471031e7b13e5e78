"""The UR10 + two-finger gripper model, written as a plain URDF of primitive shapes.

Run ``python -m fastorient.sim.urdf_model urdf/ur10_gripper.urdf`` to regenerate the committed
file ``urdf/ur10_gripper.urdf``. The generator is the single source of the kinematic numbers
(:data:`UR10_DH`, :data:`JOINT_LIMITS`) that the simulator and its tests use too.

Kinematics: the URDF joints are placed so that the frames follow the published UR10 standard
Denavit-Hartenberg model exactly (d1 0.1273, a2 -0.612, a3 -0.5723, d4 0.163941, d5 0.1157,
d6 0.0922 m). URDF applies a joint's fixed origin *before* its rotation while DH applies
``Rz(theta)`` first, so the fixed part ``Tz(d) Tx(a) Rx(alpha)`` of DH row *i* becomes the origin
of URDF joint *i+1*; ``tool0`` (the flange, DH frame 6) is fixed at ``d6`` past ``wrist_3_link``.
The lateral offsets of the real arm (shoulder 0.22 m, elbow -0.17 m) are folded into d4 by the DH
model; the visuals put them back so that the arm looks like a UR10, without changing kinematics.

Gripper (fixed to ``tool0``, z along the approach): a palm, two prismatic fingers that close
along tool x (each joint is 0 when closed and positive when opening; PyBullet ignores URDF
mimic tags, so the simulator drives both and adds a gear constraint), the wrist camera between
the fingers and a ``tcp_link`` between the finger pads.

Camera frames (REP 103 / REP 105 naming): :data:`CAMERA_LINK` (``wrist_camera_link``) is the
camera's body frame (x forward along the optical axis = the approach, y left, z up) and carries
the camera's housing; its fixed child :data:`CAMERA_OPTICAL_FRAME`
(``wrist_camera_optical_frame``, rpy :data:`OPTICAL_RPY` = (-pi/2, 0, -pi/2) from the body frame)
is the optical frame: z forward along the approach, x right = the fingers' closing direction =
image right, y down = image down. The optical frame sits at :data:`CAMERA_Z` on the axis of
``gripper_base_link`` with its axes parallel to that link's; renders, the Jacobian and the camera
pose all use the optical frame.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

#: Standard DH rows of the UR10 (d, a, alpha) in metres / radians, from Universal Robots.
UR10_DH: tuple[tuple[float, float, float], ...] = (
    (0.1273, 0.0, math.pi / 2),
    (0.0, -0.612, 0.0),
    (0.0, -0.5723, 0.0),
    (0.163941, 0.0, math.pi / 2),
    (0.1157, 0.0, -math.pi / 2),
    (0.0922, 0.0, 0.0),
)

ARM_JOINTS: tuple[str, ...] = (
    "shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
    "wrist_1_joint", "wrist_2_joint", "wrist_3_joint",
)
FINGER_JOINTS: tuple[str, ...] = ("left_finger_joint", "right_finger_joint")

#: UR10 (CB3) joint limits: +-360 deg on every joint; speed 120 deg/s base and shoulder, 180 deg/s
#: elbow and wrists; torques of the size classes 330/330/150/54/54/54 N m (ur_description).
JOINT_LIMITS: dict[str, tuple[float, float, float, float]] = {
    # name: (lower rad, upper rad, max velocity rad/s, max effort N m)
    "shoulder_pan_joint": (-2 * math.pi, 2 * math.pi, math.radians(120), 330.0),
    "shoulder_lift_joint": (-2 * math.pi, 2 * math.pi, math.radians(120), 330.0),
    "elbow_joint": (-2 * math.pi, 2 * math.pi, math.radians(180), 150.0),
    "wrist_1_joint": (-2 * math.pi, 2 * math.pi, math.radians(180), 54.0),
    "wrist_2_joint": (-2 * math.pi, 2 * math.pi, math.radians(180), 54.0),
    "wrist_3_joint": (-2 * math.pi, 2 * math.pi, math.radians(180), 54.0),
}

#: Link masses (kg) of ur_description's UR10.
LINK_MASSES = {
    "base_link": 4.0, "shoulder_link": 7.778, "upper_arm_link": 12.93, "forearm_link": 3.87,
    "wrist_1_link": 1.96, "wrist_2_link": 1.96, "wrist_3_link": 0.202,
}

# Gripper geometry in the tool0 frame (metres).
PALM_Z = 0.08            #: palm face (finger joint origins) along tool z
FINGER_LENGTH = 0.11     #: finger length along tool z
FINGER_THICKNESS = 0.016  #: along the closing direction (tool x)
FINGER_WIDTH = 0.03      #: along tool y
FINGER_TRAVEL = 0.07     #: each finger opens 0..FINGER_TRAVEL (max gap 0.14 m)
FINGER_FORCE = 60.0      #: N per finger
FINGER_SPEED = 0.15      #: m/s per finger
CAMERA_Z = 0.11          #: camera optical centre along tool z (between the fingers)
CAMERA_LINK = "wrist_camera_link"                    #: camera body frame (x forward, y left, z up)
CAMERA_OPTICAL_FRAME = "wrist_camera_optical_frame"  #: optical frame (z forward, x right, y down)
#: The optical frame's rpy in the camera body frame (REP 103).
OPTICAL_RPY = (-math.pi / 2, 0.0, -math.pi / 2)
#: The camera body frame's rpy in gripper_base_link: the inverse of OPTICAL_RPY, so that the
#: optical frame's axes are gripper_base_link's (body x = tool z, y = -tool x, z = -tool y).
CAMERA_BODY_RPY = (math.pi / 2, -math.pi / 2, 0.0)
CAMERA_MASS = 0.01       #: kg, split over the body frame and the optical frame (same origin)
TCP_Z = PALM_Z + FINGER_LENGTH - 0.025  #: grasp point between the finger pads

UR_GREY = "0.72 0.73 0.75 1"
UR_BLUE = "0.30 0.56 0.80 1"
DARK = "0.18 0.18 0.20 1"
ALU = "0.55 0.56 0.58 1"
PAD = "0.08 0.08 0.08 1"


def _origin(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> str:
    return '<origin xyz="{:.9g} {:.9g} {:.9g}" rpy="{:.12g} {:.12g} {:.12g}"/>'.format(*xyz, *rpy)


def _cyl(radius, length, xyz, rpy=(0, 0, 0), color=UR_GREY, collide=True) -> str:
    geom = f'<geometry><cylinder radius="{radius}" length="{length}"/></geometry>'
    out = f'<visual>{_origin(xyz, rpy)}{geom}<material name="c{color.replace(" ", "_")}">' \
          f'<color rgba="{color}"/></material></visual>'
    if collide:
        out += f"<collision>{_origin(xyz, rpy)}{geom}</collision>"
    return out


def _box(size, xyz, rpy=(0, 0, 0), color=DARK, collide=True) -> str:
    geom = '<geometry><box size="{:.6g} {:.6g} {:.6g}"/></geometry>'.format(*size)
    out = f'<visual>{_origin(xyz, rpy)}{geom}<material name="c{color.replace(" ", "_")}">' \
          f'<color rgba="{color}"/></material></visual>'
    if collide:
        out += f"<collision>{_origin(xyz, rpy)}{geom}</collision>"
    return out


def _inertial(mass, xyz=(0, 0, 0), radius=0.05) -> str:
    # A solid sphere's inertia is enough for joint-space control; the real tensors are unknown.
    i = 0.4 * mass * radius * radius
    return (f"<inertial>{_origin(xyz)}<mass value=\"{mass}\"/>"
            f'<inertia ixx="{i:.6g}" ixy="0" ixz="0" iyy="{i:.6g}" iyz="0" izz="{i:.6g}"/></inertial>')


def _link(name, body, mass, com=(0, 0, 0), radius=0.05, extra="") -> str:
    return f'<link name="{name}">{_inertial(mass, com, radius)}{body}{extra}</link>'


def _revolute(name, parent, child, xyz, rpy) -> str:
    lo, hi, vel, eff = JOINT_LIMITS[name]
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'{_origin(xyz, rpy)}<axis xyz="0 0 1"/>'
            f'<limit lower="{lo:.6f}" upper="{hi:.6f}" velocity="{vel:.6f}" effort="{eff}"/>'
            f'<dynamics damping="0.0" friction="0.0"/></joint>')


def _fixed(name, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return (f'<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f"{_origin(xyz, rpy)}</joint>")


def build_urdf() -> str:
    """Return the URDF text of the UR10 with the two-finger gripper and wrist camera."""
    dh = UR10_DH
    parts = ['<?xml version="1.0"?>',
             "<!-- Generated by `python -m fastorient.sim.urdf_model`; do not edit by hand. -->",
             '<robot name="ur10_gripper">']
    # Arm visuals, each in its URDF link frame (= DH frame i-1 rotated by q_i).
    parts.append(_link("base_link",
                       _cyl(0.095, 0.012, (0, 0, 0.006), color=DARK)
                       + _cyl(0.076, 0.075, (0, 0, 0.0495)), LINK_MASSES["base_link"], (0, 0, 0.04)))
    # shoulder_link: the rotating column up to the shoulder axis, blue cap on top.
    parts.append(_link("shoulder_link",
                       _cyl(0.076, 0.05, (0, 0, 0.112))
                       + _cyl(0.0765, 0.012, (0, 0, 0.09), color=UR_BLUE, collide=False),
                       LINK_MASSES["shoulder_link"], (0, 0, 0.11)))
    # upper_arm_link: shoulder housing on the shoulder axis, the tube 0.176 m to the side,
    # the elbow housing; z of this frame is the shoulder axis.
    parts.append(_link("upper_arm_link",
                       _cyl(0.076, 0.20, (0, 0, 0.12))
                       + _cyl(0.077, 0.012, (0, 0, 0.226), color=UR_BLUE, collide=False)
                       + _cyl(0.056, 0.50, (-0.306, 0, 0.176), rpy=(0, math.pi / 2, 0))
                       + _cyl(0.062, 0.18, (-0.612, 0, 0.11))
                       + _cyl(0.063, 0.012, (-0.612, 0, 0.206), color=UR_BLUE, collide=False),
                       LINK_MASSES["upper_arm_link"], (-0.306, 0, 0.176)))
    # forearm_link: the thinner tube at 0.049 m, ending at the wrist 1 axis.
    parts.append(_link("forearm_link",
                       _cyl(0.045, 0.50, (-0.29, 0, 0.049), rpy=(0, math.pi / 2, 0)),
                       LINK_MASSES["forearm_link"], (-0.28, 0, 0.049)))
    # wrist_1_link: housing on the wrist 1 axis around d4.
    parts.append(_link("wrist_1_link",
                       _cyl(0.048, 0.17, (0, 0, 0.12))
                       + _cyl(0.0485, 0.012, (0, 0, 0.205), color=UR_BLUE, collide=False),
                       LINK_MASSES["wrist_1_link"], (0, 0, 0.16)))
    # wrist_2_link: frame on the wrist 2 axis (through the wrist 1 housing).
    parts.append(_link("wrist_2_link",
                       _cyl(0.048, 0.12, (0, 0, 0.085))
                       + _cyl(0.0485, 0.012, (0, 0, 0.024), color=UR_BLUE, collide=False),
                       LINK_MASSES["wrist_2_link"], (0, 0, 0.1)))
    # wrist_3_link: frame on the wrist 3 axis; housing and the flange.
    parts.append(_link("wrist_3_link",
                       _cyl(0.046, 0.06, (0, 0, 0.045))
                       + _cyl(0.0465, 0.012, (0, 0, 0.012), color=UR_BLUE, collide=False)
                       + _cyl(0.032, 0.012, (0, 0, dh[5][0] - 0.006), color=ALU, collide=False),
                       LINK_MASSES["wrist_3_link"], (0, 0, 0.06), radius=0.04))
    # Frame-only links get a tiny mass: PyBullet gives a link without <inertial> 1 kg.
    parts.append(_link("tool0", "", 0.001, radius=0.01))
    links = ["base_link", "shoulder_link", "upper_arm_link", "forearm_link",
             "wrist_1_link", "wrist_2_link", "wrist_3_link"]
    prev_fixed = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for i, name in enumerate(ARM_JOINTS):
        parts.append(_revolute(name, links[i], links[i + 1], *prev_fixed))
        d, a, alpha = dh[i]
        prev_fixed = ((a, 0.0, d), (alpha, 0.0, 0.0))
    parts.append(_fixed("wrist_3_tool0_joint", "wrist_3_link", "tool0", *prev_fixed))

    # Gripper on tool0: coupling, palm, two prismatic fingers with rubber pads.
    palm = (_cyl(0.04, 0.02, (0, 0, 0.01), color=DARK)
            + _box((2 * FINGER_TRAVEL + 2 * FINGER_THICKNESS + 0.02, 0.07, 0.06), (0, 0, 0.05),
                   color=DARK)
            + _box((0.05, 0.072, 0.02), (0, 0, 0.05), color=UR_BLUE, collide=False))
    parts.append(_link("gripper_base_link", palm, 0.9, (0, 0, 0.05)))
    parts.append(_fixed("tool0_gripper_joint", "tool0", "gripper_base_link"))
    half = FINGER_THICKNESS / 2
    for side, sign in (("left", -1.0), ("right", 1.0)):
        body = (_box((FINGER_THICKNESS, FINGER_WIDTH, FINGER_LENGTH),
                     (sign * half, 0, FINGER_LENGTH / 2), color=ALU)
                + _box((0.002, FINGER_WIDTH * 0.9, 0.05), (-sign * 0.0005, 0, FINGER_LENGTH - 0.03),
                       color=PAD, collide=False))
        contact = ('<contact><lateral_friction value="1.5"/><spinning_friction value="0.02"/>'
                   '<rolling_friction value="0.0"/></contact>')
        parts.append(_link(f"{side}_finger_link", body, 0.1, (sign * half, 0, FINGER_LENGTH / 2),
                           radius=0.03, extra=contact))
        parts.append(
            f'<joint name="{side}_finger_joint" type="prismatic"><parent link="gripper_base_link"/>'
            f'<child link="{side}_finger_link"/>{_origin((0, 0, PALM_Z))}'
            f'<axis xyz="{sign:g} 0 0"/><limit lower="0" upper="{FINGER_TRAVEL}" '
            f'velocity="{FINGER_SPEED}" effort="{FINGER_FORCE}"/>'
            f'<dynamics damping="0.5" friction="0.0"/></joint>')
    # Camera: the body frame carries the housing (a small black box behind the optical centre,
    # out of its own view: 0.015 m along the optical axis, 0.03 m across the image, 0.02 m along
    # image y); the optical frame shares its origin. Both links together weigh CAMERA_MASS.
    frame_mass = 0.001
    parts.append(_link(CAMERA_LINK, _box((0.015, 0.03, 0.02), (-0.0075, 0, 0), color=PAD,
                                         collide=False), CAMERA_MASS - frame_mass, radius=0.01))
    parts.append(_fixed("wrist_camera_joint", "gripper_base_link", CAMERA_LINK, (0, 0, CAMERA_Z),
                        CAMERA_BODY_RPY))
    parts.append(_link(CAMERA_OPTICAL_FRAME, "", frame_mass, radius=0.01))
    parts.append(_fixed("wrist_camera_optical_joint", CAMERA_LINK, CAMERA_OPTICAL_FRAME,
                        rpy=OPTICAL_RPY))
    parts.append(_link("tcp_link", "", 0.001, radius=0.01))
    parts.append(_fixed("tcp_joint", "gripper_base_link", "tcp_link", (0, 0, TCP_Z)))
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def write_urdf(path: str | Path) -> Path:
    """Write :func:`build_urdf` to ``path`` (parents created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = build_urdf().replace("><", ">\n<")
    path.write_text(text)
    return path


def main(argv: list[str] | None = None) -> int:
    """Command line: write the URDF to the path given (default ``urdf/ur10_gripper.urdf``)."""
    argv = sys.argv[1:] if argv is None else argv
    write_urdf(argv[0] if argv else "urdf/ur10_gripper.urdf")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
