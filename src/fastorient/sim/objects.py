"""Objects of daily living for the simulator, built from primitive shapes.

Each object is an :class:`ObjectSpec`: a list of coloured primitive :class:`Part` s (box, cylinder,
sphere, capsule) in the object's frame, a mass, friction, a ``round`` flag and the object's long
axis (a unit vector in its frame, with its half length) that the ground truth projects into the
wrist camera. The object's frame has z up; it rests on the table with its lowest point at z=0 of
the surface (:func:`spawn_object` computes the height from the parts).

The paper's five simulated objects come first (``banana``, ``orange``, ``red_bottle``,
``blue_mug``, ``red_tool``), then the rest of its 26 objects of daily living (the paper shows them
in a photograph without names; these are the project's stand-ins), among them grayscale ones
(``spoon``, ``cup``, ``marker``, ``phone``, ``remote``, ``fork``, ``knife``, ``stapler``) and
round ones (``orange``, ``apple``, ``can``, ``cup``, ``blue_mug``, ``tape_roll``,
``water_bottle``, the last standing upright). Sizes and masses are those of the everyday objects.

Usage::

    spec = get_object("banana")            # ValueError listing OBJECT_NAMES for a bad name
    body = spawn_object(bullet, spec, (0.8, 0.0), yaw=0.3, surface_z=0.74)   # a BulletClient
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
from fastorient.sim.bullet import BulletClient, pybullet as p

from fastorient.sim.backgrounds import cache_dir
from fastorient.sim.names import require_name

_ALONG_X = p.getQuaternionFromEuler((0.0, math.pi / 2, 0.0))  # a primitive's z axis onto x


@dataclass(frozen=True)
class Part:
    """One primitive of an object.

    Attributes:
        shape: "box" (size = half extents x, y, z), "cylinder" or "capsule" (size = radius,
            length; axis along the part's z), "sphere" (size = radius,).
        size: see ``shape``.
        pos: position in the object frame (m).
        orn: quaternion (x, y, z, w) in the object frame.
        rgba: colour, 0..1.
    """

    shape: str
    size: tuple[float, ...]
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orn: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)

    def lowest_z(self) -> float:
        """The lowest z of this part in the object frame (exact for spheres, bounding for others)."""
        if self.shape == "sphere":
            return self.pos[2] - self.size[0]
        rot = np.array(p.getMatrixFromQuaternion(self.orn)).reshape(3, 3)
        if self.shape == "box":
            half = np.abs(rot) @ np.array(self.size)
            return self.pos[2] - half[2]
        radius, length = self.size
        axis_z = abs(rot[2, 2])
        extra = radius if self.shape == "capsule" else 0.0
        # A cylinder's lowest point: half its length along the tilted axis plus the rim.
        return self.pos[2] - (length / 2 + extra) * axis_z - radius * math.sqrt(max(0.0, 1 - axis_z ** 2))


@dataclass(frozen=True)
class ObjectSpec:
    """An object of daily living.

    Attributes:
        name: snake_case name used everywhere.
        parts: primitives in the object frame.
        mass: kg.
        friction: lateral friction coefficient (Bullet multiplies the two bodies' values).
        round: True when the object has no meaningful long axis from the camera (sphere, upright
            cylinder); the wrist is not rotated for it.
        axis: unit long axis in the object frame.
        half_length: half length along ``axis`` (m), for projecting the axis.
        grayscale: True when some or all of it is black/grey/white (the paper's hard case).
    """

    name: str
    parts: tuple[Part, ...]
    mass: float
    friction: float = 0.9
    round: bool = False
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    half_length: float = 0.05
    grayscale: bool = False
    rolling_friction: float = 0.001
    spinning_friction: float = 0.005
    center: tuple[float, float, float] = field(default=(0.0, 0.0, 0.0))

    @property
    def elongated(self) -> bool:
        """The complement of :attr:`round`."""
        return not self.round

    def rest_height(self) -> float:
        """Height of the object frame above the surface when the object lies at rest."""
        return -min(part.lowest_z() for part in self.parts)


def _cyl_x(radius, length, x, rgba, y=0.0, z=0.0) -> Part:
    """A cylinder lying along the object's x axis."""
    return Part("cylinder", (radius, length), (x, y, z), _ALONG_X, rgba)


YELLOW = (0.96, 0.82, 0.16, 1.0)
BROWN = (0.36, 0.25, 0.10, 1.0)
RED = (0.80, 0.07, 0.07, 1.0)
BLUE = (0.10, 0.28, 0.80, 1.0)
WHITE = (0.93, 0.93, 0.92, 1.0)
STEEL = (0.62, 0.62, 0.64, 1.0)
BLACK = (0.06, 0.06, 0.07, 1.0)


def _banana() -> tuple[Part, ...]:
    # An arc of capsules lying flat, its chord along x and centred on the bounding box, with
    # brown tips; the long axis (the chord) is also the mask's principal axis by symmetry.
    radius, span, n = 0.11, math.radians(100), 8
    y_mid = radius * (math.cos(span / 2) - 1) / 2

    def arc(a: float) -> np.ndarray:
        return np.array([radius * math.sin(a), radius * math.cos(a) - radius - y_mid, 0.0])

    parts = []
    angles = np.linspace(-span / 2, span / 2, n + 1)
    for a0, a1 in zip(angles[:-1], angles[1:]):
        p0, p1 = arc(a0), arc(a1)
        c, seg = (p0 + p1) / 2, p1 - p0
        orn = p.getQuaternionFromEuler((0.0, math.pi / 2, math.atan2(seg[1], seg[0])))
        parts.append(Part("capsule", (0.017, float(np.linalg.norm(seg))),
                          tuple(float(v) for v in c), orn, YELLOW))
    for a in (-span / 2, span / 2):
        tip = arc(a) + 0.012 * np.array([math.copysign(math.cos(a), a), -abs(math.sin(a)), 0.0])
        parts.append(Part("capsule", (0.008, 0.012), tuple(float(v) for v in tip),
                          p.getQuaternionFromEuler((0.0, math.pi / 2, -a)), BROWN))
    return tuple(parts)


def _catalogue() -> dict[str, ObjectSpec]:
    specs = [
        ObjectSpec("banana", _banana(), mass=0.15, friction=0.9, half_length=0.095),
        ObjectSpec("orange", (Part("sphere", (0.037,), rgba=(1.0, 0.52, 0.04, 1.0)),),
                   mass=0.18, round=True, half_length=0.037, rolling_friction=0.01),
        ObjectSpec("red_bottle", (
            _cyl_x(0.033, 0.15, -0.02, RED),
            _cyl_x(0.022, 0.03, 0.07, RED),
            _cyl_x(0.015, 0.025, 0.095, WHITE),
        ), mass=0.35, friction=0.9, half_length=0.1075, center=(0.0125, 0, 0),
            rolling_friction=0.01),
        ObjectSpec("blue_mug", (
            Part("cylinder", (0.04, 0.095), (0, 0, 0.0475), rgba=BLUE),
            Part("box", (0.007, 0.006, 0.03), (0.052, 0, 0.05), rgba=BLUE),
            Part("box", (0.008, 0.006, 0.005), (0.044, 0, 0.078), rgba=BLUE),
            Part("box", (0.008, 0.006, 0.005), (0.044, 0, 0.022), rgba=BLUE),
        ), mass=0.3, round=True, half_length=0.05),
        ObjectSpec("red_tool", (
            _cyl_x(0.016, 0.10, -0.055, RED),
            _cyl_x(0.009, 0.012, 0.001, STEEL),
            _cyl_x(0.004, 0.10, 0.057, STEEL, z=-0.012),
            Part("box", (0.006, 0.0055, 0.0012), (0.11, 0, -0.012), rgba=STEEL),
        ), mass=0.12, friction=0.9, half_length=0.11, grayscale=True, center=(0.005, 0, 0)),
        ObjectSpec("pen", (
            _cyl_x(0.0055, 0.12, 0.0, (0.12, 0.18, 0.60, 1.0)),
            _cyl_x(0.0045, 0.02, 0.07, BLACK),
        ), mass=0.015, half_length=0.08, center=(0.01, 0, 0)),
        ObjectSpec("spoon", (
            Part("box", (0.06, 0.006, 0.0018), (-0.03, 0, 0), rgba=STEEL),
            Part("cylinder", (0.02, 0.006), (0.045, 0, 0), rgba=STEEL),
            Part("box", (0.012, 0.014, 0.003), (0.03, 0, 0), rgba=STEEL),
        ), mass=0.03, half_length=0.0825, grayscale=True, center=(-0.0075, 0, 0)),
        ObjectSpec("scissors", (
            Part("cylinder", (0.018, 0.008), (-0.055, 0.018, 0), rgba=(1.0, 0.45, 0.05, 1.0)),
            Part("cylinder", (0.018, 0.008), (-0.055, -0.018, 0), rgba=(1.0, 0.45, 0.05, 1.0)),
            Part("box", (0.05, 0.007, 0.002), (0.02, 0.004, 0), rgba=STEEL),
            Part("box", (0.05, 0.007, 0.002), (0.02, -0.004, 0), rgba=STEEL),
        ), mass=0.06, half_length=0.0865, grayscale=True, center=(-0.0035, 0, 0)),
        ObjectSpec("phone", (
            Part("box", (0.073, 0.036, 0.004), rgba=BLACK),
            Part("box", (0.066, 0.032, 0.0005), (0, 0, 0.0042), rgba=(0.15, 0.17, 0.2, 1.0)),
        ), mass=0.17, half_length=0.073, grayscale=True),
        ObjectSpec("box", (Part("box", (0.08, 0.05, 0.03), rgba=(0.66, 0.49, 0.30, 1.0)),),
                   mass=0.2, half_length=0.08),
        ObjectSpec("can", (
            Part("cylinder", (0.033, 0.11), (0, 0, 0.055), rgba=(0.85, 0.1, 0.12, 1.0)),
            Part("cylinder", (0.030, 0.006), (0, 0, 0.113), rgba=STEEL),
        ), mass=0.35, round=True, half_length=0.033),
        ObjectSpec("toothbrush", (
            Part("box", (0.085, 0.0065, 0.005), rgba=(0.15, 0.6, 0.9, 1.0)),
            Part("box", (0.013, 0.0055, 0.006), (0.068, 0, 0.011), rgba=WHITE),
        ), mass=0.02, half_length=0.085),
        ObjectSpec("remote", (
            Part("box", (0.09, 0.024, 0.011), rgba=(0.1, 0.1, 0.11, 1.0)),
            Part("box", (0.006, 0.006, 0.0015), (0.07, 0, 0.012), rgba=(0.8, 0.1, 0.1, 1.0)),
            Part("box", (0.03, 0.014, 0.0015), (0.0, 0, 0.012), rgba=(0.45, 0.45, 0.47, 1.0)),
        ), mass=0.12, half_length=0.09, grayscale=True),
        ObjectSpec("apple", (
            Part("sphere", (0.038,), rgba=(0.72, 0.08, 0.10, 1.0)),
            Part("cylinder", (0.003, 0.015), (0, 0, 0.041), rgba=BROWN),
        ), mass=0.2, round=True, half_length=0.038, rolling_friction=0.01),
        ObjectSpec("cup", (Part("cylinder", (0.04, 0.09), (0, 0, 0.045), rgba=WHITE),),
                   mass=0.05, round=True, half_length=0.04, grayscale=True),
        ObjectSpec("sponge", (
            Part("box", (0.05, 0.035, 0.012), rgba=(0.98, 0.85, 0.2, 1.0)),
            Part("box", (0.05, 0.035, 0.004), (0, 0, 0.016), rgba=(0.1, 0.55, 0.2, 1.0)),
        ), mass=0.02, half_length=0.05),
        ObjectSpec("marker", (
            _cyl_x(0.009, 0.10, -0.015, WHITE),
            _cyl_x(0.0095, 0.03, 0.05, (0.05, 0.55, 0.15, 1.0)),
        ), mass=0.02, half_length=0.065, grayscale=True),
    ] + _more_objects()
    return {spec.name: spec for spec in specs}


def _more_objects() -> list[ObjectSpec]:
    """The last nine of the paper's 26: cutlery, a stapler, cases, a standing bottle, a roll."""
    navy, orange, green = (0.10, 0.15, 0.38, 1.0), (0.95, 0.45, 0.05, 1.0), (0.15, 0.55, 0.15, 1.0)
    return [
        ObjectSpec("fork", (
            Part("box", (0.055, 0.0055, 0.0015), (-0.035, 0, 0), rgba=STEEL),
            Part("box", (0.022, 0.012, 0.0015), (0.04, 0, 0), rgba=STEEL),
        ), mass=0.04, half_length=0.09, grayscale=True, center=(-0.0025, 0, 0)),
        ObjectSpec("knife", (
            Part("box", (0.05, 0.009, 0.006), (-0.05, 0, 0), rgba=BLACK),
            Part("box", (0.06, 0.01, 0.0012), (0.06, 0, -0.0048), rgba=STEEL),
        ), mass=0.06, half_length=0.11, grayscale=True, center=(0.01, 0, 0)),
        ObjectSpec("stapler", (
            Part("box", (0.075, 0.018, 0.006), rgba=(0.35, 0.35, 0.37, 1.0)),
            Part("box", (0.068, 0.015, 0.009), (0.004, 0, 0.015), rgba=BLACK),
        ), mass=0.25, half_length=0.075, grayscale=True),
        ObjectSpec("glasses_case", (Part("box", (0.078, 0.03, 0.02), rgba=navy),),
                   mass=0.08, half_length=0.078),
        ObjectSpec("water_bottle", (
            Part("cylinder", (0.034, 0.19), (0, 0, 0.095), rgba=(0.30, 0.62, 0.92, 1.0)),
            Part("cylinder", (0.016, 0.02), (0, 0, 0.20), rgba=WHITE),
        ), mass=0.5, round=True, axis=(0.0, 0.0, 1.0), half_length=0.105, center=(0, 0, 0.105)),
        ObjectSpec("tape_roll", (
            Part("cylinder", (0.045, 0.025), (0, 0, 0.0125), rgba=(0.86, 0.80, 0.62, 1.0)),
            Part("cylinder", (0.03, 0.002), (0, 0, 0.025), rgba=(0.55, 0.40, 0.25, 1.0)),
        ), mass=0.1, round=True, half_length=0.045),
        ObjectSpec("wallet", (Part("box", (0.06, 0.04, 0.01), rgba=(0.40, 0.22, 0.10, 1.0)),),
                   mass=0.1, half_length=0.06),
        ObjectSpec("carrot", (
            Part("capsule", (0.015, 0.11), (0, 0, 0), _ALONG_X, orange),
            Part("capsule", (0.009, 0.03), (-0.085, 0, 0.002), _ALONG_X, orange),
            Part("box", (0.02, 0.008, 0.004), (0.088, 0, 0), rgba=green),
        ), mass=0.07, half_length=0.11),
        ObjectSpec("glue_stick", (
            _cyl_x(0.012, 0.07, -0.015, WHITE),
            _cyl_x(0.0125, 0.03, 0.035, orange),
        ), mass=0.03, half_length=0.055, grayscale=True),
    ]


OBJECTS: dict[str, ObjectSpec] = _catalogue()
#: The object names, the paper's five simulated ones first.
OBJECT_NAMES: tuple[str, ...] = tuple(OBJECTS)
#: The paper's five simulated objects.
PAPER_SIM_OBJECTS: tuple[str, ...] = ("banana", "orange", "red_bottle", "blue_mug", "red_tool")


def get_object(name: str) -> ObjectSpec:
    """Return the spec of object ``name``; ValueError listing :data:`OBJECT_NAMES` otherwise."""
    return OBJECTS[require_name("object", name, OBJECT_NAMES)]


def sphere_mesh_file(radius: float = 1.0) -> str:
    """A smooth UV sphere OBJ of ``radius`` (m) (PyBullet's own sphere visual is a coarse polyhedron).

    One file per radius, scaled in the file: the EGL renderer keeps the first graphics shape made
    from a file name and draws every later body made from it at that first scale (an orange
    after an apple came out at the apple's size; TinyRenderer keeps each scale), so a shared
    unit sphere with ``meshScale`` would make a frame depend on what the process drew before.
    """
    r = float(radius)
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"sphere radius must be a positive number of metres, got {radius!r}")
    path = cache_dir() / f"sphere_v2_r{r:.6f}.obj"
    if not path.exists():
        rows, cols = 24, 48
        lines = []
        for i in range(rows + 1):
            theta = math.pi * i / rows
            for j in range(cols):
                phi = 2 * math.pi * j / cols
                x, y, z = math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)
                lines.append(f"v {r * x:.7f} {r * y:.7f} {r * z:.7f}\nvn {x:.5f} {y:.5f} {z:.5f}")
        for i in range(rows):
            for j in range(cols):
                a, b = i * cols + j + 1, i * cols + (j + 1) % cols + 1
                c, d = a + cols, b + cols
                lines.append(f"f {a}//{a} {c}//{c} {d}//{d}\nf {a}//{a} {d}//{d} {b}//{b}")
        tmp = path.with_name(f".{path.stem}.{os.getpid()}.obj")
        tmp.write_text("\n".join(lines) + "\n")
        os.replace(tmp, path)
    return str(path)


def _shape_kwargs(parts: tuple[Part, ...], visual: bool = False) -> dict:
    kinds = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE,
             "capsule": p.GEOM_CAPSULE}
    radii, halves, lengths = [], [], []
    for part in parts:
        radii.append(part.size[0] if part.shape != "box" else 0.0)
        halves.append(list(part.size) if part.shape == "box" else [0.0, 0.0, 0.0])
        lengths.append(part.size[1] if part.shape in ("cylinder", "capsule") else 0.0)
    kw = {"shapeTypes": [kinds[part.shape] for part in parts], "radii": radii,
          "halfExtents": halves, "lengths": lengths}
    if visual:
        kw["fileNames"] = [sphere_mesh_file(part.size[0]) if part.shape == "sphere" else ""
                           for part in parts]
        kw["meshScales"] = [[1, 1, 1] for _ in parts]
        kw["shapeTypes"] = [p.GEOM_MESH if part.shape == "sphere" else t
                            for part, t in zip(parts, kw["shapeTypes"])]
    return kw


