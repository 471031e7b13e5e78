"""The paper's main evaluation scene: a hand-held camera reaching for one object, no robot.

The paper collected its 1560 reaches with the camera on an operator's fist, not on the robot.
:class:`HandWorld` is a :class:`~fastorient.sim.world.SimWorld` (same client, renderer, tables,
backgrounds and objects) whose :meth:`HandWorld.build` lays out a background and an object
without the UR10; the object is put down again for every repetition with :meth:`HandWorld.place`,
and :meth:`HandWorld.render` draws the camera's view from any pose under a given light
direction. It also answers what only a simulator knows, for scoring (never for FastOrient):

- the true object mask (the segmentation buffer);
- :meth:`HandWorld.cast_shadow`: the table pixels in the object's cast shadow (each primitive
  part's outline projected along the light onto the table plane, then into the image);
- :meth:`HandWorld.gray_parts`: which of the object's pixels show one of its grayscale parts
  (black, gray, steel, white): each pixel's 3-D point from the depth buffer, the nearest part.

The same world still runs grasp trials: :meth:`SimWorld.reset` rebuilds a scene with the robot.
"""
from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np
from fastorient.sim.bullet import pybullet as p

from fastorient.sim.backgrounds import build_background
from fastorient.sim.native_output import native_stdout_to_stderr
from fastorient.sim.objects import ObjectSpec, Part, get_object, long_axis_endpoints, spawn_object
from fastorient.sim.scene import TABLE
from fastorient.sim.world import SimWorld

#: A part whose colour has less saturation than this (HSV) is a grayscale part.
GRAY_SATURATION = 0.25


@dataclass(eq=False)
class RenderedFrame:
    """One frame as rendered (before the light's intensity and the sensor are applied).

    Attributes:
        rgb: HxWx3 uint8.
        seg: HxW int32 body ids.
        depth_buffer: HxW float32, the renderer's depth buffer (0 at ``near``, 1 at ``far``).
        position, rotation: the camera's pose (world).
        near, far: the camera's clipping planes (m).
    """

    rgb: np.ndarray
    seg: np.ndarray
    depth_buffer: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    near: float
    far: float

    @property
    def depth(self) -> np.ndarray:
        """HxW float32 distance along the optical axis (m)."""
        return self.depth_at(...)

    def depth_at(self, *index) -> np.ndarray:
        """The distance along the optical axis (m) at ``depth_buffer[index]`` (only those pixels
        are converted: the whole frame's conversion costs more than a frame's scoring)."""
        d = self.depth_buffer[index if len(index) != 1 else index[0]]
        near, far = self.near, self.far
        return (far * near / (far - (far - near) * d)).astype(np.float32)


def is_gray(rgba) -> bool:
    """A grayscale colour (the paper's black, gray and white)."""
    return colorsys.rgb_to_hsv(*rgba[:3])[1] < GRAY_SATURATION


def _part_rotation(part: Part) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(part.orn)).reshape(3, 3)


@lru_cache(maxsize=None)
def _outline_points(name: str) -> tuple[np.ndarray, ...]:
    """Per part, points (Nx3, object frame) whose convex hull is the part (for shadows)."""
    spec = get_object(name)
    out = []
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    circle = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
    u, v = np.meshgrid(np.linspace(0, math.pi, 9), a)
    ball = np.column_stack([(np.sin(u) * np.cos(v)).ravel(), (np.sin(u) * np.sin(v)).ravel(),
                            np.cos(u).ravel()])
    for part in spec.parts:
        if part.shape == "box":
            local = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                             float) * np.array(part.size)
        elif part.shape == "sphere":
            local = ball * part.size[0]
        elif part.shape == "cylinder":
            r, length = part.size
            local = np.vstack([circle * r + [0, 0, -length / 2], circle * r + [0, 0, length / 2]])
        else:  # capsule
            r, length = part.size
            local = np.vstack([ball * r + [0, 0, -length / 2], ball * r + [0, 0, length / 2]])
        out.append(np.asarray(part.pos) + local @ _part_rotation(part).T)
    return tuple(out)


def _sdf(part: Part, q: np.ndarray) -> np.ndarray:
    """Signed distance (m) of points ``q`` (Nx3, object frame) to a part's surface."""
    local = (q - np.asarray(part.pos)) @ _part_rotation(part)
    if part.shape == "box":
        d = np.abs(local) - np.asarray(part.size)
        return np.linalg.norm(np.maximum(d, 0), axis=1) + np.minimum(d.max(axis=1), 0)
    if part.shape == "sphere":
        return np.linalg.norm(local, axis=1) - part.size[0]
    r, length = part.size
    if part.shape == "cylinder":
        d = np.column_stack([np.hypot(local[:, 0], local[:, 1]) - r, np.abs(local[:, 2]) - length / 2])
        return np.linalg.norm(np.maximum(d, 0), axis=1) + np.minimum(d.max(axis=1), 0)
    axis_z = np.clip(local[:, 2], -length / 2, length / 2)
    return np.linalg.norm(local - np.column_stack([np.zeros_like(axis_z)] * 2 + [axis_z]), axis=1) - r


