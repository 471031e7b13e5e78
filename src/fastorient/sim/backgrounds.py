"""The paper's five table backgrounds, made by the project: textures from numpy, boxes for clutter.

Names: ``beige`` (a beige wooden table), ``white`` (white surface and backdrop), ``dark`` (dark
cloth and backdrop), ``desk`` (a grey office desk with a black keyboard, mouse and mat, notebook
and monitor), ``open_lab`` (a lab bench with clutter of many colours). :func:`build_background`
creates the table (a textured top, legs), the floor, a back wall and the items in one PyBullet
client (the world's ``BulletClient``); items are static and placed from the seed away from the
object and from the approach corridor, so that they are seen but never touch the target.

Textures are generated once (deterministic, so every run sees the same surface) and cached as
PNG files under ``$XDG_CACHE_HOME/fastorient`` (or the temp dir), then loaded with
``p.loadTexture``. They go on a mesh quad (an OBJ with texture coordinates written next to them)
because PyBullet's TinyRenderer draws textures on meshes only, not on its box primitive.
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from fastorient.sim.bullet import BulletClient, pybullet as p

from fastorient.sim.names import require_name

BACKGROUND_NAMES: tuple[str, ...] = ("beige", "white", "dark", "desk", "open_lab")
_TEXTURE_VERSION = 2
_TEXTURE_PX = 1024


@dataclass(frozen=True)
class Table:
    """The table's geometry in the world (m)."""

    top_z: float = 0.74
    x_range: tuple[float, float] = (-0.35, 1.45)
    y_range: tuple[float, float] = (-0.8, 0.8)
    thickness: float = 0.04


@dataclass(frozen=True)
class _Look:
    wall_rgba: tuple[float, float, float, float]
    floor_rgba: tuple[float, float, float, float]


_LOOKS = {
    "beige": _Look((0.86, 0.85, 0.82, 1), (0.42, 0.42, 0.44, 1)),
    "white": _Look((0.95, 0.95, 0.95, 1), (0.80, 0.80, 0.80, 1)),
    "dark": _Look((0.12, 0.12, 0.13, 1), (0.20, 0.20, 0.21, 1)),
    "desk": _Look((0.83, 0.84, 0.86, 1), (0.35, 0.33, 0.32, 1)),
    "open_lab": _Look((0.80, 0.82, 0.84, 1), (0.45, 0.46, 0.48, 1)),
}


def cache_dir() -> Path:
    """The folder for generated textures and meshes (created on demand)."""
    base = os.environ.get("XDG_CACHE_HOME")
    root = Path(base) / "fastorient" if base else Path(tempfile.gettempdir()) / f"fastorient-{os.getuid()}"
    root.mkdir(parents=True, exist_ok=True)
    return root


def _write_atomic(path: Path, write) -> Path:
    # Parallel test processes may generate the same file: write aside, then rename.
    if path.exists():
        return path
    tmp = path.with_name(f".{path.stem}.{os.getpid()}{path.suffix}")
    write(tmp)
    os.replace(tmp, path)
    return path


def _smooth_noise(rng: np.random.Generator, size: int, cells: int) -> np.ndarray:
    """Noise in [-1, 1] with features about size/cells pixels large."""
    small = rng.uniform(-1, 1, (cells, cells)).astype(np.float32)
    return cv2.resize(small, (size, size), interpolation=cv2.INTER_CUBIC)


