"""The gaze user's side of the scene: AprilTag markers at the table surface's corners, the user's
head (scene) camera at the seat, and more objects on the table.

The layout (:class:`GazeLayout`, one home for these numbers): the user sits at the table's long
side (world -y), facing +y, with the robot on the table to the user's left. The tracked surface
is a rectangle on the table in front of the robot; seen from the seat its bottom edge is the
near one and its x runs to the user's right (world +x). Its corners in Pupil's order
(bottom-left, bottom-right, top-right, top-left) are :meth:`GazeLayout.surface_corners`, which
config/gaze.yaml repeats as gaze_node's ``surface_corners``. One tag36h11 marker lies flat in
each corner, inside the surface, its black square's outer corner on the surface's corner and its
top toward the surface's top (ids 0-3 at bottom-left, bottom-right, top-right, top-left): as a
user sets up Pupil's Surface Tracker with printed markers. The markers are built of flat black
boxes on a white square (no textures, so they survive scene resets with either renderer) and
have no collision shape.

The head camera is Pupil Core's scene camera: 1920x1080 with a 90 degree horizontal field of
view, at the user's eye (0.62 m above the table), looking at the surface's centre. The markers
are well away from where objects go (x 0.58-0.98, |y| <= 0.2), so that the wrist camera above
an object does not take a marker for it.

Extra objects (``"pen 0.70 0.20 0.5; box 0.85 -0.2 0"``: name, x, y [m, world], yaw [rad]) are
spawned like the target, after it, and are real rigid bodies the gripper can take.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from fastorient.sim.bullet import pybullet as p
from fastorient.sim.camera import WristCamera
from fastorient.sim.objects import get_object, long_axis_endpoints, object_frame_pose, spawn_object
from fastorient.sim.scene import TABLE

MARKER_DICTIONARY = cv2.aruco.DICT_APRILTAG_36h11
#: Marker ids at the surface's bottom-left, bottom-right, top-right, top-left corners.
MARKER_IDS = (0, 1, 2, 3)


@dataclass(frozen=True)
class GazeLayout:
    """Where the surface, its markers and the user's head are (world frame, m)."""

    surface_x: tuple = (0.30, 1.26)
    surface_y: tuple = (-0.48, 0.48)
    marker_size: float = 0.15
    eye: tuple = (0.78, -0.95, TABLE.top_z + 0.62)
    look_at: tuple = (0.78, 0.0, TABLE.top_z)
    width: int = 1920
    height: int = 1080
    horizontal_fov_deg: float = 90.0

    def surface_corners(self) -> np.ndarray:
        """4x3: bottom-left, bottom-right, top-right, top-left (as seen from the seat)."""
        (x0, x1), (y0, y1), z = self.surface_x, self.surface_y, TABLE.top_z
        return np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], dtype=float)

    def surface_size(self) -> tuple[float, float]:
        return self.surface_x[1] - self.surface_x[0], self.surface_y[1] - self.surface_y[0]

    def marker_squares(self) -> dict:
        """id -> (x0, y0) of the marker's black square's lower-left corner in surface metres."""
        w, h = self.surface_size()
        s = self.marker_size
        return {MARKER_IDS[0]: (0.0, 0.0), MARKER_IDS[1]: (w - s, 0.0),
                MARKER_IDS[2]: (w - s, h - s), MARKER_IDS[3]: (0.0, h - s)}

    def marker_corners(self) -> dict:
        """id -> 4x2 surface coordinates of the marker's corners in the order OpenCV detects
        them (the marker image's top-left, top-right, bottom-right, bottom-left)."""
        w, h = self.surface_size()
        s = self.marker_size
        out = {}
        for mid, (x0, y0) in self.marker_squares().items():
            pts = np.array([[x0, y0 + s], [x0 + s, y0 + s], [x0 + s, y0], [x0, y0]])
            out[mid] = pts / np.array([w, h])
        return out


def marker_cells(marker_id: int) -> np.ndarray:
    """The tag's 8x8 cells (True = black), row 0 at the top of the marker image."""
    dictionary = cv2.aruco.getPredefinedDictionary(MARKER_DICTIONARY)
    img = cv2.aruco.generateImageMarker(dictionary, int(marker_id), 8, borderBits=1)
    return img < 128