class HandWorld(SimWorld):
    """A SimWorld that also builds robot-free scenes for the hand-held camera (see module)."""

    #: The evaluation reuses a render while nothing has moved by more than 50 um or 5e-5 rad
    #: (about a tenth of a pixel at 25 cm). An arm holding still under velocity control sags by
    #: about 1e-4 rad/s: at the live simulation's 1e-5 it is drawn again on every other frame of
    #: ORIENT, here about twice a second. On 45 full-pipeline grasps this saved a fifth of the
    #: renders, with the same outcomes. The live sim_node keeps 1e-5: a camera streaming at
    #: 30 Hz repeats a held frame many times, and the supervisor counts lost frames.
    render_tolerance: float = 5e-5

    def build(self, background: str, object_name: str, xy, yaw: float, clutter_seed: int) -> None:
        """Lay out ``background`` (its clutter from ``clutter_seed``) and the object, no robot."""
        spec = get_object(object_name)
        if self.robot is not None:
            self.robot.close()
            self.robot = None
        self._clear()
        self._show_table(background)
        build_background(self.bullet, background, tuple(xy), clutter_seed, TABLE)
        self.object_spec = spec
        self.object_id = spawn_object(self.bullet, spec, tuple(xy), yaw, TABLE.top_z)
        self.table_id = self._tables[background]
        self.scene = None            # no robot scene: SimWorld's robot methods stay unavailable
        self._object_hidden = False
        self._frame_cache = None
        # The eglRenderer's first draw after bodies were removed and made can differ from the
        # next ones (a grey level here and there): draw once, so a scene's frames never depend
        # on what the world showed before.
        centre = self.object_centre()
        self.render(centre + np.array([0.0, 0.0, 0.3]), np.diag([1.0, -1.0, -1.0]), (0.0, 0.0, 1.0))

    def place(self, xy, yaw: float) -> None:
        """Put the object down at rest at ``xy`` (world, m) turned by ``yaw`` (rad)."""
        spec: ObjectSpec = self.object_spec
        quat = self.bullet.getQuaternionFromEuler((0.0, 0.0, float(yaw)))
        rot = np.array(self.bullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
        origin = np.array([xy[0], xy[1], TABLE.top_z + spec.rest_height() + 0.0005])
        self.bullet.resetBasePositionAndOrientation(
            self.object_id, list(origin + rot @ np.asarray(spec.center)), quat)

    def object_centre(self) -> np.ndarray:
        """The middle of the object's long axis (world, m)."""
        return long_axis_endpoints(self.bullet, self.object_id, self.object_spec).mean(axis=0)

    def render(self, position, rotation, light_direction) -> RenderedFrame:
        """The view from a camera pose, shaded with light from ``light_direction`` (world)."""
        cam = self.camera
        with native_stdout_to_stderr():
            _, _, rgba, depth, seg = self.bullet.getCameraImage(
                cam.width, cam.height, cam.view_matrix(position, rotation), cam.projection_matrix,
                renderer=cam.renderer, shadow=0, lightDirection=[float(v) for v in light_direction],
                lightAmbientCoeff=0.55, lightDiffuseCoeff=0.5, lightSpecularCoeff=0.05)
        h, w = cam.height, cam.width
        rgb = np.asarray(rgba, np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        return RenderedFrame(rgb, np.asarray(seg, np.int32).reshape(h, w),
                             np.asarray(depth, np.float32).reshape(h, w),
                             np.asarray(position, float), np.asarray(rotation, float),
                             float(cam.near), float(cam.far))

    def object_mask(self, frame: RenderedFrame | None = None) -> np.ndarray:
        """HxW bool: the object's pixels (of ``frame``; without one, SimWorld's own render)."""
        if frame is None:
            return super().object_mask()
        return frame.seg == self.object_id

    def _object_frame(self) -> tuple[np.ndarray, np.ndarray]:
        pos, quat = self.bullet.getBasePositionAndOrientation(self.object_id)
        rot = np.array(self.bullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
        return np.array(pos) - rot @ np.asarray(self.object_spec.center), rot

    def cast_shadow(self, frame: RenderedFrame, light_direction) -> np.ndarray:
        """HxW bool: table pixels of ``frame`` in the object's shadow from ``light_direction``."""
        light = np.asarray(light_direction, float)
        light = light / np.linalg.norm(light)
        h, w = frame.seg.shape
        poly = np.zeros((h, w), np.uint8)
        if light[2] <= 1e-3:
            return poly.astype(bool)
        origin, rot = self._object_frame()
        for pts in _outline_points(self.object_spec.name):
            world = origin + pts @ rot.T
            on_table = world - np.outer((world[:, 2] - TABLE.top_z) / light[2], light)
            uv, z = self.camera.project(on_table, frame.position, frame.rotation)
            if np.any(z <= self.camera.near):
                continue
            hull = cv2.convexHull(np.round(uv).astype(np.int32).reshape(-1, 1, 2))
            cv2.fillConvexPoly(poly, hull, 1)
        return (poly > 0) & (frame.seg == self.table_id)

    def gray_parts(self, frame: RenderedFrame, mask: np.ndarray | None = None) -> np.ndarray:
        """HxW bool: which of ``mask``'s pixels (default: all the object's) show a grayscale part.

        ``mask`` must lie on the object (e.g. the object pixels a detection missed): each pixel's
        3-D point is taken from the depth buffer and given the colour of the nearest part.
        """
        mask = self.object_mask(frame) if mask is None else mask
        parts = self.object_spec.parts
        gray = np.array([is_gray(part.rgba) for part in parts])
        if not gray.any() or not mask.any():
            return np.zeros_like(mask)
        if gray.all():
            return mask.copy()
        v, u = np.nonzero(mask)
        k = self.camera.intrinsics()
        z = frame.depth_at(v, u).astype(float)
        cam_pts = np.column_stack([(u - k[0, 2]) / k[0, 0] * z, (v - k[1, 2]) / k[1, 1] * z, z])
        world = frame.position + cam_pts @ frame.rotation.T
        origin, rot = self._object_frame()
        local = (world - origin) @ rot
        dist = np.stack([np.abs(_sdf(part, local)) for part in parts])
        out = np.zeros_like(mask)
        out[v, u] = gray[np.argmin(dist, axis=0)]
        return out


__all__ = ["HandWorld", "RenderedFrame", "is_gray", "GRAY_SATURATION"]