def surface_texture(name: str) -> np.ndarray:
    """The RGB uint8 texture of background ``name``'s table surface (deterministic)."""
    require_name("background", name, BACKGROUND_NAMES)
    n = _TEXTURE_PX
    rng = np.random.default_rng(BACKGROUND_NAMES.index(name) + 17)
    fine = rng.normal(0, 1, (n, n)).astype(np.float32)
    if name == "beige":
        # Light wood: grain lines bent by low-frequency noise, plus a little speckle.
        rows = np.arange(n, dtype=np.float32)[:, None]
        grain = np.sin(2 * np.pi * (rows / 9.0 + 0.8 * _smooth_noise(rng, n, 5)))
        shade = 3 * grain + 4 * _smooth_noise(rng, n, 24) + 2.0 * fine
        base = np.array([214, 190, 150], np.float32)
        img = base + shade[..., None] * np.array([1.0, 0.95, 0.85], np.float32)
    elif name == "white":
        img = np.array([236, 236, 232], np.float32) + (3 * _smooth_noise(rng, n, 12) + 1.5 * fine)[..., None]
    elif name == "dark":
        # Dark cloth: fine weave noise.
        weave = 4 * np.sin(np.arange(n, dtype=np.float32) * 2.1)[None, :] * np.sin(
            np.arange(n, dtype=np.float32) * 2.1)[:, None]
        img = np.array([40, 40, 45], np.float32) + (weave + 4 * fine)[..., None]
    elif name == "desk":
        img = np.array([176, 174, 168], np.float32) + (4 * _smooth_noise(rng, n, 40) + 3 * fine)[..., None]
    else:  # open_lab: blue-grey bench top with speckle
        img = np.array([150, 160, 170], np.float32) + (6 * _smooth_noise(rng, n, 30) + 4 * fine)[..., None]
    return np.clip(img, 0, 255).astype(np.uint8)


def texture_file(name: str) -> Path:
    """The cached PNG of :func:`surface_texture` (generated on first use)."""
    path = cache_dir() / f"surface_{name}_v{_TEXTURE_VERSION}.png"
    return _write_atomic(path, lambda tmp: cv2.imwrite(str(tmp), cv2.cvtColor(surface_texture(name),
                                                                              cv2.COLOR_RGB2BGR)))


def quad_mesh_file(name: str = "quad") -> Path:
    """A unit square OBJ (z up, texture coordinates 0..1) for textured surfaces.

    One file per background: renderers share the graphics shape (and so its texture) between
    bodies made from the same mesh file, and the last texture set would show on every table.
    """
    text = (f"# {name}\nv -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")
    return _write_atomic(cache_dir() / f"quad_{name}_v1.obj", lambda tmp: tmp.write_text(text))


def _static_box(bullet, half, pos, rgba, yaw=0.0, collide=True) -> int:
    vis = bullet.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba,
                                   specularColor=[0.1, 0.1, 0.1])
    col = bullet.createCollisionShape(p.GEOM_BOX, halfExtents=half) if collide else -1
    return bullet.createMultiBody(0, col, vis, pos, bullet.getQuaternionFromEuler((0, 0, yaw)))


def _static_cylinder(bullet, radius, length, pos, rgba) -> int:
    vis = bullet.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=length, rgbaColor=rgba,
                                   specularColor=[0.1, 0.1, 0.1])
    col = bullet.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=length)
    return bullet.createMultiBody(0, col, vis, pos)


def table_top(bullet: BulletClient, name: str, table: Table = Table()) -> int:
    """Create the textured table top of background ``name`` (a static body).

    With the EGL plugin, a texture loaded after any body has been removed is not drawn, and
    stale textures survive resetSimulation; so the world creates all five tops when it starts
    and parks the unused ones out of sight instead of removing them.
    """
    require_name("background", name, BACKGROUND_NAMES)
    x0, x1 = table.x_range
    y0, y1 = table.y_range
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    sx, sy = x1 - x0, y1 - y0
    # The top: a collision box whose upper face is the surface, and the textured quad on it.
    col = bullet.createCollisionShape(p.GEOM_BOX,
                                      halfExtents=[sx / 2, sy / 2, table.thickness / 2])
    vis = bullet.createVisualShape(p.GEOM_MESH, fileName=str(quad_mesh_file(name)),
                                   meshScale=[sx, sy, 1],
                                   visualFramePosition=[0, 0, table.thickness / 2])
    top = bullet.createMultiBody(0, col, vis, [cx, cy, table.top_z - table.thickness / 2])
    tex = bullet.loadTexture(str(texture_file(name)))
    bullet.changeVisualShape(top, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1],
                             specularColor=[0.05, 0.05, 0.05])
    return top


def table_top_position(table: Table = Table()) -> list[float]:
    """Where a table top body of :func:`table_top` belongs when in use."""
    return [sum(table.x_range) / 2, sum(table.y_range) / 2, table.top_z - table.thickness / 2]


