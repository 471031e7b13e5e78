"""Improved mode's binarisation: the pixels that fit none of the background models.

Split out of :mod:`fastorient.vision.steps`, which re-exports :func:`foreground_mask`.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

from fastorient.vision.background import BackgroundModel, band_index
from fastorient.vision.kernels import SQUARE, ellipse

# bits of a model's brightness classes (see _classes)
_BAND, _TEXTURE, _SHADE = 1, 2, 4


def _quantised(v: float, up: bool) -> int:
    return int(min(255, max(0, math.ceil(v) if up else math.floor(v))))


def _classes(rgb: np.ndarray, m: BackgroundModel) -> np.ndarray:
    """One model's classes of every pixel (uint8 bits): _BAND inside the model's band (shadows
    and highlights included), _TEXTURE inside its texture band, _SHADE inside the band and
    darker than the texture; 0 for a pixel off the model's chromaticity.

    One affine ``cv2.transform`` into the model's frame (brightness halved to fit 0..255, chroma
    offset by 128), one ``cv2.inRange`` on the chroma and a look-up table on the brightness.
    """
    affine = np.zeros((3, 4), np.float64)
    affine[0, :3] = m.frame[0] / 2.0
    affine[1:, :3] = m.frame[1:]
    affine[1:, 3] = 128.0
    coords = cv2.transform(rgb, affine)
    chroma = cv2.inRange(coords, (0.0, float(_quantised(128.0 + m.low[1], False)),
                                  float(_quantised(128.0 + m.low[2], False))),
                         (255.0, float(_quantised(128.0 + m.high[1], True)),
                          float(_quantised(128.0 + m.high[2], True))))
    low, high = _quantised(m.low[0] / 2.0, False), _quantised(m.high[0] / 2.0, True)
    t_low, t_high = _quantised(m.texture_low / 2.0, False), _quantised(m.texture_high / 2.0, True)
    shade_high = _quantised(m.texture_low / 2.0, True)
    lut = np.zeros(256, np.uint8)
    lut[low:high + 1] |= _BAND
    lut[t_low:t_high + 1] |= _TEXTURE
    lut[low:shade_high + 1] |= _SHADE
    return cv2.bitwise_and(cv2.LUT(cv2.extractChannel(coords, 0), lut), chroma)


def _in_band(rgb: np.ndarray, m: BackgroundModel) -> np.ndarray:
    """The pixels of ``rgb`` in model ``m``'s band (uint8 0/255)."""
    return cv2.compare(cv2.bitwise_and(_classes(rgb, m), _BAND), 0, cv2.CMP_GT)


def darker_table(rgb: np.ndarray, models: Sequence[BackgroundModel], ratio: float) -> np.ndarray:
    """Pixels in a background model's band (its chromaticity, shadows included) and darker
    than ``ratio`` times its brightness: the table in shade (uint8 0/255)."""
    out = None
    for m in models:
        band = _in_band(rgb, m)
        # brightness along the model's colour, halved to fit 0..255 as in _classes
        bright = cv2.transform(rgb, (m.frame[:1] / 2.0).astype(np.float32))
        darker = cv2.compare(bright, ratio * float(m.frame[0] @ m.colour) / 2.0, cv2.CMP_LT)
        shade = cv2.bitwise_and(band, darker)
        out = shade if out is None else cv2.bitwise_or(out, shade)
    return out


#: The centre patch that :func:`drop_target_colours` looks at: this fraction of the shorter side
#: wide; a border colour is the target's when this share of the patch is in its band.
CENTRE_FRACTION = 0.08
CENTRE_SHARE = 0.6
#: A dark border colour (brightness along the colour under FLAT_DARK) whose brightness spreads
#: over less than MIN_DROPPED_SPREAD grey levels is flat and evenly lit: a desk mat or a cloth,
#: never left out (an empty mat under the centre is not a target). An object near enough to fill
#: the view is mostly shaded across its faces and curves; a flat dark one is taken for a mat.
MIN_DROPPED_SPREAD = 20.0
FLAT_DARK = 100.0