def add_markers(bullet, layout: GazeLayout = GazeLayout()) -> list[int]:
    """Lay the four markers on the table (static, visual only); returns their body ids."""
    corners = layout.surface_corners()
    origin = corners[0]
    ids = []
    cell = layout.marker_size / 8
    z = TABLE.top_z
    for mid, (mx, my) in layout.marker_squares().items():
        cells = marker_cells(mid)
        centre = origin + np.array([mx + layout.marker_size / 2, my + layout.marker_size / 2, 0.0])
        shapes, positions = [], []
        # the white square: the marker plus one cell of quiet zone around it
        half = layout.marker_size / 2 + cell
        shapes.append(([half, half, 0.0004], (0.97, 0.97, 0.97, 1)))
        positions.append([0.0, 0.0, 0.0004])
        for row in range(8):
            col = 0
            while col < 8:
                if not cells[row, col]:
                    col += 1
                    continue
                end = col
                while end < 8 and cells[row, end]:
                    end += 1
                # image column -> surface x, image row (down) -> surface -y
                x = (col + end) / 2 * cell - layout.marker_size / 2
                y = layout.marker_size / 2 - (row + 0.5) * cell
                shapes.append(([(end - col) * cell / 2, cell / 2, 0.0004], (0.02, 0.02, 0.02, 1)))
                positions.append([x, y, 0.0012])
                col = end
        # PyBullet crashes on a visual shape array of more than 16 coloured shapes: chunks of 16.
        for k in range(0, len(shapes), 16):
            chunk, where = shapes[k:k + 16], positions[k:k + 16]
            n = len(chunk)
            vis = bullet.createVisualShapeArray(
                shapeTypes=[p.GEOM_BOX] * n, halfExtents=[c[0] for c in chunk],
                rgbaColors=[list(c[1]) for c in chunk], visualFramePositions=where)
            ids.append(bullet.createMultiBody(0, -1, vis, [float(centre[0]), float(centre[1]), z]))
    return ids


def look_rotation(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """An optical frame (columns x right, y down, z forward) at ``eye`` looking at ``target``."""
    z = np.asarray(target, float) - np.asarray(eye, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, float))
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


class HeadCamera:
    """The user's scene camera (Pupil Core's world camera) at the seat."""

    def __init__(self, bullet, layout: GazeLayout = GazeLayout(), renderer: int = p.ER_TINY_RENDERER):
        w, h = layout.width, layout.height
        fx = w / 2 / math.tan(math.radians(layout.horizontal_fov_deg) / 2)
        diagonal = math.degrees(2 * math.atan(math.hypot(w, h) / 2 / fx))
        self.camera = WristCamera(bullet, w, h, diagonal, near=0.05, far=8.0, renderer=renderer)
        self.position = np.asarray(layout.eye, float)
        self.rotation = look_rotation(layout.eye, layout.look_at)
        self.K = self.camera.intrinsics()
        self.width, self.height = w, h

    def render(self) -> np.ndarray:
        """The scene image (RGB uint8)."""
        return self.camera.render(self.position, self.rotation, segmentation=False)[0]

    def to_eye(self, points_world) -> np.ndarray:
        """World points (N, 3) in the camera's (the eye's) frame."""
        return (np.atleast_2d(np.asarray(points_world, float)) - self.position) @ self.rotation

    def pixels(self, directions_eye) -> np.ndarray:
        """Directions (N, 3) in the eye's frame -> pixels (N, 2); NaN behind the camera."""
        d = np.atleast_2d(np.asarray(directions_eye, float))
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.column_stack([self.K[0, 0] * d[:, 0] / d[:, 2] + self.K[0, 2],
                                  self.K[1, 1] * d[:, 1] / d[:, 2] + self.K[1, 2]])
        uv[d[:, 2] <= 1e-6] = np.nan
        return uv


@dataclass(frozen=True)
class ExtraObject:
    """One more object on the table: name, world x, y (m), yaw (rad)."""

    name: str
    x: float
    y: float
    yaw: float = 0.0