def spawn_object(bullet: BulletClient, spec: ObjectSpec, xy: tuple[float, float], yaw: float,
                 surface_z: float) -> int:
    """Create ``spec`` as one rigid body resting on the surface at ``surface_z``.

    Args:
        bullet: the simulation's PyBullet client (``pybullet_utils.bullet_client.BulletClient``).
        spec: the object.
        xy: world position of the object frame's origin on the surface (m).
        yaw: rotation about the world z axis (rad).
        surface_z: height of the supporting surface (m).

    Returns:
        The PyBullet body id.
    """
    parts = spec.parts
    kwargs = _shape_kwargs(parts)
    # Shapes are placed relative to the centre of mass so the body's inertial frame sits there.
    com = np.array(spec.center)
    positions = [list(np.array(part.pos) - com) for part in parts]
    orns = [list(part.orn) for part in parts]
    col = bullet.createCollisionShapeArray(collisionFramePositions=positions,
                                           collisionFrameOrientations=orns, **kwargs)
    vis = bullet.createVisualShapeArray(visualFramePositions=positions,
                                        visualFrameOrientations=orns,
                                        rgbaColors=[list(part.rgba) for part in parts],
                                        **_shape_kwargs(parts, visual=True))
    quat = bullet.getQuaternionFromEuler((0.0, 0.0, yaw))
    rot = np.array(bullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
    origin = np.array([xy[0], xy[1], surface_z + spec.rest_height() + 0.0005])
    body = bullet.createMultiBody(baseMass=spec.mass, baseCollisionShapeIndex=col,
                                  baseVisualShapeIndex=vis, basePosition=list(origin + rot @ com),
                                  baseOrientation=quat)
    bullet.changeDynamics(body, -1, lateralFriction=spec.friction,
                          rollingFriction=spec.rolling_friction,
                          spinningFriction=spec.spinning_friction)
    return body


def object_frame_pose(bullet: BulletClient, body: int,
                      spec: ObjectSpec) -> tuple[np.ndarray, np.ndarray]:
    """World pose (position, 3x3 rotation) of the object's own frame (not its centre of mass)."""
    pos, quat = bullet.getBasePositionAndOrientation(body)
    rot = np.array(bullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
    return np.array(pos) - rot @ np.array(spec.center), rot


def long_axis_endpoints(bullet: BulletClient, body: int, spec: ObjectSpec) -> np.ndarray:
    """The two world points (2x3) at the ends of the object's long axis, through its centre."""
    origin, rot = object_frame_pose(bullet, body, spec)
    mid = origin + rot @ np.array(spec.center)
    axis = rot @ np.array(spec.axis)
    return np.stack([mid - axis * spec.half_length, mid + axis * spec.half_length])
