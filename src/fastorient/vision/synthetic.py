"""Synthetic RGB scenes with ground truth, without ROS or a simulator.

Top views of objects lying on a surface, the kind of frame FastOrient sees from a wrist camera
just before the grasp: ellipses, rectangles, banana-like arcs, a mug with a handle (side view),
pens, discs; on the paper's backgrounds (beige table, white, dark cloth, a desk with a black mat,
wood, a cluttered "open lab" floor); with cast shadows, specular highlights, grayscale objects,
sensor noise and distractor objects farther from the centre than the target.

Everything is deterministic from the seed. The ground-truth angle of an object is the
second-moment axis of its rendered footprint (the quantity the detector estimates under perfect
segmentation), which for the symmetric shapes equals the geometric angle they were drawn at.

Used by the unit tests, by the interim ``make demo`` and by ``fastorient-image --samples``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

from fastorient.vision.shapes import ELONGATED_KINDS, KINDS, Part, rect_pts, shape_parts  # noqa: F401
from fastorient.vision.steps import shape_from_moments
from fastorient.vision.tables import BACKGROUNDS, make_background, smooth_noise  # noqa: F401


#: Saturated object colours (RGB) and grayscale ones.
COLOURS = ((200, 40, 40), (40, 90, 200), (30, 150, 60), (230, 200, 40), (230, 120, 30),
           (140, 50, 160), (20, 160, 170), (210, 70, 130))
GRAYS = ((15, 15, 15), (60, 60, 62), (125, 125, 125), (200, 200, 198), (245, 245, 245))

_SHIFT = 4  # sub-pixel bits for cv2.fillPoly


@dataclass
class SceneObject:
    """One rendered object and its ground truth.

    Attributes:
        kind: shape name.
        centre: ``(x, y)`` where it was placed, pixels.
        angle: geometric long-axis angle it was drawn at, radians, CCW on screen.
        colour: main RGB colour.
        mask: HxW bool footprint.
        truth_angle: second-moment axis of ``mask`` (MATLAB Orientation), radians.
        elongation: major/minor ratio of ``mask``'s second-moment ellipse.
        grayscale: the object is gray/black/white.
    """

    kind: str
    centre: Tuple[float, float]
    angle: float
    colour: Tuple[int, int, int]
    mask: np.ndarray
    truth_angle: float
    elongation: float
    grayscale: bool = False


@dataclass
class Scene:
    """A synthetic frame and what is in it. ``objects[target]`` is the one nearest the centre."""

    rgb: np.ndarray
    objects: List[SceneObject]
    target: int
    background: str
    seed: int
    notes: str = ""
    tags: Tuple[str, ...] = ()

    @property
    def target_object(self) -> SceneObject:
        """The object nearest the image centre (the one FastOrient should pick)."""
        return self.objects[self.target]

    @property
    def target_angle(self) -> float:
        """Ground-truth long-axis angle of the target, radians."""
        return self.target_object.truth_angle


@dataclass
class ObjectSpec:
    """What to draw: parts in object coordinates placed at ``centre`` with long axis ``angle``."""

    kind: str
    centre: Tuple[float, float]
    angle: float
    parts: List[Part]
    shadow: float = 0.0               # 0 = none; else darkening strength of the cast shadow
    shadow_offset: Tuple[float, float] = (10.0, 8.0)
    highlight: float = 0.0            # 0 = none; else peak whitening of a specular spot
    grayscale: bool = False
    extra: dict = field(default_factory=dict)


# --------------------------------------------------------------------------- rendering
def _to_image(pts_uv: np.ndarray, centre: Tuple[float, float], angle: float) -> np.ndarray:
    """Object (u, v) -> image (x, y); u along the long axis, CCW on screen with y down."""
    c, s = math.cos(angle), math.sin(angle)
    x = centre[0] + pts_uv[:, 0] * c + pts_uv[:, 1] * s
    y = centre[1] - pts_uv[:, 0] * s + pts_uv[:, 1] * c
    return np.stack([x, y], axis=1)


def _coverage(pts_xy: np.ndarray, shape: Tuple[int, int]) -> np.ndarray:
    canvas = np.zeros(shape, np.uint8)
    fixed = np.round(pts_xy * (1 << _SHIFT)).astype(np.int32)
    cv2.fillPoly(canvas, [fixed], 255, lineType=cv2.LINE_AA, shift=_SHIFT)
    return canvas.astype(np.float32) / 255.0


def _box(pts: np.ndarray, pad: float, w: int, h: int) -> Tuple[int, int, int, int]:
    x0 = int(max(0, math.floor(pts[:, 0].min() - pad)))
    y0 = int(max(0, math.floor(pts[:, 1].min() - pad)))
    x1 = int(min(w, math.ceil(pts[:, 0].max() + pad) + 1))
    y1 = int(min(h, math.ceil(pts[:, 1].max() + pad) + 1))
    return x0, y0, max(x0, x1), max(y0, y1)


def render(specs: Sequence[ObjectSpec], background: np.ndarray, rng: np.random.Generator,
           noise: float = 2.0, illumination: float = 0.06) -> Tuple[np.ndarray, List[np.ndarray]]:
    """Composite objects over a background.

    Each object is drawn only inside its bounding box, so a scene costs little more than its
    background and noise.

    Args:
        specs: objects, drawn in order (later ones on top).
        background: HxWx3 float32 (not modified).
        rng: randomness for shading and noise.
        noise: sensor noise standard deviation (at mid-gray), grey levels.
        illumination: amplitude of a smooth multiplicative lighting gradient.

    Returns:
        ``(rgb, masks)``: the uint8 image and each object's visible footprint (HxW bool).
    """
    h, w = background.shape[:2]
    img = background.copy()
    drawn = []
    for spec in specs:
        parts = [(_to_image(pts, spec.centre, spec.angle), colour) for pts, colour in spec.parts]
        allpts = np.concatenate([p for p, _ in parts])
        box = _box(allpts, 3, w, h)
        x0, y0, x1, y1 = box
        cov = np.zeros((y1 - y0, x1 - x0), np.float32)
        part_covs = []
        for pts, colour in parts:
            pc = _coverage(pts - [x0, y0], cov.shape)
            cov = cov * (1 - pc) if colour is None else np.maximum(cov, pc)   # None: a hole
            part_covs.append((pc, colour))
        drawn.append((box, cov, part_covs, allpts))
    # cast shadows first, so every object lies on top of its own shadow
    for spec, (box, cov, _, allpts) in zip(specs, drawn):
        if spec.shadow <= 0 or cov.size == 0:
            continue
        dx, dy = spec.shadow_offset
        sx0, sy0, sx1, sy1 = _box(allpts, 3 + 14 + abs(dx) + abs(dy), w, h)
        x0, y0, x1, y1 = box
        local = np.zeros((sy1 - sy0, sx1 - sx0), np.float32)
        local[y0 - sy0:y1 - sy0, x0 - sx0:x1 - sx0] = cov
        m = np.float32([[1, 0, dx], [0, 1, dy]])
        sh = cv2.GaussianBlur(cv2.warpAffine(local, m, local.shape[::-1]), (0, 0), 4.0)
        img[sy0:sy1, sx0:sx1] *= (1 - spec.shadow * sh)[..., None]
    masks = []
    for spec, (box, cov, part_covs, _) in zip(specs, drawn):
        x0, y0, x1, y1 = box
        full = np.zeros((h, w), bool)
        masks.append(full)
        if cov.size == 0:
            continue
        yy, xx = np.mgrid[y0:y1, x0:x1].astype(np.float32)
        # gentle shading across the object so it is not a flat colour
        gx, gy = rng.uniform(-1, 1, 2) / max(h, w) * 0.25
        shade = 1.0 + gx * (xx - spec.centre[0]) + gy * (yy - spec.centre[1])
        layer = np.zeros(cov.shape + (3,), np.float32)
        for pc, colour in part_covs:
            if colour is not None:
                layer = layer * (1 - pc[..., None]) + np.asarray(colour, np.float32) * pc[..., None]
        layer *= shade[..., None]
        if spec.highlight > 0:
            hu, hv = rng.uniform(-0.25, 0.25), rng.uniform(-0.15, 0.15)
            c, s = math.cos(spec.angle), math.sin(spec.angle)
            ys, xs = np.nonzero(cov > 0.5)
            extent = max(np.ptp(xs), np.ptp(ys), 1) if len(xs) else 1
            hx = spec.centre[0] + hu * extent * c + hv * extent * s
            hy = spec.centre[1] - hu * extent * s + hv * extent * c
            sigma = extent * rng.uniform(0.06, 0.10)
            spot = np.exp(-((xx - hx) ** 2 + (yy - hy) ** 2) / (2 * sigma ** 2)) * spec.highlight
            layer = layer * (1 - spot[..., None]) + 255.0 * spot[..., None]
        roi = img[y0:y1, x0:x1]
        img[y0:y1, x0:x1] = roi * (1 - cov[..., None]) + layer * cov[..., None]
        full[y0:y1, x0:x1] = cov > 0.5
    # later objects occlude earlier ones
    for i in range(len(masks)):
        for j in range(i + 1, len(masks)):
            masks[i] &= ~masks[j]
    if illumination > 0:
        light = 1 + illumination * np.tanh(smooth_noise(rng, (h, w), max(h, w) / 1.5))
        img *= light[..., None]
    if noise > 0:
        # shot-noise-like: weaker in the dark, so crushed blacks stay exactly 0
        sigma = noise * np.sqrt((np.maximum(img, 0) + 0.5) / 130.0)
        img += rng.standard_normal(img.shape, dtype=np.float32) * sigma
    return np.clip(img + 0.5, 0, 255).astype(np.uint8), masks


def mask_orientation(mask: np.ndarray) -> Tuple[float, float]:
    """Second-moment orientation (MATLAB convention) and elongation of a bool mask."""
    angle, major, minor = shape_from_moments(cv2.moments(mask.astype(np.uint8), binaryImage=True))
    return angle, (major / minor if minor > 0 else math.inf)


# --------------------------------------------------------------------------- scenes
def _pick_colour(rng: np.random.Generator, grayscale: bool) -> Tuple[int, int, int]:
    table = GRAYS if grayscale else COLOURS
    return tuple(int(c) for c in table[int(rng.integers(len(table)))])


def random_scene(seed: int, background: Optional[str] = None, kind: Optional[str] = None,
                 angle: Optional[float] = None, shadow: Optional[bool] = None,
                 highlight: Optional[bool] = None, grayscale: Optional[bool] = None,
                 colour: Optional[Tuple[int, int, int]] = None, n_distractors: Optional[int] = None,
                 noise: Optional[float] = None, size: Optional[float] = None,
                 shape: Tuple[int, int] = (480, 640)) -> Scene:
    """A random scene; anything not given is drawn from the seed.

    Args:
        seed: everything is deterministic from it.
        background: one of :data:`BACKGROUNDS`.
        kind: the target's shape, one of :data:`KINDS`.
        angle: the target's long-axis angle, radians (CCW on screen).
        shadow, highlight: cast shadows / a specular spot on the target.
        grayscale: the target is gray/black/white.
        colour: the target's RGB colour (overrides ``grayscale``'s choice).
        n_distractors: other objects, placed farther from the centre than the target.
        noise: sensor noise, grey levels.
        size: the target's long dimension, pixels.
        shape: ``(height, width)``.

    Returns:
        A :class:`Scene` whose ``target`` is the object nearest the centre.
    """
    rng = np.random.default_rng(seed)
    h, w = shape
    background = background or BACKGROUNDS[int(rng.integers(len(BACKGROUNDS)))]
    kind = kind or ELONGATED_KINDS[int(rng.integers(len(ELONGATED_KINDS)))]
    angle = float(rng.uniform(-math.pi / 2, math.pi / 2)) if angle is None else float(angle)
    shadow = bool(rng.random() < 0.5) if shadow is None else shadow
    highlight = bool(rng.random() < 0.3) if highlight is None else highlight
    grayscale = bool(rng.random() < 0.25) if grayscale is None else grayscale
    if n_distractors is None:
        n_distractors = int(rng.integers(3, 7) if background == "cluttered" else rng.integers(0, 3))
    noise = float(rng.uniform(1.0, 4.0)) if noise is None else float(noise)
    scale = min(h, w) / 480.0
    if size is None:
        size = rng.uniform(150, 230) if kind != "mug" else rng.uniform(120, 160)
    size *= scale
    bg = make_background(background, rng, shape)
    tags = [background, kind] + (["shadow"] if shadow else [])
    tags += ["highlight"] if highlight else []
    tags += ["grayscale"] if grayscale else []

    specs = []
    target_colour = colour or _pick_colour(rng, grayscale)
    offset = rng.uniform(0, 30 * scale)
    phi = rng.uniform(0, 2 * math.pi)
    centre = (w / 2 + offset * math.cos(phi), h / 2 + offset * math.sin(phi))
    strength = rng.uniform(0.25, 0.42)
    specs.append(ObjectSpec(kind, centre, angle, shape_parts(kind, size, rng, target_colour),
                            shadow=strength if shadow else 0.0,
                            shadow_offset=tuple(rng.uniform(6, 16, 2) * scale),
                            highlight=rng.uniform(0.6, 0.85) if highlight else 0.0,
                            grayscale=colour is None and grayscale))
    # distractors near the corners and edges, never nearer the centre than the target
    slots = [(0.14, 0.17), (0.86, 0.17), (0.14, 0.83), (0.86, 0.83), (0.5, 0.1), (0.5, 0.9),
             (0.08, 0.5), (0.92, 0.5)]
    order = rng.permutation(len(slots))[:n_distractors]
    for k in order:
        sx, sy = slots[int(k)]
        c = (sx * w + rng.uniform(-15, 15) * scale, sy * h + rng.uniform(-10, 10) * scale)
        dk = KINDS[int(rng.integers(len(KINDS)))]
        dsize = rng.uniform(60, 110) * scale
        dgray = bool(rng.random() < 0.25)
        specs.append(ObjectSpec(dk, c, float(rng.uniform(-math.pi / 2, math.pi / 2)),
                                shape_parts(dk, dsize, rng, _pick_colour(rng, dgray)),
                                shadow=strength if shadow else 0.0,
                                shadow_offset=specs[0].shadow_offset, grayscale=dgray))
    if background == "cluttered":
        specs = _clutter(rng, shape) + specs
    rgb, masks = render(specs, bg, rng, noise=noise)
    objects = []
    for spec, mask in zip(specs, masks):
        if spec.kind == "clutter":
            continue
        truth, elong = mask_orientation(mask) if mask.any() else (float("nan"), float("nan"))
        colour0 = next(c for _, c in spec.parts if c is not None)
        objects.append(SceneObject(spec.kind, spec.centre, spec.angle, colour0, mask, truth,
                                   elong, spec.grayscale))
    target = int(np.argmin([math.hypot(o.centre[0] - w / 2, o.centre[1] - h / 2)
                            for o in objects]))
    notes = (f"{kind} on {background}" + (", shadow" if shadow else "")
             + (", highlight" if highlight else "") + (", grayscale" if grayscale else "")
             + (f", {n_distractors} distractors" if n_distractors else ""))
    return Scene(rgb, objects, target, background, seed, notes, tuple(tags))


def _clutter(rng: np.random.Generator, shape: Tuple[int, int]) -> List[ObjectSpec]:
    """Small things and sheets of paper near the borders of an open-lab floor."""
    h, w = shape
    specs = []
    for _ in range(int(rng.integers(8, 14))):
        edge = int(rng.integers(4))
        along = rng.uniform(0, 1)
        depth = rng.uniform(0, 0.18)
        x = (along * w, depth * w, along * w, (1 - depth) * w)[edge]
        y = (depth * h, along * h, (1 - depth) * h, along * h)[edge]
        length = rng.uniform(8, 40)
        pts = rect_pts(length, length / rng.uniform(1, 4))
        gray = rng.random() < 0.4
        specs.append(ObjectSpec("clutter", (x, y), float(rng.uniform(0, math.pi)),
                                [(pts, _pick_colour(rng, gray))]))
    # a cable
    t = np.linspace(0, 1, 30)
    y0 = rng.uniform(0.05, 0.2) * h
    pts_top = np.stack([t * w * 0.6 - w * 0.3, 6 * np.sin(t * 9)], axis=1)
    cable = np.concatenate([pts_top + [0, -2], (pts_top + [0, 2])[::-1]])
    specs.append(ObjectSpec("clutter", (w * 0.5, y0), 0.0, [(cable, (30, 30, 30))]))
    return specs


def sample_scenes(seed: int = 0) -> List[Scene]:
    """A fixed tour of the generator: every kind and background, shadows, highlights, grays.

    Used by the interim demo and ``fastorient-image --samples``.
    """
    plan = [
        dict(background="beige", kind="banana", shadow=True),
        dict(background="white", kind="pen", highlight=True),
        dict(background="dark", kind="rectangle", grayscale=False),
        dict(background="desk", kind="ellipse", grayscale=True),
        dict(background="wood", kind="mug", shadow=True),
        dict(background="cluttered", kind="pen"),
        dict(background="beige", kind="rectangle", grayscale=True, shadow=True),
        dict(background="white", kind="banana", n_distractors=2),
        dict(background="dark", kind="ellipse", highlight=True),
        dict(background="desk", kind="pen", shadow=True),
        dict(background="wood", kind="banana", highlight=True),
        dict(background="beige", kind="disc"),
    ]
    rng = np.random.default_rng(seed)
    scenes = []
    for i, kw in enumerate(plan):
        kw.setdefault("angle", float(rng.uniform(-math.pi / 2, math.pi / 2)))
        scenes.append(random_scene(seed * 1000 + i, **kw))
    return scenes
