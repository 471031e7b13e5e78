"""Render a scene dict (see :mod:`fastorient.eval.holdout.scenes`) with PyBullet's TinyRenderer.

One :class:`Renderer` per process holds one ``BulletClient`` (DIRECT); each scene resets the
simulation and builds the table (a grid of mirrored tiles textured with the scene's photograph
or procedural texture, at its physical tile size), each part of each object as a static body
(so the segmentation buffer names the object), and renders the 640x480 wrist camera
(:class:`fastorient.sim.camera.WristCamera`, 75 degrees diagonal) with the scene's light
(direction, colour, ambient, diffuse and specular coefficients) and shadows. No physics runs:
objects are put with their lowest point on the table.

The truth of a :class:`Case`: ``target`` (HxW bool, the target's visible pixels), ``other``
(every other object's visible pixels) and, in ``meta``, the target's visible area, its
mask orientation and elongation (:func:`fastorient.vision.synthetic.mask_orientation`), and
its centroid's distance from the image centre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fastorient.eval.holdout.geometry import mesh_centre, quat_matrix, yaw_quat
from fastorient.eval.holdout.sources import grid_mesh_file, source_path, texture_aspect, texture_file
from fastorient.sim.bullet import BulletClient, pybullet as p
from fastorient.sim.camera import WristCamera
from fastorient.sim.native_output import native_stdout_to_stderr

WIDTH, HEIGHT = 640, 480
ELONGATED = 1.5


@dataclass
class Case:
    """One rendered scene: the image, the truth masks and the metadata (JSON-able)."""

    rgb: np.ndarray
    target: np.ndarray
    other: np.ndarray
    meta: dict = field(default_factory=dict)

    @property
    def cls(self) -> str:
        return self.meta["cls"]

    @property
    def case_id(self) -> str:
        return self.meta["id"]


def truth_meta(target: np.ndarray) -> dict:
    """Area, orientation (rad), elongation, elongated flag and centre offset of a target mask."""
    from fastorient.vision.synthetic import mask_orientation
    area = int(target.sum())
    if area == 0:
        return {"area": 0, "angle": None, "elongation": None, "elongated": False,
                "centre_offset": None}
    angle, elong = mask_orientation(target)
    ys, xs = np.nonzero(target)
    h, w = target.shape
    off = math.hypot(xs.mean() - (w - 1) / 2, ys.mean() - (h - 1) / 2) / w
    return {"area": area, "angle": float(angle),
            "elongation": float(elong) if math.isfinite(elong) else 1e9,
            "elongated": bool(elong >= ELONGATED), "centre_offset": float(off),
            "touches_border": bool(target[0].any() or target[-1].any() or target[:, 0].any()
                                   or target[:, -1].any()),
            "fraction_of_view": float(area / target.size)}


class Renderer:
    """One PyBullet client rendering scene dicts (use one per process)."""

    def __init__(self, width: int = WIDTH, height: int = HEIGHT):
        with native_stdout_to_stderr():
            self.bullet = BulletClient(connection_mode=p.DIRECT)
        self.camera = WristCamera(self.bullet, width, height, renderer=p.ER_TINY_RENDERER)

    def close(self) -> None:
        if self.bullet is not None:
            with native_stdout_to_stderr():
                self.bullet.disconnect()
            self.bullet = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------ building
    def _table(self, table: dict) -> int:
        b = self.bullet
        tile = float(table["tile_m"])  # the texture's longer side
        aspect = texture_aspect(table["source"], table.get("crop"))
        tx, ty = (tile, tile / aspect) if aspect >= 1 else (tile * aspect, tile)
        vis = b.createVisualShape(p.GEOM_MESH, fileName=str(grid_mesh_file(tx, ty)),
                                  rgbaColor=[1, 1, 1, 1], specularColor=[0.05] * 3)
        # the grid has a tile corner at its origin: shift it so that the table's origin (near the
        # view's centre) lies inside a tile, where the photograph is not mirrored
        fx, fy = table.get("tile_offset", (0.0, 0.0))
        yaw = table.get("yaw", 0.0)
        local = [_tile_corner(t) + f * t for t, f in ((tx, fx), (ty, fy))]
        shift = quat_matrix(yaw_quat(yaw)) @ -np.array([local[0], local[1], 0.0])
        body = b.createMultiBody(0, -1, vis, shift.tolist(), yaw_quat(yaw))
        tex = b.loadTexture(str(texture_file(table["source"], table.get("crop"), table["look"])))
        b.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1],
                            specularColor=[table.get("spec", 0.05)] * 3)
        return body

    def _part(self, q: dict, placed: dict) -> int:
        b = self.bullet
        shape = q["shape"]
        kw = {"rgbaColor": q["rgba"], "specularColor": q["spec"]}
        if shape == "box":
            vis = b.createVisualShape(p.GEOM_BOX, halfExtents=q["size"], **kw)
        elif shape in ("cylinder", "capsule"):
            kind = p.GEOM_CYLINDER if shape == "cylinder" else p.GEOM_CAPSULE
            vis = b.createVisualShape(kind, radius=q["size"][0], length=q["size"][1], **kw)
        elif shape == "sphere":
            from fastorient.sim.objects import sphere_mesh_file
            vis = b.createVisualShape(p.GEOM_MESH, fileName=sphere_mesh_file(q["size"][0]), **kw)
        else:
            centre = mesh_centre(q)  # the visual frame offset is in the body frame, before orn
            vis = b.createVisualShape(p.GEOM_MESH, fileName=str(source_path("pybullet_data:" + q["file"])),
                                      meshScale=q["scale"], visualFramePosition=list(-centre), **kw)
        rot = quat_matrix(yaw_quat(placed["yaw"]))
        pos = rot @ np.asarray(q["pos"]) + np.asarray(placed["pos"])
        orn = b.multiplyTransforms([0, 0, 0], yaw_quat(placed["yaw"]), [0, 0, 0], q["orn"])[1]
        body = b.createMultiBody(0, -1, vis, pos.tolist(), orn)
        if shape == "mesh" and q.get("texture"):
            tex = b.loadTexture(str(source_path("pybullet_data:" + q["texture"])))
            b.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1])
        return body

    def build(self, scene: dict) -> dict:
        """Reset the simulation and create the scene; returns body id -> object index."""
        b = self.bullet
        b.resetSimulation()
        owner = {self._table(scene["table"]): -1}
        for k, placed in enumerate(scene["objects"]):
            for q in placed["parts"]:
                owner[self._part(q, placed)] = k
        return owner

    # ----------------------------------------------------------- rendering
    def render(self, scene: dict) -> Case:
        """Build and render ``scene``; the :class:`Case` with its truth."""
        owner = self.build(scene)
        cam, light = scene["camera"], scene["light"]
        view = self.camera.view_matrix(cam["position"], np.asarray(cam["rotation"]))
        with native_stdout_to_stderr():
            _, _, rgba, _, seg = self.bullet.getCameraImage(
                self.camera.width, self.camera.height, view, self.camera.projection_matrix,
                renderer=p.ER_TINY_RENDERER, shadow=1, lightDirection=light["direction"],
                lightColor=light["color"], lightDistance=light.get("distance", 2.0),
                lightAmbientCoeff=light["ambient"], lightDiffuseCoeff=light["diffuse"],
                lightSpecularCoeff=light["specular"])
        h, w = self.camera.height, self.camera.width
        rgb = np.asarray(rgba, np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        seg = np.asarray(seg, np.int32).reshape(h, w)
        index = np.full(seg.shape, -1, np.int32)
        for body, k in owner.items():
            index[seg == body] = k
        target_k = scene["target"]
        if scene.get("target_rule") == "nearest_centre":
            target_k = nearest_centre(index, len(scene["objects"]), target_k)
        target = index == target_k
        other = (index >= 0) & ~target
        meta = {k: v for k, v in scene.items() if k not in ("objects",)}
        meta["target"] = int(target_k)
        meta["objects"] = [{"name": o["name"], "source": o["source"], "material": o["material"]}
                           for o in scene["objects"]]
        meta["truth"] = truth_meta(target)
        return Case(rgb, target, other, meta)


def _tile_corner(tile: float, size: float = 2.4) -> float:
    """The tile corner at or below 0 of :func:`sources.grid_mesh_file`'s grid along one axis."""
    n = max(2, int(math.ceil(size / tile)))
    half = n * tile / 2
    return -half + math.floor(half / tile + 1e-9) * tile


def nearest_centre(index: np.ndarray, n: int, default: int) -> int:
    """The object (0..n-1) whose visible pixels' centroid is nearest the image centre."""
    h, w = index.shape
    best, best_d = default, math.inf
    for k in range(n):
        ys, xs = np.nonzero(index == k)
        if len(xs) < 200:
            continue
        d = math.hypot(xs.mean() - (w - 1) / 2, ys.mean() - (h - 1) / 2)
        if d < best_d:
            best, best_d = k, d
    return best
