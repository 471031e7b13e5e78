"""Carrying FastOrient's image-plane decision onto the table: the top-down pre-grasp pose.

A two-finger grasp of an object lying on a table has to come from above: from a lateral view
(camera 8 cm above the table) the FastOrient rule puts the fingers one above the other, and the
rotated palm would sweep through the table; from an angulated (60 degree) view the fingertips
meet the table before the finger pads reach a low object. So when the wrist camera is tilted,
the supervisor takes the object's image axis and centroid that FastOrient measured, projects them
onto a horizontal plane through the object (the camera's pose and the table height are known to
the arm), and goes to a camera pose straight above the object whose finger closing axis is
perpendicular to that projected axis -- the same grasp the wrist rotation asks for in a top view.

Conventions: camera optical frame z forward, x right (the fingers' closing axis), y down;
rotations are 3x3 world-from-camera matrices; image angles are FastOrient's (counter-clockwise
on screen, radians).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np


def pixel_ray(u: float, v: float, intrinsics, rotation) -> np.ndarray:
    """World direction (unit) of the ray through pixel (u, v)."""
    r = np.array([(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, 1.0])
    r = np.asarray(rotation, dtype=float) @ r
    return r / np.linalg.norm(r)


def intersect_plane_z(origin, direction, z: float) -> Optional[np.ndarray]:
    """The point where the ray meets the horizontal plane at height ``z``; None if it does not."""
    origin = np.asarray(origin, dtype=float)
    direction = np.asarray(direction, dtype=float)
    if abs(direction[2]) < 1e-9:
        return None
    s = (z - origin[2]) / direction[2]
    if s <= 0:
        return None
    return origin + s * direction


def reachable_surface_mask(intrinsics, position, rotation, surface_z: float, max_range: float,
                           step: int = 8) -> np.ndarray:
    """HxW bool: the pixels whose ray meets the support surface within ``max_range`` of the camera.

    An object on the table within the arm's reach shows at least one such pixel (where it meets
    the table, at the latest); a region with none -- above the horizon, or on the table beyond
    the reach -- is background to a grasp however near the image centre it is. The rays are cast
    on a grid of ``step`` pixels and the mask is upsampled (nearest), which is far finer than
    the objects.

    Args:
        intrinsics: :class:`fastorient.control.supervisor.Intrinsics`-like (fx, fy, cx, cy,
            width, height).
        position, rotation: the camera's world pose (optical frame, world-from-camera 3x3).
        surface_z: the surface's height (world, m).
        max_range: horizontal distance limit from the camera (m).
    """
    w, h = int(intrinsics.width), int(intrinsics.height)
    us = np.arange(step / 2.0 - 0.5, w, step)
    vs = np.arange(step / 2.0 - 0.5, h, step)
    uu, vv = np.meshgrid(us, vs)
    rays = np.stack([(uu - intrinsics.cx) / intrinsics.fx, (vv - intrinsics.cy) / intrinsics.fy,
                     np.ones_like(uu)], axis=-1) @ np.asarray(rotation, dtype=float).T
    origin = np.asarray(position, dtype=float)
    dz = rays[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (float(surface_z) - origin[2]) / dz
    hit_xy = rays[..., :2] * s[..., None]
    ok = (dz < 0) & (s > 0) & (np.hypot(hit_xy[..., 0], hit_xy[..., 1]) <= max_range)
    grid = ok.astype(np.uint8)
    full = np.repeat(np.repeat(grid, step, axis=0), step, axis=1)[:h, :w]
    return full.astype(bool)


def tilt_from_vertical(rotation) -> float:
    """Angle (rad) between the optical axis and straight down."""
    z = np.asarray(rotation, dtype=float)[:, 2]
    return math.acos(max(-1.0, min(1.0, -float(z[2]))))


def object_on_table(centroid, depth: float, intrinsics, position, rotation, surface_z: float,
                    min_height: float = 0.01, max_height: float = 0.10) -> Optional[np.ndarray]:
    """The object's centre in the world from its image centroid and a distance estimate.

    The point ``depth`` along the centroid's ray is moved along the same ray to a height between
    ``min_height`` and ``max_height`` above the surface, so that a poor depth cannot put it
    under the table or in the air.
    """
    ray = pixel_ray(centroid[0], centroid[1], intrinsics, rotation)
    point = np.asarray(position, dtype=float) + depth * ray
    height = min(max(point[2] - surface_z, min_height), max_height)
    return intersect_plane_z(position, ray, surface_z + height)


def axis_on_table(centroid, image_angle: float, point, intrinsics, position, rotation,
                  step_px: float = 40.0) -> Optional[np.ndarray]:
    """Unit horizontal world direction of an image axis, projected onto the plane through ``point``.

    Args:
        centroid: (u, v) pixels of the object.
        image_angle: the axis's image angle (FastOrient convention, rad).
        point: a world point on the object (sets the plane's height).
    """
    du, dv = math.cos(image_angle) * step_px, -math.sin(image_angle) * step_px
    z = float(point[2])
    a = intersect_plane_z(position, pixel_ray(centroid[0] - du, centroid[1] - dv, intrinsics, rotation), z)
    b = intersect_plane_z(position, pixel_ray(centroid[0] + du, centroid[1] + dv, intrinsics, rotation), z)
    if a is None or b is None:
        return None
    d = b - a
    d[2] = 0.0
    n = float(np.linalg.norm(d))
    return d / n if n > 1e-9 else None


def top_down_rotation(closing_axis, toward) -> np.ndarray:
    """Camera rotation looking straight down with x along ``closing_axis`` (horizontal).

    Of the two equivalent closing directions (a two-finger grasp is symmetric) the one whose
    image y points toward ``toward`` (a horizontal vector, e.g. to the robot base) is taken,
    as in the top approach, which keeps the wrist in its usual range.
    """
    x = np.array([closing_axis[0], closing_axis[1], 0.0], dtype=float)
    x /= np.linalg.norm(x)
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    if float(np.dot(y[:2], np.asarray(toward, dtype=float)[:2])) < 0:
        x, y = -x, -y
    return np.column_stack([x, y, z])


def top_down_pregrasp(object_point, object_axis, height: float, toward) -> tuple[np.ndarray, np.ndarray]:
    """(camera position, rotation) ``height`` above ``object_point``, fingers across ``object_axis``.

    ``object_axis`` None (a round object) closes the fingers across ``toward``.
    """
    if object_axis is None:
        closing = np.asarray(toward, dtype=float)[:2]
    else:
        closing = np.array([-object_axis[1], object_axis[0]])
    rot = top_down_rotation(closing, toward)
    position = np.asarray(object_point, dtype=float) + np.array([0.0, 0.0, height])
    return position, rot


def centred_on(point, position, rotation) -> tuple[np.ndarray, float]:
    """(camera position, distance): the camera moved across its optical axis onto ``point``.

    The camera keeps its rotation and its distance to ``point`` along the optical axis, which is
    returned: only its image position changes, to the principal point.
    """
    z = np.asarray(rotation, dtype=float)[:, 2]
    pos = np.asarray(position, dtype=float)
    d = np.asarray(point, dtype=float) - pos
    along = float(d @ z)
    return pos + d - along * z, along


def swept_radius(centroid, major_axis: float, intrinsics) -> float:
    """How far from the principal point (px) an object can reach while the view turns about it:
    its centroid's distance plus half its major axis."""
    return float(math.hypot(centroid[0] - intrinsics.cx, centroid[1] - intrinsics.cy)) + 0.5 * float(major_axis)