def parse_extra_objects(text: str) -> list[ExtraObject]:
    """``"pen 0.70 0.20 0.5; box 0.85 -0.2"`` -> ExtraObjects (yaw 0 when not given).

    Raises:
        ValueError: a bad entry, an unknown object, or a place off the table.
    """
    out = []
    for entry in (e.strip() for e in str(text).replace("\n", ";").split(";")):
        if not entry:
            continue
        parts = entry.split()
        if len(parts) not in (3, 4):
            raise ValueError(f"extra object {entry!r} must be 'name x y [yaw]'")
        get_object(parts[0])
        try:
            x, y, *yaw = (float(v) for v in parts[1:])
        except ValueError:
            raise ValueError(f"extra object {entry!r}: x, y and yaw must be numbers") from None
        if not all(math.isfinite(v) for v in [x, y] + yaw):
            raise ValueError(f"extra object {entry!r}: values must be finite")
        if not (TABLE.x_range[0] + 0.05 < x < TABLE.x_range[1] - 0.05
                and TABLE.y_range[0] + 0.05 < y < TABLE.y_range[1] - 0.05):
            raise ValueError(f"extra object {entry!r} is not on the table")
        out.append(ExtraObject(parts[0], x, y, yaw[0] if yaw else 0.0))
    return out


def _top_area(part) -> float:
    """A part's area seen from above (m^2; lying cylinders and capsules as rectangles)."""
    if part.shape == "box":
        return 4 * part.size[0] * part.size[1]
    if part.shape == "sphere":
        return math.pi * part.size[0] ** 2
    radius, length = part.size
    axis_z = abs(np.array(p.getMatrixFromQuaternion(part.orn)).reshape(3, 3)[2, 2])
    return math.pi * radius ** 2 if axis_z > 0.7 else 2 * radius * length


@dataclass
class TableObject:
    """An object on the table: name, PyBullet body, spec, and where it came to rest (z)."""

    name: str
    body: int
    spec: object
    rest_z: float = 0.0


@dataclass
class GazeScene:
    """What :func:`build_gaze_scene` added to a freshly reset world."""

    objects: list = field(default_factory=list)      # TableObject: the world's target first
    markers: list = field(default_factory=list)
    head: HeadCamera = None
    layout: GazeLayout = GazeLayout()

    def position(self, obj: TableObject) -> np.ndarray:
        return np.array(self.head.camera.bullet.getBasePositionAndOrientation(obj.body)[0])

    def lift(self, obj: TableObject) -> float:
        """How far (m) the object is above where it rested (truth, for scoring)."""
        return float(self.position(obj)[2] - obj.rest_z)

    def points_of_interest(self, obj: TableObject) -> np.ndarray:
        """World points a user looks at on ``obj``: its visual centre (the parts' centre weighted
        by how much of the object each part is, seen from above: where saccades land on a
        shape) and 30% of its half length toward each end from there."""
        b = self.head.camera.bullet
        ends = long_axis_endpoints(b, obj.body, obj.spec)
        origin, rot = object_frame_pose(b, obj.body, obj.spec)
        weights = np.array([_top_area(part) for part in obj.spec.parts])
        local = np.array([part.pos for part in obj.spec.parts])
        centre = origin + rot @ (weights @ local / weights.sum())
        half = 0.3 * (ends[1] - ends[0]) / 2
        return np.stack([centre, centre + half, centre - half])


def build_gaze_scene(world, extras=(), markers: bool = True, layout: GazeLayout = GazeLayout(),
                     settle_steps: int = 60) -> GazeScene:
    """After ``world.reset``: spawn ``extras``, lay the markers, place the head camera.

    The world's own target is ``objects[0]``. The extras settle for ``settle_steps`` physics
    steps (through ``world.step``).
    """
    b = world.bullet
    scene = GazeScene(layout=layout)
    scene.objects.append(TableObject(world.scene.object, world.object_id, world.object_spec))
    for extra in extras:
        spec = get_object(extra.name)
        body = spawn_object(b, spec, (extra.x, extra.y), extra.yaw, TABLE.top_z)
        scene.objects.append(TableObject(extra.name, body, spec))
    if markers:
        scene.markers = add_markers(b, layout)
    if extras:
        world.step(settle_steps)
    for obj in scene.objects:
        obj.rest_z = float(b.getBasePositionAndOrientation(obj.body)[0][2])
    scene.head = HeadCamera(b, layout, world.camera.renderer)
    return scene


__all__ = ["GazeLayout", "GazeScene", "HeadCamera", "ExtraObject", "TableObject", "add_markers",
           "build_gaze_scene", "marker_cells", "parse_extra_objects", "look_rotation",
           "MARKER_IDS", "MARKER_DICTIONARY"]
