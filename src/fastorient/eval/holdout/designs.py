"""Materials, the holdout pool's objects (pybullet_data meshes and tools built from primitives)
and the tuning pool's objects (the project's :data:`fastorient.sim.objects.OBJECTS`, recoloured).

Every maker takes a seeded ``rng``, a material and a length (m, the longest side) and returns an
object dict (see :mod:`fastorient.eval.holdout.geometry`). Materials: ``gray``, ``metallic``
(gray with a strong specular colour, built two-tone: a bright and a dark face), ``white``,
``black``, ``colour`` (a saturated hue) and ``natural`` (a mesh's own texture or a design's own
colours).
"""
from __future__ import annotations

import colorsys
import math

import numpy as np

from fastorient.eval.holdout.geometry import ALONG_X, euler_quat, extent, part, quat_matrix, yaw_quat
from fastorient.eval.holdout.sources import HOLDOUT_MESHES, MESH_AXIS_SCALE, mesh_vertices

NO_ROT = (0.0, 0.0, 0.0, 1.0)
MATERIALS = ("gray", "metallic", "white", "black", "colour", "natural")


def paint(rng, material: str, tone: str = "") -> tuple[list, list]:
    """(rgba, specular colour) of ``material``; ``tone`` "bright"/"dark" for two-tone metal."""
    if material == "gray":
        g = rng.uniform(0.33, 0.68)
        return [g, g, g * rng.uniform(0.97, 1.03), 1], [0.2] * 3
    if material == "metallic":
        lo, hi = {"bright": (0.72, 0.92), "dark": (0.22, 0.40)}.get(tone, (0.45, 0.72))
        g = rng.uniform(lo, hi)
        return [g, g, min(1.0, g * 1.03), 1], [rng.uniform(0.85, 1.0)] * 3
    if material == "white":
        g = rng.uniform(0.88, 0.98)
        return [g, g, g * rng.uniform(0.98, 1.0), 1], [0.25] * 3
    if material == "black":
        g = rng.uniform(0.03, 0.12)
        return [g, g, g * 1.05, 1], [0.35] * 3
    h, s, v = rng.uniform(0, 1), rng.uniform(0.55, 0.95), rng.uniform(0.5, 0.95)
    return [*colorsys.hsv_to_rgb(h, s, v), 1], [rng.uniform(0.1, 0.5)] * 3


def _obj(name, source, material, parts) -> dict:
    return {"name": name, "source": source, "material": material, "parts": parts}


def _two_tone(rng, material):
    """(main, accent) paints: bright/dark faces for metal, the same paint otherwise."""
    if material == "metallic":
        return paint(rng, material, "bright"), paint(rng, material, "dark")
    main = paint(rng, material)
    return main, main


def _ring(cx, cy, radius, thick, paint_, n=10) -> list:
    parts = []
    for k in range(n):
        a = 2 * math.pi * k / n
        seg = 2 * radius * math.sin(math.pi / n) * 1.1
        parts.append(part("box", (seg / 2, thick / 2, 0.0015), (cx + radius * math.cos(a),
                          cy + radius * math.sin(a), 0.0015), yaw_quat(a + math.pi / 2), *paint_))
    return parts


# ------------------------------------------------------------------ holdout designs (primitives)
def rod(rng, material, length):
    main, accent = _two_tone(rng, material)
    r = rng.uniform(0.005, 0.012)
    parts = [part("cylinder", (r, length), (0, 0, r), ALONG_X, *accent)]
    # A reflection along the top: the bright face of a steel rod.
    parts.append(part("box", (length / 2, r * 0.35, 0.0004), (0, 0, 2 * r), NO_ROT, *main))
    return _obj("rod", "design:rod", material, parts)


def knife(rng, material, length):
    main, accent = _two_tone(rng, material)
    handle = paint(rng, rng.choice(["black", "colour", "gray"]))
    hl, bl, w = 0.4 * length, 0.6 * length, rng.uniform(0.012, 0.022)
    return _obj("knife", "design:knife", material, [
        part("box", (hl / 2, w / 2 * 0.8, 0.006), (-bl / 2, 0, 0.006), NO_ROT, *handle),
        part("box", (bl / 2, w / 2 * 0.6, 0.0008), (hl / 2, w * 0.2, 0.0008), NO_ROT, *main),
        part("box", (bl / 2, w / 2 * 0.4, 0.0008), (hl / 2, -w * 0.3, 0.0008), NO_ROT, *accent)])


