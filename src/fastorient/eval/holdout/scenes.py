"""The classes of hard cases, each a seeded generator of scene dicts, from either pool.

``make_scene(cls, pool, seed, index)`` is deterministic: the same arguments give the same dict
(a JSON-able description: table, camera, light, placed objects, target index). The wrist camera
is 18-40 cm above the table, looking down (top approach, tilt under 5 degrees) or tilted 10-30
degrees (angulated approach), rolled at random; the target's centre is within 12% of the image
size from the image centre, as a wrist camera sees it just before the grasp.

Classes (:data:`CLASSES`) and what each varies are listed in :data:`DESCRIPTIONS`.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from fastorient.eval.holdout import designs as D
from fastorient.eval.holdout.geometry import footprint, rest_height, touch, world_points
from fastorient.eval.holdout.sources import (FAMILY_LOOKS, HOLDOUT_MESHES, POOLS, TEXTURED_MESHES,
                                           table_sources)

WIDTH, HEIGHT = 640, 480
FOCAL = math.hypot(WIDTH, HEIGHT) / 2 / math.tan(math.radians(75.0) / 2)

DESCRIPTIONS = {
    "gray_on_gray": "gray or metallic objects on gray tables (desaturated photographs)",
    "metallic": "metallic tools (two-tone, strong specular colour) on any table",
    "white_on_white": "white objects on bright tables",
    "black_on_dark": "black objects on dark tables",
    "textured_tables": "coloured objects on the textured tables in their own colours",
    "highlights": "glossy objects, strong specular light from the side (20-45 deg elevation)",
    "cast_shadows": "objects with height, low light (12-30 deg elevation), long shadows",
    "border_clutter": "2-4 other objects cut by the image border",
    "reaches_border": "a long target that crosses an image edge",
    "larger_than_view": "an object wider than a third of the view and longer than the view: "
                        "its long edges are in view, its ends are not",
    "covers_view": "an object covering the whole view (reported, not in the totals)",
    "touching": "two or three objects touching; the target is the one nearest the image centre",
    "real_meshes": "the pybullet_data meshes (holdout) / the project's objects (tuning)",
}
CLASSES = tuple(DESCRIPTIONS)
#: Classes reported but kept out of the totals (no outline to find: see holdout.md).
INFORMATIONAL = ("covers_view",)


# ------------------------------------------------------------------ camera
def camera_pose(rng, look_at, height: float, tilt: float, roll: float) -> dict:
    """A camera ``height`` m above the table, its axis ``tilt`` rad from the vertical, rolled by
    ``roll`` about it, looking at ``look_at`` (a table point)."""
    x = np.array([math.cos(roll), math.sin(roll), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    y = np.cross(z, x)
    # tilt about the camera's x axis: the view leans towards -y (image up)
    z_t = math.cos(tilt) * z - math.sin(tilt) * y
    y_t = np.cross(z_t, x)
    rot = np.column_stack([x, y_t, z_t])
    dist = height / math.cos(tilt)
    pos = np.array([look_at[0], look_at[1], 0.0]) - dist * z_t
    return {"position": pos.tolist(), "rotation": rot.tolist(), "height": float(height),
            "tilt_deg": float(math.degrees(tilt)), "roll_deg": float(math.degrees(roll))}


def pixel_to_table(camera: dict, u: float, v: float) -> np.ndarray:
    """Where the ray through pixel (u, v) meets the table (z = 0), xy."""
    rot, pos = np.asarray(camera["rotation"]), np.asarray(camera["position"])
    d = rot @ np.array([(u - (WIDTH - 1) / 2) / FOCAL, (v - (HEIGHT - 1) / 2) / FOCAL, 1.0])
    t = -pos[2] / d[2]
    return (pos + t * d)[:2]


def view_size(camera: dict) -> tuple[float, float]:
    """Table size (m) the image spans at its centre: (across the width, across the height)."""
    c = pixel_to_table(camera, WIDTH / 2, HEIGHT / 2)
    return (float(np.linalg.norm(pixel_to_table(camera, WIDTH, HEIGHT / 2) - c)) * 2,
            float(np.linalg.norm(pixel_to_table(camera, WIDTH / 2, HEIGHT) - c)) * 2)


# ------------------------------------------------------------------ pieces
def _light(rng, elevation=(45, 85), specular=(0.05, 0.3), ambient=(0.35, 0.6),
           diffuse=(0.35, 0.7)) -> dict:
    el, az = math.radians(rng.uniform(*elevation)), rng.uniform(-math.pi, math.pi)
    tint = rng.uniform(0.9, 1.0, 3)
    return {"direction": [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)],
            "elevation_deg": float(math.degrees(el)), "color": (tint / tint.max()).tolist(),
            "ambient": float(rng.uniform(*ambient)), "diffuse": float(rng.uniform(*diffuse)),
            "specular": float(rng.uniform(*specular)), "distance": 2.0}


def _table(rng, pool: str, family: str) -> dict:
    options = table_sources(pool)[family]
    source, crop, tile = options[int(rng.integers(len(options)))]
    look = FAMILY_LOOKS[family][int(rng.integers(len(FAMILY_LOOKS[family])))]
    return {"family": family, "source": source, "crop": list(crop) if crop else None,
            "look": look, "tile_m": float(tile * rng.uniform(0.8, 1.25)),
            "yaw": float(rng.uniform(0, 2 * math.pi)), "spec": 0.05,
            # where the view's centre falls in a tile (0.5, 0.5: its middle; away from the seams)
            "tile_offset": [float(v) for v in rng.uniform(0.3, 0.7, 2)]}


def _object(rng, pool: str, kinds, material: str, length: float, width=None,
            free_scale: bool = False) -> dict:
    if pool == "holdout" and material not in ("natural", "colour"):
        # a textured mesh keeps its texture: it would not be gray, white or black
        kinds = [k for k in kinds if k not in TEXTURED_MESHES] or list(D.TOOL_DESIGNS)
    name = kinds[int(rng.integers(len(kinds)))]
    if pool == "tuning":
        return D.project_object(rng, name, material, length, width,
                                None if free_scale else (0.6, 2.0))
    if name in HOLDOUT_MESHES:
        lo, hi = HOLDOUT_MESHES[name][3]
        return D.mesh_object(rng, name, material, float(np.clip(length, lo, hi)))
    if name == "bar" and width:
        return D.bar(rng, material, length, width)
    return D.DESIGNS[name](rng, material, length)


def _place(obj: dict, xy, yaw: float) -> dict:
    return dict(obj, pos=[float(xy[0]), float(xy[1]), rest_height(obj)], yaw=float(yaw))


def _pick(rng, options):
    return options[int(rng.integers(len(options)))]


_MATERIAL_KINDS = {  # (holdout kinds, tuning kinds) per class family of objects
    "tools": (D.TOOL_DESIGNS, D.PROJECT_TOOLS),
    "any": (D.HOLDOUT_ANY + ("duck", "bunny", "mug_lying", "jenga", "domino", "lego"), D.PROJECT_ANY),
    "tall": (("bottle", "bar", "screwdriver", "mug", "teddy", "duck", "toy_cylinder", "tube"),
             ("red_bottle", "blue_mug", "can", "box", "stapler", "cup", "water_bottle", "sponge")),
    "boards": (("bar",), D.PROJECT_BOARDS),
    "meshes": (tuple(HOLDOUT_MESHES), tuple(__import__("fastorient.sim.objects", fromlist=["x"]).OBJECTS)),
}


def _kinds(pool, family):
    hold, tune = _MATERIAL_KINDS[family]
    return hold if pool == "holdout" else tune


# ------------------------------------------------------------------ the classes
def make_scene(cls: str, pool: str, seed: int, index: int) -> dict:
    """Scene ``index`` of class ``cls`` from ``pool`` (deterministic in all four)."""
    if cls not in CLASSES:
        raise ValueError(f"class must be one of {CLASSES}, got {cls!r}")
    if pool not in POOLS:
        raise ValueError(f"pool must be one of {POOLS}, got {pool!r}")
    rng = np.random.default_rng([int(seed), CLASSES.index(cls), int(index), POOLS.index(pool)])
    near = cls in ("reaches_border", "larger_than_view", "covers_view")
    height = rng.uniform(0.18, 0.28) if near else rng.uniform(0.18, 0.40)
    angulated = rng.uniform() < 0.4
    tilt = math.radians(rng.uniform(10, 30) if angulated else rng.uniform(0, 5))
    look_at = rng.uniform(-0.05, 0.05, 2)
    camera = camera_pose(rng, look_at, height, tilt, rng.uniform(-math.pi, math.pi))
    du, dv = rng.uniform(-0.12, 0.12) * WIDTH, rng.uniform(-0.12, 0.12) * HEIGHT
    centre = pixel_to_table(camera, WIDTH / 2 + du, HEIGHT / 2 + dv)
    view_w, view_h = view_size(camera)
    length = float(np.clip(rng.uniform(0.3, 0.65) * view_w, 0.05, 0.25))
    yaw = rng.uniform(-math.pi, math.pi)
    light = _light(rng)
    family, material, kinds = "textured", "colour", "any"
    rule = None
    if cls == "gray_on_gray":
        family, material, kinds = "gray", _pick(rng, ["gray", "metallic"]), "tools"
    elif cls == "metallic":
        family, material, kinds = _pick(rng, ["gray", "gray", "textured", "bright", "dark"]), "metallic", "tools"
        light = _light(rng, specular=(0.3, 0.8))
    elif cls == "white_on_white":
        family, material = "bright", "white"
    elif cls == "black_on_dark":
        family, material = "dark", "black"
    elif cls == "textured_tables":
        material = _pick(rng, ["colour", "colour", "natural"])
    elif cls == "highlights":
        family = _pick(rng, ["textured", "gray", "bright"])
        material = _pick(rng, ["metallic", "colour", "white", "black"])
        light = _light(rng, elevation=(20, 45), specular=(0.7, 1.0), diffuse=(0.5, 0.8))
    elif cls == "cast_shadows":
        family = _pick(rng, ["textured", "gray", "bright"])
        material = _pick(rng, ["colour", "gray", "white", "metallic"])
        kinds = "tall"
        light = _light(rng, elevation=(12, 30), ambient=(0.2, 0.4), diffuse=(0.6, 0.9))
    elif cls == "real_meshes":
        kinds = "meshes"
        material = _pick(rng, ["natural", "natural", "colour", "gray", "white"])
        family = _pick(rng, ["textured", "textured", "gray", "bright"])
    elif cls == "touching":
        family = _pick(rng, ["textured", "gray", "bright"])
        material = _pick(rng, ["colour", "gray", "metallic", "white", "black"])
        rule = "nearest_centre"
        length = float(np.clip(rng.uniform(0.25, 0.45) * view_w, 0.05, 0.2))
    elif cls == "border_clutter":
        family = _pick(rng, ["textured", "gray", "bright", "dark"])
        material = _pick(rng, ["colour", "gray", "metallic", "white", "black"])
    table = _table(rng, pool, family)
    width = None
    if cls == "reaches_border":
        material = _pick(rng, ["colour", "gray", "metallic", "white", "black"])
        kinds = "tools"
        length = float(np.clip(rng.uniform(1.1, 1.6) * view_w, 0.12, 0.40))
    elif cls in ("larger_than_view", "covers_view"):
        material = _pick(rng, ["colour", "gray", "white", "black", "metallic"])
        kinds = "boards"
        length = float(rng.uniform(1.6, 2.5) * max(view_w, view_h))
        width = float((rng.uniform(0.35, 0.8) if cls == "larger_than_view" else rng.uniform(2.2, 3)) * view_h)
        centre = pixel_to_table(camera, WIDTH / 2 + du * 0.3, HEIGHT / 2 + dv * 0.3)
        if cls == "larger_than_view":  # long side roughly along the image's width
            yaw = math.radians(camera["roll_deg"]) + rng.uniform(-0.6, 0.6)
    target = _place(_object(rng, pool, _kinds(pool, kinds), material, length, width, near), centre, yaw)
    objects = [target]
    if cls == "touching":
        for k in range(int(rng.integers(1, 3))):
            mat = material if rng.uniform() < 0.5 else _pick(rng, ["colour", "gray", "metallic", "white"])
            other = _place(_object(rng, pool, _kinds(pool, "any"), mat, length * rng.uniform(0.7, 1.2)),
                           centre, rng.uniform(-math.pi, math.pi))
            for _ in range(8):  # touching the target, not overlapping the other neighbour
                moved = touch(target, other, rng.normal(size=2))
                if not any(_overlap(moved, q, 0.0) for q in objects[1:]):
                    objects.append(moved)
                    break
    elif cls == "border_clutter":
        objects += _border_clutter(rng, pool, camera, target, int(rng.integers(2, 5)), view_w)
    elif cls == "cast_shadows" and rng.uniform() < 0.5:  # a tall neighbour whose shadow may fall near
        tall = _place(_object(rng, pool, _kinds(pool, "tall"), _pick(rng, ["colour", "gray", "white"]),
                              length * 0.8), centre, rng.uniform(-math.pi, math.pi))
        objects.append(touch(target, tall, rng.normal(size=2), gap=rng.uniform(0.02, 0.05)))
    if cls in ("larger_than_view", "covers_view"):
        # the board's size is in views at the table: the camera's height counts from its top
        _clear_of_objects(camera, objects, margin=float(camera["position"][2]))
    _clear_of_objects(camera, objects)
    return {"id": f"{pool}-{cls}-{seed}-{index:04d}", "cls": cls, "pool": pool, "seed": int(seed),
            "index": int(index), "table": table, "camera": camera, "light": light,
            "objects": objects, "target": 0, "target_rule": rule,
            "approach": "angulated" if angulated else "top"}


def _clear_of_objects(camera: dict, objects, margin: float = 0.08) -> None:
    """Move the camera back along its axis until it is ``margin`` m above every object's top
    (the view's centre and the target stay where they are in the image)."""
    top = max(float(world_points(o)[:, 2].max()) for o in objects)
    lift = top + margin - camera["position"][2]
    if lift > 0:
        rot = np.asarray(camera["rotation"])
        camera["position"] = (np.asarray(camera["position"]) + rot[:, 2] * (lift / rot[2, 2])).tolist()
        camera["height"] = float(camera["position"][2])


def _overlap(a: dict, b: dict, gap: float) -> bool:
    """Whether the footprints of two placed objects come within ``gap`` m (2 mm cells)."""
    origin = np.asarray(a["pos"][:2])
    fa, fb = footprint(a, origin, 0.002, 800), footprint(b, origin, 0.002, 800)
    if gap > 0:
        k = 2 * int(round(gap / 0.002)) + 1
        fa = cv2.dilate(fa.astype(np.uint8), np.ones((k, k), np.uint8)).astype(bool)
    return bool((fa & fb).any())


def _border_clutter(rng, pool, camera, target, n, view_w) -> list:
    """``n`` objects centred on points of the image border, clear of the target."""
    placed, tries = [], 0
    while len(placed) < n and tries < 40:
        tries += 1
        side, t = int(rng.integers(4)), rng.uniform(0.1, 0.9)
        u, v = [(t * WIDTH, 0), (t * WIDTH, HEIGHT - 1), (0, t * HEIGHT), (WIDTH - 1, t * HEIGHT)][side]
        xy = pixel_to_table(camera, u, v)
        mat = _pick(rng, ["colour", "gray", "metallic", "white", "black"])
        obj = _place(_object(rng, pool, _kinds(pool, "any"), mat,
                             float(np.clip(rng.uniform(0.3, 0.6) * view_w, 0.05, 0.25))),
                     xy, rng.uniform(-math.pi, math.pi))
        if _overlap(obj, target, 0.015) or any(_overlap(obj, q, 0.003) for q in placed):
            continue
        placed.append(obj)
    return placed
