"""Objects as plain data (JSON-able dicts), their points, rest heights and footprints.

A part is a dict: ``shape`` ("box" with half extents ``size``; "cylinder" / "capsule" with
``size`` = (radius, length) along the part's z; "sphere" with ``size`` = (radius,); "mesh"
with ``file`` (relative to pybullet_data), per-axis ``scale``, optional ``texture``), ``pos``
and ``orn`` (quaternion x, y, z, w) in the object frame, ``rgba`` and ``spec`` (specular
colour). An object is ``{"name", "source", "material", "parts": [...]}``; a placed object
adds ``pos`` (world, its lowest point on the table z = 0) and ``yaw``.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from fastorient.eval.holdout.sources import mesh_vertices

ALONG_X = (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4))  # part z onto object x
ALONG_Y = (-math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4))  # part z onto object y


def quat_matrix(q) -> np.ndarray:
    """3x3 rotation of a quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def euler_quat(roll: float, pitch: float, yaw: float) -> tuple:
    """Quaternion (x, y, z, w) of fixed-axis roll, pitch, yaw (PyBullet's getQuaternionFromEuler)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def yaw_quat(angle: float) -> tuple:
    """Quaternion of a rotation about z."""
    return (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))


def part(shape, size, pos=(0, 0, 0), orn=(0, 0, 0, 1), rgba=(0.5, 0.5, 0.5, 1),
         spec=(0.1, 0.1, 0.1), **extra) -> dict:
    """A part dict (floats, so it survives JSON)."""
    d = {"shape": shape, "size": [float(v) for v in size], "pos": [float(v) for v in pos],
         "orn": [float(v) for v in orn], "rgba": [float(v) for v in rgba],
         "spec": [float(v) for v in spec]}
    d.update(extra)
    return d


def _local_points(p: dict) -> np.ndarray:
    shape, size = p["shape"], p["size"]
    if shape == "box":
        sx, sy, sz = size
        return np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    if shape == "sphere":
        r = size[0]
        return r * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
                             [.7, .7, 0], [-.7, .7, 0], [.7, -.7, 0], [-.7, -.7, 0]])
    if shape in ("cylinder", "capsule"):
        r, length = size
        t = np.linspace(0, 2 * math.pi, 16, endpoint=False)
        ring = np.column_stack([r * np.cos(t), r * np.sin(t)])
        caps = [np.column_stack([ring, np.full(16, z)]) for z in (-length / 2, length / 2)]
        pts = np.vstack(caps)
        if shape == "capsule":  # the hemispheres: poles and a ring part way up each
            rim = [np.column_stack([0.7 * ring, np.full(16, z)])
                   for z in (-length / 2 - 0.7 * r, length / 2 + 0.7 * r)]
            pts = np.vstack([pts, [[0, 0, -length / 2 - r], [0, 0, length / 2 + r]]] + rim)
        return pts
    if shape == "mesh":
        v = mesh_vertices(p["file"]) * np.asarray(p["scale"])
        return v - mesh_centre(p)
    raise ValueError(f"unknown shape {shape}")


def mesh_centre(p: dict) -> np.ndarray:
    """The scaled bounding-box centre of a mesh part (its ``pos`` puts this point)."""
    v = mesh_vertices(p["file"]) * np.asarray(p["scale"])
    return (v.min(axis=0) + v.max(axis=0)) / 2


def part_points(p: dict) -> np.ndarray:
    """Points (Nx3, object frame) that bound the part (its corners, rims or vertices)."""
    pts = _local_points(p)
    return pts @ quat_matrix(p["orn"]).T + np.asarray(p["pos"])


def object_points(obj: dict) -> np.ndarray:
    """All parts' points in the object frame."""
    return np.vstack([part_points(p) for p in obj["parts"]])


def rest_height(obj: dict) -> float:
    """How high the object frame is above the table when its lowest point touches it."""
    return float(-object_points(obj)[:, 2].min())


def world_points(placed: dict) -> np.ndarray:
    """A placed object's points in the world."""
    rot = quat_matrix(yaw_quat(placed["yaw"]))
    return object_points(placed) @ rot.T + np.asarray(placed["pos"])


def extent(obj: dict) -> tuple[float, float]:
    """(length along x, width along y) of the object's footprint (m)."""
    pts = object_points(obj)
    return float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1]))


def footprint(placed: dict, origin, res: float = 0.001, size: int = 1200) -> np.ndarray:
    """A bool raster (size x size, ``res`` m a cell, centred on ``origin``) of the object's
    footprint: the union of each part's convex hull seen from above."""
    grid = np.zeros((size, size), np.uint8)
    rot = quat_matrix(yaw_quat(placed["yaw"]))
    for p in placed["parts"]:
        pts = part_points(p) @ rot.T + np.asarray(placed["pos"])
        uv = ((pts[:, :2] - np.asarray(origin)) / res + size / 2).astype(np.int32)
        cv2.fillConvexPoly(grid, cv2.convexHull(uv), 1)
    return grid.astype(bool)


def touch(target: dict, other: dict, direction, gap: float = 0.001) -> dict:
    """``other`` moved along ``direction`` (unit xy, from ``target``) until its footprint is
    ``gap`` m from the target's; a new placed dict."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    origin = np.asarray(target["pos"][:2])
    fixed = footprint(target, origin)

    def at(dist):
        moved = dict(other, pos=[origin[0] + d[0] * dist, origin[1] + d[1] * dist, other["pos"][2]])
        return moved, bool((footprint(moved, origin) & fixed).any())

    lo, hi = 0.0, 0.45
    for _ in range(16):
        mid = (lo + hi) / 2
        if at(mid)[1]:
            lo = mid
        else:
            hi = mid
    return at(hi + gap)[0]
