"""The arm's kinematic chain read from its URDF: forward kinematics and the geometric Jacobian.

The arm bridge (:mod:`fastorient.control.arm_bridge`) turns camera twists into joint velocities
on the real UR arm, where PyBullet is not running; so it needs its own kinematics, computed from
the same URDF the simulator and ``robot_state_publisher`` use (ROS passes it around as the XML
string in ``robot_description``). Only numpy and ``xml.etree`` are used: urdf_parser_py is not
a dependency.

:meth:`ArmChain.from_urdf` walks from the ``tip`` link up to the ``base`` link. Every joint on
the way must be ``revolute`` (with its ``<limit>``) or ``fixed``; fixed joints are folded into
the origin of the next revolute joint (or into the tip offset after the last one), so that
:meth:`ArmChain.fk` is one loop over the movable joints. URDF conventions: a joint's
``<origin xyz rpy>`` places the child frame in the parent frame *before* the joint's motion;
``rpy`` is fixed-axis roll, pitch, yaw, ``R = Rz(yaw) Ry(pitch) Rx(roll)``; a revolute joint
turns the child about ``<axis xyz>`` (default x) expressed in that frame.

:meth:`ArmChain.jacobian` is the geometric Jacobian of the tip origin in the base frame,
``[linear; angular]`` (6 x N): column i is ``[z_i x (p_tip - p_i); z_i]`` with ``z_i`` the joint
axis and ``p_i`` a point on it, both in the base frame.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np

_EYE3 = np.eye(3)
_EYE4 = np.eye(4)
_EYE4.flags.writeable = False


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _transform(rot: np.ndarray, pos) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = rot
    t[:3, 3] = pos
    return t


def _floats(text: Optional[str], n: int, what: str) -> np.ndarray:
    if text is None:
        return np.zeros(n)
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        raise ValueError(f"{what}: {text!r} is not {n} numbers") from None
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise ValueError(f"{what}: {text!r} is not {n} finite numbers")
    return values


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray                # 4x4, child frame at q = 0 in the parent frame
    axis: np.ndarray                  # unit (3,), in the child frame
    limit: Optional[tuple]            # (lower, upper, velocity, effort)


def _parse_joint(elem) -> _Joint:
    name = elem.get("name", "?")
    parent, child = elem.find("parent"), elem.find("child")
    if parent is None or child is None or not parent.get("link") or not child.get("link"):
        raise ValueError(f"URDF joint {name!r} lacks its parent or child link")
    origin = elem.find("origin")
    xyz = _floats(None if origin is None else origin.get("xyz"), 3, f"joint {name!r} origin xyz")
    rpy = _floats(None if origin is None else origin.get("rpy"), 3, f"joint {name!r} origin rpy")
    axis_el = elem.find("axis")
    axis = np.array([1.0, 0.0, 0.0]) if axis_el is None else _floats(
        axis_el.get("xyz"), 3, f"joint {name!r} axis")
    limit = None
    lim = elem.find("limit")
    if lim is not None:
        try:
            limit = tuple(float(lim.get(k, "0")) for k in ("lower", "upper", "velocity", "effort"))
        except ValueError:
            raise ValueError(f"URDF joint {name!r}: unreadable <limit>") from None
    return _Joint(name, elem.get("type", ""), parent.get("link"), child.get("link"),
                  _transform(rpy_matrix(*rpy), xyz), axis, limit)


def _read_source(source: Union[str, os.PathLike]) -> ET.Element:
    text = str(source) if isinstance(source, os.PathLike) else source
    if not isinstance(text, str):
        raise ValueError(f"URDF source must be a path or XML text, got {type(source).__name__}")
    if not text.lstrip().startswith("<"):
        path = Path(text)
        if not path.is_file():
            raise ValueError(f"URDF file {text!r} does not exist")
        text = path.read_text()
    try:
        root = ET.fromstring(text)
    except ET.ParseError as err:
        raise ValueError(f"URDF is not valid XML: {err}") from None
    if root.tag != "robot":
        raise ValueError(f"URDF root element is <{root.tag}>, not <robot>")
    return root


class ArmChain:
    """A serial chain of revolute joints from ``base`` to ``tip``, with its limits.

    Build it with :meth:`from_urdf`. Attributes (joint order = from the base outward):
        base, tip: the link names.
        joint_names: tuple of the movable (revolute) joints' names.
        lower, upper: (N,) position limits (rad); max_velocity, max_effort: (N,) from ``<limit>``.
    """

    def __init__(self, base: str, tip: str, joints: list[_Joint]):
        movable = [j for j in joints if j.kind == "revolute"]
        self.base, self.tip = base, tip
        self.joint_names = tuple(j.name for j in movable)
        limits = np.array([j.limit for j in movable], dtype=float).reshape(-1, 4)
        self.lower, self.upper = limits[:, 0].copy(), limits[:, 1].copy()
        self.max_velocity, self.max_effort = limits[:, 2].copy(), limits[:, 3].copy()
        # Fold fixed joints: origin k = (fixed joints since the previous revolute) @ origin of k.
        fixed = np.eye(4)
        origins, axes = [], []
        for j in joints:
            fixed = fixed @ j.origin
            if j.kind == "revolute":
                origins.append(fixed)
                axes.append(j.axis / np.linalg.norm(j.axis))
                fixed = np.eye(4)
        self._origins = np.array(origins).reshape(-1, 4, 4)
        self._axes = np.array(axes).reshape(-1, 3)
        self._tip_offset = fixed
        # Rodrigues terms per joint: R(q) = I + sin q K + (1 - cos q) K^2.
        a = self._axes
        k = np.zeros((len(a), 3, 3))
        k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -a[:, 2], a[:, 1], -a[:, 0]
        k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = a[:, 2], -a[:, 1], a[:, 0]
        self._k, self._k2 = k, k @ k

    @classmethod
    def from_urdf(cls, source: Union[str, os.PathLike], base: str = "base_link",
                  tip: str = "wrist_camera_optical_frame",
                  n_joints: Optional[int] = None) -> "ArmChain":
        """The chain from ``base`` to ``tip`` of a URDF.

        Args:
            source: a URDF file path, or the URDF XML text (ROS's ``robot_description``).
            base, tip: link names; ``tip`` must lie below ``base`` in the tree.
            n_joints: when given, the chain must have exactly this many revolute joints.

        Raises:
            ValueError: unreadable URDF, a missing link, no path between them, a joint on the
                path that is neither revolute nor fixed, a revolute joint without ``<limit>``
                (or with lower > upper, velocity <= 0, a zero axis), or a wrong joint count.
        """
        root = _read_source(source)
        links = {el.get("name") for el in root.findall("link")}
        for role, name in (("base", base), ("tip", tip)):
            if name not in links:
                raise ValueError(f"URDF has no {role} link {name!r} "
                                 f"(links: {', '.join(sorted(links))})")
        by_child: dict[str, _Joint] = {}
        for el in root.findall("joint"):
            joint = _parse_joint(el)
            if joint.child in by_child:
                raise ValueError(f"URDF link {joint.child!r} has two parent joints")
            by_child[joint.child] = joint
        path, link = [], tip
        while link != base:
            if link not in by_child:
                raise ValueError(f"URDF link {tip!r} is not below {base!r}")
            joint = by_child[link]
            path.append(joint)
            link = joint.parent
            if len(path) > len(by_child):
                raise ValueError("URDF joints form a loop")
        path.reverse()
        for j in path:
            if j.kind not in ("revolute", "fixed"):
                raise ValueError(f"joint {j.name!r} between {base!r} and {tip!r} is {j.kind!r}: "
                                 "only revolute and fixed joints are supported")
            if j.kind == "revolute":
                if j.limit is None:
                    raise ValueError(f"revolute joint {j.name!r} has no <limit>")
                lo, hi, vel, _ = j.limit
                if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                    raise ValueError(f"joint {j.name!r}: limits {lo}..{hi} are not lower <= upper")
                if not (math.isfinite(vel) and vel > 0):
                    raise ValueError(f"joint {j.name!r}: velocity limit {vel} must be > 0")
                if not np.linalg.norm(j.axis) > 1e-9:
                    raise ValueError(f"joint {j.name!r} has a zero axis")
        count = sum(j.kind == "revolute" for j in path)
        if count == 0 or (n_joints is not None and count != n_joints):
            want = "at least 1" if n_joints is None else str(n_joints)
            raise ValueError(f"chain {base!r} -> {tip!r} has {count} revolute joints, "
                             f"expected {want}")
        return cls(base, tip, path)

    @property
    def n_joints(self) -> int:
        """Number of movable joints N."""
        return len(self.joint_names)

    def _q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.n_joints,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must be {self.n_joints} finite joint angles, got {q!r}")
        return q

    def _frames(self, q):
        """Per joint: its frame (4x4, after its motion) in the base; then the tip frame."""
        s, c = np.sin(q), np.cos(q)
        rots = _EYE3 + s[:, None, None] * self._k + (1 - c)[:, None, None] * self._k2
        t = _EYE4                      # never written: each step below makes a new array
        frames = np.empty((self.n_joints, 4, 4))
        for i in range(self.n_joints):
            t = t @ self._origins[i]
            t[:3, :3] = t[:3, :3] @ rots[i]
            frames[i] = t
        return frames, t @ self._tip_offset

    def fk(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(position (3,), rotation 3x3) of the tip frame in the base frame at joints ``q``."""
        _, tip = self._frames(self._q(q))
        return tip[:3, 3].copy(), tip[:3, :3].copy()

    def jacobian(self, q) -> np.ndarray:
        """6 x N geometric Jacobian [linear; angular] of the tip origin, in the base frame."""
        return self.fk_and_jacobian(q)[2]

    def fk_and_jacobian(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`fk` and :meth:`jacobian` at ``q`` from one pass down the chain."""
        frames, tip = self._frames(self._q(q))
        z = np.einsum("nij,nj->ni", frames[:, :3, :3], self._axes)  # joint axes in the base
        lever = tip[:3, 3] - frames[:, :3, 3]
        # z x lever, row by row (np.cross's own products, without its per-call overhead)
        linear = np.array([z[:, 1] * lever[:, 2] - z[:, 2] * lever[:, 1],
                           z[:, 2] * lever[:, 0] - z[:, 0] * lever[:, 2],
                           z[:, 0] * lever[:, 1] - z[:, 1] * lever[:, 0]])
        return tip[:3, 3].copy(), tip[:3, :3].copy(), np.vstack([linear, z.T])

    def last_axis_in_tip(self) -> np.ndarray:
        """Unit axis of the last joint in the tip frame (constant: only fixed joints follow it)."""
        frames, tip = self._frames(np.zeros(self.n_joints))
        return tip[:3, :3].T @ frames[-1, :3, :3] @ self._axes[-1]


__all__ = ["ArmChain", "rpy_matrix"]