def drop_target_colours(rgb: np.ndarray, models: Sequence[BackgroundModel],
                        keep_main: bool = False) -> Tuple[List[BackgroundModel], bool]:
    """The background models less the colours of a target that reaches the image border.

    Near the end of an approach the target fills much of the view and crosses the border, where
    the background model samples it: its colour would then be background and only its rim or
    highlight found. A border colour is the target's when the image centre has it
    (:data:`CENTRE_SHARE` of the centre patch in its band) and the pixels of that colour
    connected to the centre reach the border; a table's second colour under an empty centre
    (tiles, planks) is cut off from the border by the first. A second colour that fills the
    centre patch is also the target's when the main colour is not there (under
    1 - CENTRE_SHARE of the patch): the border band showed it on another object of the
    target's colour cut by the border (clutter), and taken for the table's it would hide the
    target. At least one model stays.

    Args:
        keep_main: never leave out the first (main) border colour: when an object was found
            away from the centre, the main colour under the centre is the table.

    Returns:
        ``(models, dropped)``: ``dropped`` is True when a colour was left out (the target may
        then be larger than ``Params.max_area_fraction`` of the frame).
    """
    if len(models) < 2:
        return list(models), False
    h, w = rgb.shape[:2]
    r = max(1, int(round(CENTRE_FRACTION * min(h, w) / 2)))
    y0, y1, x0, x1 = h // 2 - r, h // 2 + r, w // 2 - r, w // 2 + r
    kept, dropped = [], False
    main_at_centre = None
    for i, m in enumerate(models):
        if (keep_main and i == 0) or (m.spread < MIN_DROPPED_SPREAD
                                      and float(m.frame[0] @ m.colour) < FLAT_DARK):
            kept.append(m)
            continue
        patch = _in_band(rgb[y0:y1, x0:x1], m)
        if cv2.countNonZero(patch) < CENTRE_SHARE * patch.size:
            kept.append(m)
            continue
        if i > 0:
            if main_at_centre is None:
                main = _in_band(rgb[y0:y1, x0:x1], models[0])
                main_at_centre = cv2.countNonZero(main) >= (1.0 - CENTRE_SHARE) * main.size
            if not main_at_centre:  # clutter of the target's colour on the border
                dropped = True
                continue
        band = _in_band(rgb, m)
        patch = band[y0:y1, x0:x1]
        # the band's pixels connected to the centre (flood fill of the 255s from there)
        seed = tuple(int(v) for v in np.argwhere(patch > 0)[0][::-1] + (x0, y0))
        cv2.floodFill(band, None, seed, 128, flags=4)
        reaches = (np.any(band[0] == 128) or np.any(band[-1] == 128) or np.any(band[:, 0] == 128)
                   or np.any(band[:, -1] == 128))
        if reaches:
            dropped = True
        else:
            kept.append(m)
    if not kept:
        return list(models), False
    return kept, dropped


#: A darker ambiguous region that touches an object is that object's cast shadow unless it
#: reaches farther from the object than this many times the square root of its own area: a
#: shadow hugs its caster (a strip along a pen, a crescent beside a mug), a gray part of the
#: object sticks out of it (scissors' blades from their rings, a screwdriver's shaft).
SHADOW_REACH = 1.0


def foreground_mask(rgb: np.ndarray, models: Sequence[BackgroundModel],
                    min_weak_area: int = 0) -> np.ndarray:
    """Pixels that fit none of the background models (improved mode's binarisation).

    Replaces the paper's paint + Otsu(S) AND Otsu(V): a grayscale object differs from a coloured
    background in chromaticity and from a gray one in brightness, so nothing needs painting.
    A pixel with a background's chromaticity is

    - background when its brightness is within the border's own texture band;
    - *ambiguous* when it is darker (down to ``shadow_ratio``) or brighter (up to
      ``highlight_ratio``) than that: a shadow or a highlight -- or a gray object on a gray
      floor. A brighter ambiguous region is an object (nothing casts light). A darker one that
      touches a clear foreground region is that object's shadow (cast shadows start at their
      caster) and stays background, unless it reaches far out of it (:data:`SHADOW_REACH`: a
      gray part of the object); one that stands alone is an object. This keeps shadows out of
      the target yet finds a gray mug on concrete and the steel blades of red-handled scissors.

    Each model is one affine ``cv2.transform`` into its frame (uint8, brightness halved to fit
    0..255, chroma offset by 128) (:func:`_classes`); the ambiguous regions are labelled
    only when there are at least ``min_weak_area`` ambiguous pixels.

    Args:
        rgb: HxWx3 uint8.
        models: from :func:`background_models`.
        min_weak_area: smallest number of ambiguous pixels worth labelling.

    Returns:
        uint8 0/255 mask of the foreground.
    """
    classes = None
    for m in models:
        c = _classes(rgb, m)
        classes = c if classes is None else cv2.bitwise_or(classes, c)
    band_bg = cv2.compare(cv2.bitwise_and(classes, _BAND), 0, cv2.CMP_GT)
    texture_bg = cv2.compare(cv2.bitwise_and(classes, _TEXTURE), 0, cv2.CMP_GT)
    dark = cv2.compare(cv2.bitwise_and(classes, _SHADE), 0, cv2.CMP_GT)
    strong = cv2.bitwise_not(band_bg)
    weak = cv2.bitwise_and(band_bg, cv2.bitwise_not(texture_bg))
    if cv2.countNonZero(weak) < max(1, min_weak_area):
        return strong
    weak = cv2.morphologyEx(weak, cv2.MORPH_OPEN, ellipse(3))
    dark = cv2.bitwise_and(weak, dark)
    bright = cv2.bitwise_and(weak, cv2.bitwise_not(dark))
    objects = cv2.bitwise_or(strong, bright)
    shadows = _shadows(dark, objects)
    if shadows is None:
        return cv2.bitwise_or(objects, dark)
    return cv2.bitwise_or(objects, cv2.bitwise_and(dark, cv2.bitwise_not(shadows)))


