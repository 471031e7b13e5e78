"""The objects of the synthetic scenes (:mod:`fastorient.vision.synthetic`): polygons in object
coordinates, u along the long axis and v across, in pixels."""
from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np

KINDS = ("ellipse", "rectangle", "banana", "mug", "pen", "disc")
ELONGATED_KINDS = ("ellipse", "rectangle", "banana", "mug", "pen")

# A part: an (N, 2) polygon in object coordinates (u along the long axis, v across, pixels)
# and its RGB colour.
Part = Tuple[np.ndarray, Tuple[int, int, int]]


def ellipse_pts(a: float, b: float, n: int = 96, du: float = 0.0, dv: float = 0.0) -> np.ndarray:
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.stack([du + a * np.cos(t), dv + b * np.sin(t)], axis=1)


def rect_pts(length: float, width: float, radius: float = 0.0, du: float = 0.0,
              dv: float = 0.0) -> np.ndarray:
    hl, hw = length / 2, width / 2
    r = min(radius, hl, hw)
    if r <= 0:
        pts = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]], float)
    else:
        corners = [(hl - r, hw - r, 0), (-hl + r, hw - r, 90), (-hl + r, -hw + r, 180),
                   (hl - r, -hw + r, 270)]
        pts = []
        for cu, cv, start in corners:
            t = np.radians(np.linspace(start, start + 90, 8))
            pts.extend(zip(cu + r * np.cos(t), cv + r * np.sin(t)))
        pts = np.array(pts, float)
    return pts + [du, dv]


def shape_parts(kind: str, size: float, rng: np.random.Generator,
                colour: Tuple[int, int, int]) -> List[Part]:
    """Polygons of one object of ``kind`` with long dimension about ``size`` pixels."""
    if kind == "ellipse":
        return [(ellipse_pts(size / 2, size / 2 / rng.uniform(1.8, 3.2)), colour)]
    if kind == "disc":
        return [(ellipse_pts(size / 2, size / 2), colour)]
    if kind == "rectangle":
        width = size / rng.uniform(1.8, 3.5)
        return [(rect_pts(size, width, radius=rng.uniform(0, 6)), colour)]
    if kind == "pen":
        width = rng.uniform(13, 19)
        cap = tuple(int(c) for c in np.clip(np.array(colour) * 0.6 + 40, 0, 255))
        body = rect_pts(size, width, radius=width / 2)
        cap_part = rect_pts(size * 0.28, width + 2, radius=width / 2, du=size * 0.36)
        return [(body, colour), (cap_part, cap)]
    if kind == "banana":
        span = math.radians(rng.uniform(60, 90))       # arc angle
        radius = size / 2 / math.sin(span / 2)         # chord = size
        width = size / rng.uniform(4.0, 5.5)
        t = np.linspace(-span / 2, span / 2, 40)
        taper = width / 2 * (1 - 0.75 * (2 * t / span) ** 2)
        sag = radius * math.cos(span / 2)
        # centre line: an arc whose chord lies along u, bulging towards -v
        cu, cv = radius * np.sin(t), -(radius * np.cos(t) - sag)
        nu, nv = np.sin(t), -np.cos(t)                 # outward normal of the arc
        outer = np.stack([cu + taper * nu, cv + taper * nv], axis=1)
        inner = np.stack([cu - taper * nu, cv - taper * nv], axis=1)[::-1]
        pts = np.concatenate([outer, inner])
        mid = pts[:, 1].mean()
        pts[:, 1] -= mid
        tip = (90, 70, 30)
        tips = [(ellipse_pts(width * 0.12, width * 0.1, 12, du=cu[i], dv=cv[i] - mid), tip)
                for i in (0, -1)]
        return [(pts, colour)] + tips
    if kind == "mug":
        # side view: a body taller than wide, with a ring handle on one side
        height = size
        body_w = size / rng.uniform(1.5, 1.8)
        body = rect_pts(height, body_w, radius=4)
        ring_r = height * 0.22
        outer = ellipse_pts(ring_r, ring_r * 0.9, 48, dv=body_w / 2 + ring_r * 0.35)
        inner_hole = ellipse_pts(ring_r * 0.55, ring_r * 0.45, 32, dv=body_w / 2 + ring_r * 0.35)
        return [(outer, colour), (inner_hole, None), (body, colour)]
    raise ValueError(f"unknown kind {kind!r}; expected one of {KINDS}")