def scissors(rng, material, length):
    main, accent = _two_tone(rng, material)
    grip = paint(rng, rng.choice([material, "black", "colour"]))
    bl, a = 0.6 * length, math.radians(rng.uniform(3, 8))
    parts = []
    for sgn, pnt in ((1, main), (-1, accent)):
        parts.append(part("box", (bl / 2, 0.005, 0.0012),
                          (bl / 2 * math.cos(a) - 0.05 * length, sgn * bl / 2 * math.sin(a), 0.002),
                          yaw_quat(sgn * a), *pnt))
        parts += _ring(-0.25 * length, sgn * 0.09 * length, 0.06 * length, 0.006, grip)
        # the shank from the pivot to the ring
        parts.append(part("box", (0.09 * length, 0.004, 0.0012),
                          (-0.13 * length, sgn * 0.036 * length, 0.0012), yaw_quat(-sgn * 0.42), *grip))
    return _obj("scissors", "design:scissors", material, parts)


def forceps(rng, material, length):
    main, accent = _two_tone(rng, material)
    al, a = 0.88 * length, math.radians(rng.uniform(1.5, 4))
    parts = []
    for sgn, pnt in ((1, main), (-1, accent)):
        parts.append(part("box", (al / 2, 0.0025, 0.0015),
                          (length / 2 - al / 2 * math.cos(a), sgn * al / 2 * math.sin(a), 0.0015),
                          yaw_quat(-sgn * a), *pnt))
        parts += _ring(-length / 2 + 0.07 * length, sgn * 0.07 * length, 0.055 * length, 0.004, pnt)
    parts.append(part("box", (0.012, 0.006, 0.003), (0.0, 0, 0.003), NO_ROT, *accent))
    return _obj("forceps", "design:forceps", material, parts)


def screwdriver(rng, material, length):
    shaft = paint(rng, "metallic" if material in ("colour", "natural") else material)
    handle = paint(rng, material if material != "natural" else "colour")
    r = rng.uniform(0.011, 0.017)
    hl = 0.4 * length
    return _obj("screwdriver", "design:screwdriver", material, [
        part("cylinder", (r, hl), (-length / 2 + hl / 2, 0, r), ALONG_X, *handle),
        part("cylinder", (0.0032, length - hl), (hl / 2, 0, r), ALONG_X, *shaft)])


def wrench(rng, material, length):
    main, accent = _two_tone(rng, material)
    w = rng.uniform(0.012, 0.02)
    return _obj("wrench", "design:wrench", material, [
        part("box", (0.42 * length, w / 2, 0.003), (-0.06 * length, 0, 0.003), NO_ROT, *main),
        part("box", (0.05 * length, 1.4 * w, 0.004), (0.43 * length, 0, 0.004), NO_ROT, *accent),
        part("box", (0.05 * length, 1.2 * w, 0.004), (-0.45 * length, 0, 0.004), NO_ROT, *accent)])


def bar(rng, material, length, width=None):
    width = width if width is not None else length * rng.uniform(0.15, 0.45)
    h = rng.uniform(0.006, 0.04)
    main, accent = _two_tone(rng, material)
    parts = [part("box", (length / 2, width / 2, h / 2), (0, 0, h / 2), NO_ROT, *main)]
    if material == "metallic":  # a dark bevel along one long edge
        parts.append(part("box", (length / 2, width / 8, 0.0005), (0, -width * 3 / 8, h), NO_ROT, *accent))
    return _obj("bar", "design:bar", material, parts)


def bottle(rng, material, length):
    body = paint(rng, material)
    cap = paint(rng, rng.choice(["white", "black", "colour"]))
    r = length * rng.uniform(0.12, 0.2)
    return _obj("bottle", "design:bottle", material, [
        part("cylinder", (r, 0.72 * length), (-0.14 * length, 0, r), ALONG_X, *body),
        part("cylinder", (r * 0.45, 0.2 * length), (0.32 * length, 0, r), ALONG_X, *body),
        part("cylinder", (r * 0.5, 0.08 * length), (0.46 * length, 0, r), ALONG_X, *cap)])


def tube(rng, material, length):
    r = rng.uniform(0.01, 0.025)
    return _obj("tube", "design:tube", material,
                [part("capsule", (r, length - 2 * r), (0, 0, r), ALONG_X, *paint(rng, material))])


def disk(rng, material, length):
    h = rng.uniform(0.005, 0.03)
    return _obj("disk", "design:disk", material,
                [part("cylinder", (length / 2, h), (0, 0, h / 2), NO_ROT, *paint(rng, material))])


DESIGNS = {"rod": rod, "knife": knife, "scissors": scissors, "forceps": forceps,
           "screwdriver": screwdriver, "wrench": wrench, "bar": bar, "bottle": bottle,
           "tube": tube, "disk": disk}