def _shadows(dark: np.ndarray, objects: np.ndarray):
    """The darker ambiguous regions that are cast shadows (uint8 0/255), or None for none.

    Worked out at half the mask's resolution (the regions are blobs of at least the smallest
    object's area; the reach test is scale-free), then brought back to the mask's size.
    """
    height, width = dark.shape
    size = (max(1, width // 2), max(1, height // 2))
    dark_s = cv2.resize(dark, size, interpolation=cv2.INTER_NEAREST)
    n, labels, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        dark_s, 8, cv2.CV_32S, cv2.CCL_GRANA)
    if n <= 1:
        return None
    # casters are clear foreground regions, not specks (terrazzo chips, noise)
    casters = cv2.morphologyEx(cv2.resize(objects, size, interpolation=cv2.INTER_NEAREST),
                               cv2.MORPH_OPEN, ellipse(3))
    touching = np.unique(labels[cv2.bitwise_and(cv2.dilate(casters, ellipse(3)), dark_s) > 0])
    touching = touching[touching > 0]
    if touching.size == 0:
        return None
    shadow = np.zeros(n, np.uint8)
    h_s, w_s = dark_s.shape
    for label in touching:
        x, y, w, h, area = (int(v) for v in stats[label])
        # how far the region reaches out of the objects (pixels), over its box and a margin
        x0, y0 = max(0, x - 2), max(0, y - 2)
        x1, y1 = min(w_s, x + w + 2), min(h_s, y + h + 2)
        reach = cv2.distanceTransform(cv2.bitwise_not(casters[y0:y1, x0:x1]), cv2.DIST_L2, 3)
        # (numpy: OpenCV takes a ROI of four or fewer pixels for a scalar)
        inside = (labels[y0:y1, x0:x1] == label).view(np.uint8)
        if cv2.minMaxLoc(reach, inside)[1] <= SHADOW_REACH * math.sqrt(area):
            shadow[label] = 255
    if not shadow.any():
        return None
    # the shadows back at full size, a pixel wider so that their edges go with them
    back = cv2.resize(shadow[labels], (width, height), interpolation=cv2.INTER_NEAREST)
    return cv2.dilate(back, ellipse(3))


# Edge cue (improved mode's fallback): a gray, white or metallic object on a table of its own
# brightness and hue is in the colour bands of the table, yet its outline is a sharper step than
# anything in the table's own texture. The threshold is EDGE_FACTOR times the EDGE_PERCENTILE of
# the gradient on the image border (the table), at least EDGE_MIN grey levels.
EDGE_FACTOR = 2.0
EDGE_PERCENTILE = 95.0
EDGE_MIN = 6.0


#: The edge cue's ``(gradient, threshold)`` of an image (:func:`edge_gradient`).
Edges = Tuple[np.ndarray, float]


def edge_gradient(rgb: np.ndarray, border_fraction: float, smooth: bool = True) -> Edges:
    """The edge cue's gradient image and its threshold: ``(gradient, threshold)``.

    The gray level (3x3 box-smoothed unless not ``smooth``), its 3x3 morphological gradient
    (uint8), and the threshold set by the border's own gradients (:data:`EDGE_FACTOR` times
    their :data:`EDGE_PERCENTILE`, at least :data:`EDGE_MIN`).
    """
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    if smooth:
        gray = cv2.blur(gray, (3, 3))
    grad = cv2.morphologyEx(gray, cv2.MORPH_GRADIENT, SQUARE)
    return grad, _border_threshold(grad, border_fraction)


#: The colour-opponent channels R - G and B - G of an RGB image, offset to mid-gray, and a third
#: channel of zeros: OpenCV's transform into three channels is ten times faster than into two
#: (the same integers: the coefficients are whole numbers).
_OPPONENT = np.array([[1, -1, 0, 128], [0, -1, 1, 128], [0, 0, 0, 0]], np.float32)


def chroma_gradient(rgb: np.ndarray, border_fraction: float) -> Tuple[np.ndarray, float]:
    """:func:`edge_gradient` of colour without brightness: ``(gradient, threshold)``.

    The larger of the 3x3 morphological gradients of the two colour-opponent channels R - G and
    B - G (3x3 box-smoothed, uint8), and the threshold set by the border's own, as the edge
    cue's. A step of hue where the gray level hardly changes (a pink mug on brown wood) is an
    edge here; shading and highlights of a gray, white or black object are not.
    """
    opponent = cv2.transform(cv2.blur(rgb, (3, 3)), _OPPONENT)
    rg, bg, _ = cv2.split(cv2.morphologyEx(opponent, cv2.MORPH_GRADIENT, SQUARE))
    grad = cv2.max(rg, bg)
    return grad, _border_threshold(grad, border_fraction)


def _border_threshold(grad: np.ndarray, border_fraction: float) -> float:
    """:data:`EDGE_FACTOR` times the :data:`EDGE_PERCENTILE` of ``grad`` on the border band
    (without the outermost pixels, where a 3x3 gradient sees the image's edge), at least
    :data:`EDGE_MIN`."""
    h, w = grad.shape
    border = grad.reshape(-1)[band_index(h, w, max(2, int(round(border_fraction * min(h, w)))), 1)]
    return max(EDGE_MIN, EDGE_FACTOR * _percentile(border, EDGE_PERCENTILE))


#: Up to this many values a partition finds a percentile fastest; beyond, a histogram (a
#: partition of a large border's many equal values is slow).
_PARTITION_MAX = 4096


def _percentile(values: np.ndarray, q: float) -> float:
    """``np.percentile(values, q)`` (linear) of uint8 ``values``, from the two order statistics
    around the rank (a partition, or the cumulative counts of a histogram); 0 for none."""
    n = values.size
    if n == 0:
        return 0.0
    at = q / 100.0 * (n - 1)
    lo = int(math.floor(at))
    if n <= _PARTITION_MAX:
        part = np.partition(values, lo)
        v_lo = float(part[lo])
        v_hi = float(part[lo + 1:].min()) if lo + 1 < n else v_lo
    else:
        cum = np.cumsum(np.bincount(values, minlength=256))
        v_lo, v_hi = (float(v) for v in np.searchsorted(cum, [lo, min(lo + 1, n - 1)], side="right"))
    return v_lo + (v_hi - v_lo) * (at - lo)


def edge_mask(rgb: np.ndarray, border_fraction: float, close_kernel: int,
              open_kernel: int, edges: Optional[Edges] = None) -> np.ndarray:
    """Regions enclosed by outlines sharper than the table's texture (uint8 0/255).

    The edges of :func:`edge_gradient` above its threshold, a closing of ``close_kernel`` to
    join the outline's gaps, holes filled, and an opening of ``open_kernel`` that removes the
    lines which enclose nothing (wood grain, veins, cables).

    Args:
        rgb: HxWx3 uint8 (the working-scale image).
        border_fraction: width of the border band, as a fraction of the shorter side.
        close_kernel, open_kernel: elliptical kernel diameters, pixels (0 skips).
        edges: :func:`edge_gradient` of ``rgb`` when the caller has it (computed here otherwise).

    Returns:
        The mask; all zero when the table's texture is as sharp as any outline.
    """
    grad, threshold = edges or edge_gradient(rgb, border_fraction)
    _, edges = cv2.threshold(grad, threshold, 255, cv2.THRESH_BINARY)
    if close_kernel:
        edges = cv2.morphologyEx(edges, cv2.MORPH_CLOSE, ellipse(close_kernel))
    padded = cv2.copyMakeBorder(edges, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    cv2.floodFill(padded, None, (0, 0), 128, flags=4)
    filled = cv2.compare(padded[1:-1, 1:-1], 128, cv2.CMP_NE)
    if open_kernel:
        filled = cv2.morphologyEx(filled, cv2.MORPH_OPEN, ellipse(open_kernel))
    return filled
