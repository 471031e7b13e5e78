"""Surface coordinates -> a world point on the table, from the surface's four corners (no ROS).

Pupil's Surface Tracker gives gaze in the coordinates of a surface defined by markers:
normalised, origin at the bottom-left corner, x to the right, y up. The surface is a planar
quadrilateral in the world; its corners, measured in the world frame, are given in the order of
those coordinates: (0, 0) bottom-left, (1, 0) bottom-right, (1, 1) top-right, (0, 1) top-left.
The map from surface coordinates to the plane is the homography that takes the unit square onto
the four corners (projective, as Pupil's own map from the scene image to the surface), so a
rectangle gives an affine map and any convex quadrilateral works.

Usage::

    surface = SurfaceMap([[0.30, -0.48, 0.74], [1.26, -0.48, 0.74], [1.26, 0.48, 0.74], [0.30, 0.48, 0.74]])
    p = surface.to_world(0.5, 0.5)          # (3,) world point on the table
    x, y = surface.to_surface(p)            # back
"""
from __future__ import annotations

import math

import numpy as np

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def homography(src, dst) -> np.ndarray:
    """The 3x3 homography H with ``dst ~ H @ [src, 1]`` from four point pairs (DLT, h33 = 1).

    Raises:
        ValueError: degenerate points (three of them on a line).
    """
    src, dst = np.asarray(src, float), np.asarray(dst, float)
    for pts in (src, dst):
        scale = max(float(np.ptp(pts, axis=0).max()), 1e-12) ** 2
        for i in range(4):
            p0, p1, p2 = pts[i], pts[(i + 1) % 4], pts[(i + 2) % 4]
            if abs(_cross2(p1 - p0, p2 - p0)) < 1e-9 * scale:
                raise ValueError("degenerate corners: three of them lie on a line")
    a, b = [], []
    for (x, y), (u, v) in zip(src, dst):
        a.append([x, y, 1, 0, 0, 0, -u * x, -u * y])
        b.append(u)
        a.append([0, 0, 0, x, y, 1, -v * x, -v * y])
        b.append(v)
    h = np.linalg.solve(np.array(a), np.array(b))
    return np.append(h, 1.0).reshape(3, 3)


def apply_homography(h: np.ndarray, pts) -> np.ndarray:
    """Map Nx2 points through ``h`` (ValueError for a point sent to infinity)."""
    pts = np.atleast_2d(np.asarray(pts, float))
    q = np.column_stack([pts, np.ones(len(pts))]) @ np.asarray(h, float).T
    if np.any(np.abs(q[:, 2]) < 1e-12):
        raise ValueError("point maps to infinity")
    return q[:, :2] / q[:, 2:3]


def corners_from(value) -> np.ndarray:
    """The 4x3 corner array from 4 [x, y, z] lists or 12 numbers; ValueError otherwise."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"surface corners must be 4 points [x, y, z], got {value!r}") from None
    if arr.size != 12:
        raise ValueError(f"surface corners must be 4 points [x, y, z] (12 numbers), got {arr.size} numbers")
    arr = arr.reshape(4, 3)
    if not np.all(np.isfinite(arr)):
        raise ValueError("surface corners must be finite")
    return arr


class SurfaceMap:
    """The surface's plane and its coordinates.

    Args:
        corners: 4x3 world points, in Pupil's order: bottom-left, bottom-right, top-right,
            top-left (seen from above the surface, counter-clockwise; a surface facing down
            -- clockwise seen from above -- is refused as a swapped order).
        planarity_tolerance: [m] the corners may lie this far from their best plane.
        min_area: [m^2] smallest accepted surface.

    Raises:
        ValueError: corners that are not 4 finite points, not planar, not convex, crossing,
            clockwise (the order is wrong) or smaller than ``min_area``.
    """

    def __init__(self, corners, planarity_tolerance: float = 0.005, min_area: float = 1e-3):
        c = corners_from(corners)
        centre = c.mean(axis=0)
        _, _, vt = np.linalg.svd(c - centre)
        normal = vt[2]
        e1 = c[1] - c[0]
        cross = np.cross(c[1] - c[0], c[3] - c[0])
        if np.dot(normal, cross) < 0:
            normal = -normal
        if normal[2] < -0.5:
            raise ValueError("surface corners go clockwise seen from above: give them as bottom-left, "
                             "bottom-right, top-right, top-left (counter-clockwise seen from above; are "
                             "left and right swapped?)")
        off_plane = float(np.max(np.abs((c - centre) @ normal)))
        if off_plane > planarity_tolerance:
            raise ValueError(f"surface corners are not planar: one is {off_plane * 1000:.1f} mm off their "
                             f"plane (tolerance {planarity_tolerance * 1000:.1f} mm)")
        e1 = e1 - np.dot(e1, normal) * normal
        if np.linalg.norm(e1) < 1e-6:
            raise ValueError("surface corners: bottom-left and bottom-right coincide")
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(normal, e1)
        self.origin = c[0] - np.dot(c[0] - centre, normal) * normal
        self.normal, self.e1, self.e2 = normal, e1, e2
        quad = np.column_stack([(c - self.origin) @ e1, (c - self.origin) @ e2])
        turns = [_cross2(quad[(i + 1) % 4] - quad[i], quad[(i + 2) % 4] - quad[(i + 1) % 4])
                 for i in range(4)]
        area = 0.5 * sum(_cross2(quad[i], quad[(i + 1) % 4]) for i in range(4))
        if not all(t > 0 for t in turns):
            raise ValueError("surface corners must form a convex quadrilateral in the order bottom-left, "
                             "bottom-right, top-right, top-left (counter-clockwise seen from above)")
        if area < min_area:
            raise ValueError(f"surface area {area:.4f} m^2 is below {min_area:g} m^2")
        self.corners = c
        self.area = area
        self._h = homography(UNIT_SQUARE, quad)
        self._h_inv = np.linalg.inv(self._h)

    def to_world(self, x: float, y: float) -> np.ndarray:
        """Surface coordinates -> the world point (3,) on the surface's plane."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"surface coordinates must be finite, got ({x}, {y})")
        u, v = apply_homography(self._h, [[x, y]])[0]
        return self.origin + u * self.e1 + v * self.e2

    def to_surface(self, point) -> tuple[float, float]:
        """A world point (projected onto the plane) -> surface coordinates."""
        d = np.asarray(point, float) - self.origin
        x, y = apply_homography(self._h_inv, [[np.dot(d, self.e1), np.dot(d, self.e2)]])[0]
        return float(x), float(y)


__all__ = ["SurfaceMap", "homography", "apply_homography", "corners_from", "UNIT_SQUARE"]


def _cross2(a, b) -> float:
    """The z component of the cross product of two 2-D vectors (NumPy 2 deprecates
    ``np.cross`` of 2-D vectors)."""
    return float(a[0] * b[1] - a[1] * b[0])