def _table_frame(bullet: BulletClient, name: str, table: Table) -> list[int]:
    x0, x1 = table.x_range
    y0, y1 = table.y_range
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    sx, sy = x1 - x0, y1 - y0
    ids = []
    edge = (0.55, 0.52, 0.48, 1) if name != "dark" else (0.1, 0.1, 0.1, 1)
    ids.append(_static_box(bullet, [sx / 2, sy / 2, table.thickness / 2 - 0.001],
                           [cx, cy, table.top_z - table.thickness / 2 - 0.0015], edge, collide=False))
    for lx in (x0 + 0.06, x1 - 0.06):
        for ly in (y0 + 0.06, y1 - 0.06):
            ids.append(_static_box(bullet, [0.03, 0.03, (table.top_z - table.thickness) / 2],
                                   [lx, ly, (table.top_z - table.thickness) / 2],
                                   (0.3, 0.3, 0.32, 1), collide=False))
    return ids


#: The room's walls: their planes (x0, x1, y0, y1 in m). Every camera is inside them, so the
#: floor ends at their outer faces: what lies beyond a wall is never seen, but it would still be
#: drawn into the renderer's shadow map on every frame (an 8 m floor: about 6 ms a frame with
#: EGL on llvmpipe). The walls keep their length: their shading depends on it.
ROOM = (-1.3, 2.3, -2.6, 1.8)
WALL_HALF_THICKNESS = 0.02


def _room(bullet: BulletClient, name: str, table: Table) -> list[int]:
    look = _LOOKS[name]
    x0, x1, y0, y1 = ROOM
    t = WALL_HALF_THICKNESS
    floor = _static_box(bullet, [(x1 - x0) / 2 + t, (y1 - y0) / 2 + t, 0.01],
                        [(x0 + x1) / 2, (y0 + y1) / 2, -0.01], look.floor_rgba)
    walls = [_static_box(bullet, [t, 3, 1.5], [x1, 0, 1.5], look.wall_rgba, collide=False),
             _static_box(bullet, [t, 3, 1.5], [x0, 0, 1.5], look.wall_rgba, collide=False),
             _static_box(bullet, [2, t, 1.5], [0.5, y1, 1.5], look.wall_rgba, collide=False),
             _static_box(bullet, [2, t, 1.5], [0.5, y0, 1.5], look.wall_rgba, collide=False)]
    return [floor] + walls


def _free(xy, placed, keep_out, min_gap) -> bool:
    return all(math.hypot(xy[0] - q[0], xy[1] - q[1]) >= min_gap for q in placed) and all(
        not f(xy) for f in keep_out)


def _desk_items(bullet: BulletClient, table: Table, obj_xy, rng) -> list[int]:
    ox, oy = obj_xy
    z = table.top_z
    black = (0.05, 0.05, 0.06, 1)
    side = 1 if rng.uniform() < 0.5 else -1
    ids = [
        # keyboard with a few grey keys rows, to one side of the object
        _static_box(bullet, [0.22, 0.07, 0.012], [ox + 0.02, oy + side * 0.25, z + 0.012], black,
                    yaw=rng.uniform(-0.1, 0.1)),
        # mouse mat and mouse on the other side
        _static_box(bullet, [0.11, 0.12, 0.0015], [ox + 0.03, oy - side * 0.30, z + 0.0015],
                    (0.08, 0.08, 0.09, 1)),
        _static_box(bullet, [0.05, 0.03, 0.017], [ox + 0.03, oy - side * 0.30, z + 0.02], black,
                    yaw=rng.uniform(-0.4, 0.4)),
        # a black notebook beyond the object
        _static_box(bullet, [0.075, 0.105, 0.008], [ox + 0.24, oy - side * 0.12, z + 0.008],
                    (0.07, 0.07, 0.08, 1), yaw=rng.uniform(-0.3, 0.3)),
        # monitor: stand, neck, screen, far back
        _static_box(bullet, [0.09, 0.12, 0.006], [ox + 0.50, oy, z + 0.006], black),
        _static_box(bullet, [0.02, 0.03, 0.17], [ox + 0.52, oy, z + 0.18], black),
        _static_box(bullet, [0.012, 0.30, 0.19], [ox + 0.50, oy, z + 0.42], black),
    ]
    return ids


#: Half width (m) of the lane toward the robot that standing clutter keeps clear of.
_CORRIDOR_HALF_WIDTH = 0.12

