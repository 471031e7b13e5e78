"""The wrist camera: a PS3 Eye-like pinhole (640x480, 75 degrees diagonal field of view).

The paper's PS3 Eye "75 degree" lens setting is its diagonal field of view (measured 60 x 49
degrees horizontal x vertical on the real camera); PyBullet's projection takes the vertical one,
so :class:`WristCamera` converts. Intrinsics ``K`` are computed from PyBullet's OpenGL projection
matrix (not assumed), in the OpenCV/ViSP convention: pixel centres at integer coordinates, x
right, y down, optical axis z forward.

Renderers: ``p.ER_TINY_RENDERER`` (CPU) or PyBullet's eglRenderer plugin (``"egl"``, OpenGL on
Mesa's llvmpipe when there is no GPU). The plugin must be loaded before the scene's bodies are
created: bodies made earlier are not drawn and come out as -1 in the segmentation buffer. Once it
is loaded, every ``getCameraImage`` of that client goes through it. The camera renders through the
world's one ``BulletClient`` (it never uses PyBullet's global client).
"""
from __future__ import annotations

import math

import numpy as np
from fastorient.sim.bullet import BulletClient, pybullet as p

from fastorient.sim.native_output import native_stdout_to_stderr

#: Light for both renderers: from above, a little from the robot's side (world frame).
LIGHT_DIRECTION = (-0.4, -0.3, 1.0)


class WristCamera:
    """Pinhole camera rendering one PyBullet client.

    Args:
        bullet: the simulation's ``pybullet_utils.bullet_client.BulletClient``.
        width: image width (px).
        height: image height (px).
        diagonal_fov_deg: diagonal field of view (deg).
        near: near clipping plane (m).
        far: far clipping plane (m).
        renderer: ``p.ER_TINY_RENDERER`` or ``p.ER_BULLET_HARDWARE_OPENGL`` (the EGL plugin).
    """

    def __init__(self, bullet: BulletClient, width: int = 640, height: int = 480,
                 diagonal_fov_deg: float = 75.0, near: float = 0.01, far: float = 6.0,
                 renderer: int = p.ER_TINY_RENDERER):
        if width <= 0 or height <= 0:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        self.bullet = bullet
        self.width = int(width)
        self.height = int(height)
        self.near = near
        self.far = far
        self.renderer = renderer
        half_diag = math.hypot(width, height) / 2
        focal = half_diag / math.tan(math.radians(diagonal_fov_deg) / 2)
        self.vertical_fov_deg = math.degrees(2 * math.atan(height / 2 / focal))
        self.projection_matrix = bullet.computeProjectionMatrixFOV(
            self.vertical_fov_deg, width / height, near, far)

    def intrinsics(self) -> np.ndarray:
        """The 3x3 camera matrix K derived from the projection matrix (pixel centres integer)."""
        proj = np.array(self.projection_matrix).reshape(4, 4).T  # PyBullet gives column-major
        w, h = self.width, self.height
        fx = proj[0, 0] * w / 2
        fy = proj[1, 1] * h / 2
        cx = w / 2 * (1 - proj[0, 2]) - 0.5
        cy = h / 2 * (1 + proj[1, 2]) - 0.5
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])

    def view_matrix(self, position, rotation) -> list[float]:
        """PyBullet view matrix of an optical frame (z forward, y down) at ``position``."""
        pos = np.asarray(position, dtype=float)
        rot = np.asarray(rotation, dtype=float)
        return list(self.bullet.computeViewMatrix(pos.tolist(), (pos + rot[:, 2]).tolist(),
                                                  (-rot[:, 1]).tolist()))

    def render(self, position, rotation, segmentation: bool = True):
        """Render RGB (HxWx3 uint8) and the segmentation buffer (HxW int32 body ids, or None)."""
        flags = 0 if segmentation else p.ER_NO_SEGMENTATION_MASK
        # The EGL plugin prints the GL vendor on the first draw of a scene (a few us to redirect).
        with native_stdout_to_stderr():
            _, _, rgba, _, seg = self.bullet.getCameraImage(
                self.width, self.height, self.view_matrix(position, rotation), self.projection_matrix,
                renderer=self.renderer, flags=flags, shadow=1, lightDirection=list(LIGHT_DIRECTION),
                lightAmbientCoeff=0.55, lightDiffuseCoeff=0.5, lightSpecularCoeff=0.05)
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3].copy()
        seg_img = (np.asarray(seg, dtype=np.int32).reshape(self.height, self.width)
                   if segmentation else None)
        return rgb, seg_img

    def project(self, points_world, position, rotation) -> tuple[np.ndarray, np.ndarray]:
        """Project world points (Nx3) to pixels (Nx2, OpenCV convention) and their depths z (N)."""
        pts = np.atleast_2d(np.asarray(points_world, dtype=float))
        rot = np.asarray(rotation, dtype=float)
        cam = (pts - np.asarray(position, dtype=float)) @ rot  # rows: R^T (X - t)
        k = self.intrinsics()
        z = cam[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = np.column_stack([k[0, 0] * cam[:, 0] / z + k[0, 2], k[1, 1] * cam[:, 1] / z + k[1, 2]])
        return uv, z