#: The designs that look like instruments and tools (the metallic and gray classes).
TOOL_DESIGNS = ("rod", "knife", "scissors", "forceps", "screwdriver", "wrench", "bar")


def mesh_object(rng, name: str, material: str, length: float) -> dict:
    """A pybullet_data mesh standing or lying as it rests, its longest side ``length`` m."""
    file, texture, rpy, _ = HOLDOUT_MESHES[name]
    orn = euler_quat(*rpy)
    axis_scale = np.asarray(MESH_AXIS_SCALE.get(name, (1.0, 1.0, 1.0)))
    v = mesh_vertices(file) * axis_scale @ quat_matrix(orn).T
    s = length / float(np.ptp(v, axis=0).max())  # its longest side, height included
    if texture and material == "natural":
        rgba, spec = [1, 1, 1, 1], [0.2] * 3
    else:
        rgba, spec = paint(rng, "colour" if material == "natural" else material)
        texture = None
    p = part("mesh", [0], (0, 0, 0), orn, rgba, spec, file=file, texture=texture,
             scale=[float(v) for v in axis_scale * s])
    return _obj(name, "pybullet_data:" + file, material, [p])


# ------------------------------------------------------------------ tuning objects (the project's)
#: An object stretched to a length and a width (a board larger than the view) keeps at most this
#: many times its own thickness. Scaled as a whole, a sponge or a box stretched past the view
#: stood 15-30 cm tall; the camera, lifted clear of it, saw its top face from so near that the
#: face covered the whole view (9 of the tuning pool's 60 "larger than the view" scenes).
BOARD_THICKNESS_SCALE = 2.0


def project_object(rng, name: str, material: str, length: float, width: float | None = None,
                   scale_range=(0.6, 2.0)) -> dict:
    """The project's object ``name`` scaled to ``length`` m and recoloured with ``material``
    (``natural``: its own colours), its scale kept within ``scale_range`` (None: free). Metallic objects get their parts alternately bright/dark."""
    from fastorient.sim.objects import OBJECTS
    spec = OBJECTS[name]
    parts = []
    for k, src in enumerate(spec.parts):
        pos = np.array(src.pos) - np.array(spec.center)
        size = list(src.size)
        parts.append(part(src.shape, size, pos, src.orn, list(src.rgba), [0.15] * 3))
    obj = _obj(name, "objects:" + name, material, parts)
    ex, ey = extent(obj)
    if ey > ex:  # its long side onto x
        for p in obj["parts"]:
            p["pos"] = [p["pos"][1], -p["pos"][0], p["pos"][2]]
            p["orn"] = _compose(yaw_quat(-math.pi / 2), p["orn"])
        ex, ey = ey, ex
    s = length / ex if ex > 0 else 1.0
    if scale_range is not None:  # a mug stays a mug: at most twice its own size
        s = float(np.clip(s, *scale_range))
    # width: stretch across (boxes only keep their shape exactly; the scale is per part axis),
    # and the thickness at most BOARD_THICKNESS_SCALE times its own
    sy = (width / ey if width else s) if ey > 0 else s
    sz = min(s, BOARD_THICKNESS_SCALE)
    tones = ("bright", "dark")
    for k, p in enumerate(obj["parts"]):
        if p["shape"] == "box" and width:
            rot = np.abs(quat_matrix(p["orn"]))
            scale_obj = np.array([s, sy, sz])
            p["size"] = [float(v) for v in np.asarray(p["size"]) * (rot.T @ scale_obj)]
            p["pos"] = [p["pos"][0] * s, p["pos"][1] * sy, p["pos"][2] * sz]
        else:
            p["size"] = [v * s for v in p["size"]]
            p["pos"] = [v * s for v in p["pos"]]
        if material != "natural":
            p["rgba"], p["spec"] = paint(rng, material, tones[k % 2])
    return obj


def _compose(q1, q2):
    x1, y1, z1, w1 = q1
    x2, y2, z2, w2 = q2
    return [w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2]


#: Project objects by kind, for the tuning pool's stand-ins of the holdout designs.
PROJECT_TOOLS = ("knife", "fork", "spoon", "scissors", "red_tool", "pen", "marker", "toothbrush",
                 "remote", "stapler", "phone", "glue_stick", "carrot", "banana", "red_bottle")
PROJECT_BOARDS = ("box", "phone", "glasses_case", "wallet", "sponge", "remote")
PROJECT_ANY = PROJECT_TOOLS + ("box", "glasses_case", "wallet", "sponge", "orange", "apple",
                               "blue_mug", "can", "cup", "tape_roll")
HOLDOUT_ANY = ("rod", "knife", "scissors", "forceps", "screwdriver", "wrench", "bar", "bottle",
               "tube")