_CLUTTER_COLOURS = [
    (0.66, 0.49, 0.30, 1), (0.15, 0.35, 0.75, 1), (0.95, 0.95, 0.93, 1), (0.1, 0.6, 0.25, 1),
    (0.85, 0.75, 0.15, 1), (0.55, 0.2, 0.6, 1), (0.2, 0.2, 0.22, 1), (0.9, 0.4, 0.1, 1),
    (0.6, 0.6, 0.62, 1), (0.2, 0.65, 0.7, 1),
]


def _lab_clutter(bullet: BulletClient, table: Table, obj_xy, rng) -> list[int]:
    ox, oy = obj_xy
    z = table.top_z
    ids, placed = [], []
    # Keep the approach corridor (robot side of the object) and the object itself clear.
    keep_out = [lambda q: q[0] < ox + 0.05 and abs(q[1] - oy) < 0.16]

    def in_corridor(xy, radius):
        # The whole footprint of a standing item, not only its centre, must stay out of the
        # gripper's path: the palm and the open fingers are 2 x 9 cm wide (+3 cm margin).
        return xy[0] - radius < ox + 0.05 and abs(xy[1] - oy) < _CORRIDOR_HALF_WIDTH + radius

    tries = 0
    while len(ids) < 9 and tries < 200:
        tries += 1
        r = rng.uniform(0.2, 0.5)
        a = rng.uniform(-math.pi, math.pi)
        xy = (ox + r * math.cos(a), oy + r * math.sin(a))
        if not (table.x_range[0] + 0.1 < xy[0] < table.x_range[1] - 0.1):
            continue
        if not _free(xy, placed + [obj_xy], keep_out, 0.16):
            continue
        colour = _CLUTTER_COLOURS[int(rng.integers(len(_CLUTTER_COLOURS)))]
        kind = rng.uniform()
        if kind < 0.45:
            half = [rng.uniform(0.03, 0.08), rng.uniform(0.03, 0.08), rng.uniform(0.02, 0.08)]
            yaw = rng.uniform(0, math.pi)
            if in_corridor(xy, math.hypot(half[0], half[1])):
                continue
            ids.append(_static_box(bullet, half, [xy[0], xy[1], z + half[2]], colour, yaw=yaw))
        elif kind < 0.7:
            radius, length = rng.uniform(0.025, 0.045), rng.uniform(0.06, 0.22)
            if in_corridor(xy, radius):
                continue
            ids.append(_static_cylinder(bullet, radius, length, [xy[0], xy[1], z + length / 2],
                                        colour))
        else:  # flat things: papers, folders (the fingers pass over them)
            half = [rng.uniform(0.08, 0.14), rng.uniform(0.06, 0.1), 0.002]
            ids.append(_static_box(bullet, half, [xy[0], xy[1], z + 0.002], colour,
                                   yaw=rng.uniform(0, math.pi)))
        placed.append(xy)
    # A shelf with boxes at the back, seen in lateral views.
    ids.append(_static_box(bullet, [0.12, 0.35, 0.22], [table.x_range[1] - 0.15, oy + 0.35, z + 0.22],
                           (0.55, 0.55, 0.58, 1)))
    ids.append(_static_box(bullet, [0.08, 0.1, 0.06], [table.x_range[1] - 0.15, oy + 0.45, z + 0.5],
                           (0.15, 0.35, 0.75, 1)))
    return ids


def build_background(bullet: BulletClient, name: str, object_xy: tuple[float, float],
                     seed: int = 0, table: Table = Table()) -> list[int]:
    """Create background ``name`` (except the table top) around ``object_xy``; return the ids.

    Args:
        bullet: the simulation's PyBullet client (``pybullet_utils.bullet_client.BulletClient``).
        name: one of :data:`BACKGROUND_NAMES` (ValueError otherwise).
        object_xy: where the target object will be (items keep away from it).
        seed: places the items of ``desk`` and ``open_lab``.
        table: the table geometry.
    """
    require_name("background", name, BACKGROUND_NAMES)
    rng = np.random.default_rng(seed + 1000)
    ids = _table_frame(bullet, name, table) + _room(bullet, name, table)
    if name == "desk":
        ids += _desk_items(bullet, table, object_xy, rng)
    elif name == "open_lab":
        ids += _lab_clutter(bullet, table, object_xy, rng)
    return ids
