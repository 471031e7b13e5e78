"""FastOrient: the target object's orientation and the gripper angle from RGB frames.

``FastOrient.detect`` runs Algorithm 1 of the paper on one frame, ``FastOrient.estimate`` over
several (the paper uses 15) and takes the median (``FastOrient.combine`` does the median from
detections already made).

Garbage is not an object (:mod:`fastorient.vision.evidence`): a frame smaller than 32x32 is
rejected with ``ValueError``, and a target that does not stand out from the ring around it by
more than a few times the pixel noise (random bytes, at any frame size) is not found.

Paper mode (``Params(mode="paper")``), at full resolution::

    paint grayscale green -> HSV -> Otsu(S) AND Otsu(V) -> remove small areas -> fill holes
    -> open, close -> regions -> nearest to centre -> plain median -> perpendicular

Improved mode (default), at a third of the resolution (orientation is scale invariant)::

    border background model -> pixels off the background (shadow/highlight tolerant; gray
    parts kept, cast shadows left out) -> open, close -> outer contours (= holes filled) within
    [min, max] area -> the nearest to the centre (one covering it first), of three, that stands
    out (else: without the border colours of a target reaching the border; else: the edge cue)
    -> a colour target completed by the outline around it (:mod:`fastorient.vision.outline`)
    -> touching objects split -> a partly found target flooded (:mod:`fastorient.vision.flood`)
    -> its second moments -> axial median -> perpendicular; ``is_round`` flag

In improved mode the opening runs before the hole filling, so that thin lines (tile grout, wood
grain, cables) cannot close rings that the filling would turn into slabs, and the regions larger
than ``max_area_fraction`` of the frame are background, but for a target reaching the border
(:mod:`fastorient.vision.target`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable, List, Optional, Tuple

import cv2
import numpy as np

from fastorient.vision import pixels, steps, target_net
from fastorient.vision.evidence import check_frame_size, stands_out
from fastorient.vision.target import improved_target
from fastorient.vision.axial import axial_median, axial_spread, plain_median, plain_spread
from fastorient.vision.params import Params

NAN = float("nan")


@dataclass(eq=False)
class Detection:
    """The result of :meth:`FastOrient.detect` on one frame.

    Attributes:
        found: whether a target was found; when False the angles, centroid and elongation are
            NaN, ``area`` is 0 and ``mask`` is all False.
        object_angle: long axis, radians in (-pi/2, pi/2], from image +x counter-clockwise as
            seen on screen (MATLAB regionprops Orientation).
        gripper_angle: the perpendicular axis, radians in (-pi/2, pi/2].
        centroid: ``(x, y)`` pixels in the input frame.
        bbox: ``(x, y, w, h)`` pixels in the input frame.
        area: pixels of ``mask``.
        mask: HxW bool, the target only.
        elongation: major/minor axis ratio of the second-moment ellipse.
        is_round: elongation below ``Params.round_elongation`` (improved mode; always False in
            paper mode, which has no such rule).
        major_axis, minor_axis: second-moment ellipse axis lengths, input-frame pixels.
        n_regions: regions that passed the area filter (the target is one of them).
    """

    found: bool
    object_angle: float = NAN
    gripper_angle: float = NAN
    centroid: Tuple[float, float] = (NAN, NAN)
    bbox: Tuple[int, int, int, int] = (0, 0, 0, 0)
    area: int = 0
    mask: Optional[np.ndarray] = None
    elongation: float = NAN
    is_round: bool = False
    major_axis: float = NAN
    minor_axis: float = NAN
    n_regions: int = 0


@dataclass(eq=False)
class Estimate:
    """The result of :meth:`FastOrient.estimate` over several frames.

    Attributes:
        found: at least one frame had a target.
        object_angle: median long axis over the frames with a target (axial median in improved
            mode, the paper's plain median in paper mode); NaN when not found.
        gripper_angle: perpendicular to ``object_angle``.
        spread: how much the frames disagree, radians (axial circular standard deviation in
            improved mode, plain standard deviation in paper mode); NaN when not found.
        n_found: frames with a target.
        detections: every frame's :class:`Detection`, in order.
        is_round: most frames with a target saw a round object.
        n_frames: frames looked at.
    """

    found: bool
    object_angle: float = NAN
    gripper_angle: float = NAN
    spread: float = NAN
    n_found: int = 0
    detections: List[Detection] = field(default_factory=list)
    is_round: bool = False
    n_frames: int = 0


def validate_rgb(rgb) -> np.ndarray:
    """Check that ``rgb`` is an HxWx3 uint8 image of at least MIN_FRAME_SIDE pixels a side;
    return it C-contiguous.

    Raises:
        ValueError: saying what was expected and what came.
    """
    if not isinstance(rgb, np.ndarray):
        raise ValueError(f"expected an HxWx3 uint8 numpy array (RGB), got {type(rgb).__name__}")
    if rgb.dtype != np.uint8:
        raise ValueError(f"expected dtype uint8 (RGB 0..255), got {rgb.dtype}")
    if rgb.ndim != 3:
        raise ValueError(f"expected an HxWx3 RGB image, got an array of shape {rgb.shape}")
    if rgb.shape[2] != 3:
        extra = " (BGRA/RGBA? drop the alpha channel)" if rgb.shape[2] == 4 else ""
        raise ValueError(f"expected 3 channels (RGB), got {rgb.shape[2]}{extra}")
    if rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise ValueError(f"expected a non-empty image, got shape {rgb.shape}")
    check_frame_size(rgb.shape)
    return np.ascontiguousarray(rgb)


class FastOrient:
    """The FastOrient pipeline with one set of :class:`Params`.

    Args:
        params: ``None`` for ``Params()`` (improved mode).
    """

    def __init__(self, params: Optional[Params] = None) -> None:
        if params is None:
            params = Params()
        if not isinstance(params, Params):
            raise ValueError(f"expected fastorient.Params or None, got {type(params).__name__}")
        self.params = params

    def warm_up(self) -> None:
        """Pay at start-up what a process's first detections would: in improved mode with the
        learned cue, :func:`fastorient.vision.pixels.warm_up` and (with the learned target)
        :func:`fastorient.vision.target_net.warm_up` (else paid by the first frame that asks
        the cue). The nodes call it; :meth:`detect` works without it."""
        if not self.params.paper and self.params.learned_cue:
            pixels.warm_up(self.params.border_fraction)
            if self.params.learned_target:
                target_net.warm_up(self.params.border_fraction)

    # ------------------------------------------------------------------ one frame
    def segment(self, rgb: np.ndarray) -> Tuple[np.ndarray, float]:
        """The binarised, post-processed mask at working scale (before region selection).

        In improved mode the holes are not filled here: the feature step takes outer contours,
        which fills them (:func:`fastorient.vision.steps.contour_regions`).

        Returns:
            ``(mask, scale)``: uint8 0/255 mask and the scale it was computed at.
        """
        mask, _, scale, _ = self._segment(validate_rgb(rgb))
        return mask, scale

    def _segment(self, rgb: np.ndarray):
        """``(mask, working image, scale, models)`` of a validated frame; ``models``: improved
        mode's background models (None in paper mode)."""
        p = self.params
        work, scale = self._working_image(rgb)
        n_pixels = work.shape[0] * work.shape[1]
        if p.paper:
            painted, _ = steps.paint_grayscale_green(work, p)
            s, v = steps.to_hsv(painted)
            mask = steps.combine(steps.otsu_mask(s, p.otsu_polarity)[0],
                                 steps.otsu_mask(v, p.otsu_polarity)[0])
            mask = steps.remove_small_areas(mask, p.pixels(p.min_area_fraction, n_pixels))
            mask = steps.fill_holes(mask)
            mask = steps.open_close(mask, p.kernel(p.open_kernel, scale),
                                    p.kernel(p.close_kernel, scale))
        else:
            models = steps.background_models(work, p)
            mask = self._colour_mask(work, models, scale)
            # holes are filled by taking outer contours (steps.contour_regions)
            return mask, work, scale, models
        return mask, work, scale, None

    def _colour_mask(self, work: np.ndarray, models, scale: float) -> np.ndarray:
        p = self.params
        mask = steps.foreground_mask(work, models, p.pixels(p.min_area_fraction, work.size // 3))
        return steps.open_close(mask, p.kernel(p.open_kernel, scale), p.kernel(p.close_kernel, scale))

    def detect(self, rgb: np.ndarray, search_mask: Optional[np.ndarray] = None) -> Detection:
        """Find the target nearest the image centre and its orientation in one frame.

        Args:
            rgb: HxWx3 uint8 RGB.
            search_mask: optional HxW bool (or uint8, nonzero = True) of the pixels where the
                target may lie, e.g. the reachable part of the table that the arm knows from its
                pose; a region with no pixel in it is not a candidate. ``None``: anywhere.

        Returns:
            A :class:`Detection`; ``found=False`` when nothing passes the area filter, or when
            the region nearest the centre does not stand out from its surroundings by more than
            ``evidence.MIN_CONTRAST`` times the pixel noise (noise, not an object).

        Raises:
            ValueError: wrong type, dtype, shape or channel count, a frame smaller than
                ``evidence.MIN_FRAME_SIDE`` on a side, or a ``search_mask`` of another size.
        """
        rgb = validate_rgb(rgb)
        p = self.params
        height, width = rgb.shape[:2]
        search = _search_mask(search_mask, (height, width))
        mask, work, scale, models = self._segment(rgb)
        n_pixels = mask.shape[0] * mask.shape[1]
        min_area = p.pixels(p.min_area_fraction, n_pixels)
        size = (mask.shape[1], mask.shape[0])
        if search is not None and search.shape != mask.shape:
            search = cv2.resize(search, size, interpolation=cv2.INTER_NEAREST)
        if p.paper:
            labels, candidates = steps.regions(mask, min_area, None, with_shape=False)
            if search is not None:
                candidates = [r for r in candidates if _label_in(labels, r, search)]
            target = steps.select_target(candidates, size)
            if target is not None and stands_out(work, _label_roi(labels, target), target.bbox):
                steps.region_shape(labels, target)
                full_mask, bbox = self._full_mask(labels, target, scale, (height, width))
            else:
                target = None
        else:
            target, candidates = improved_target(p, rgb, work, mask, scale, search, models,
                                                 self._colour_mask)
            if target is not None:
                full_mask, bbox = self._contour_mask(target.contour, scale, (height, width))
        if target is None:
            return Detection(found=False, mask=np.zeros((height, width), bool))
        bx, by, bw, bh = bbox  # the box holds every pixel of the mask
        area = int(cv2.countNonZero(full_mask[by:by + bh, bx:bx + bw]))
        if area == 0:
            return Detection(found=False, mask=np.zeros((height, width), bool))
        elongation = target.elongation
        cx, cy = target.centroid
        return Detection(
            found=True,
            object_angle=target.orientation,
            gripper_angle=steps.gripper_angle(target.orientation),
            centroid=((cx + 0.5) / scale - 0.5, (cy + 0.5) / scale - 0.5),
            bbox=bbox,
            area=area,
            mask=full_mask.view(bool),
            elongation=elongation,
            is_round=False if p.paper else steps.is_round(elongation, p.round_elongation),
            major_axis=target.major_axis / scale,
            minor_axis=target.minor_axis / scale,
            n_regions=len(candidates),
        )

    # ------------------------------------------------------------------ several frames
    def estimate(self, frames: Iterable[np.ndarray], search_mask: Optional[np.ndarray] = None) -> Estimate:
        """Detect in every frame and take the median orientation (paper: 15 frames).

        Args:
            frames: an iterable of HxWx3 uint8 RGB frames (or an NxHxWx3 array).
            search_mask: as for :meth:`detect`, the same for every frame (None: anywhere).

        Returns:
            An :class:`Estimate`; ``found=False`` when no frame had a target (or none came).

        Raises:
            ValueError: a frame is not a valid image (see :meth:`detect`), or ``frames`` is not
                iterable.
        """
        if isinstance(frames, np.ndarray) and frames.ndim == 3:
            raise ValueError("expected an iterable of HxWx3 frames, got a single image; "
                             "use detect() or wrap it in a list")
        try:
            iterator = iter(frames)
        except TypeError:
            raise ValueError(f"expected an iterable of frames, got {type(frames).__name__}")
        return self.combine(self.detect(frame, search_mask) for frame in iterator)

    def combine(self, detections: Iterable[Detection]) -> Estimate:
        """The estimate of several frames from their detections (what :meth:`estimate` does
        after detecting): the median orientation over the detections with a target.

        A caller that detects frame by frame (a ROS node) keeps only the detections -- with
        ``mask=None`` if it does not need them -- instead of the frames.

        Args:
            detections: :class:`Detection` objects, in frame order.

        Returns:
            An :class:`Estimate` over them; ``found=False`` when none had a target.

        Raises:
            ValueError: an item is not a Detection.
        """
        detections = list(detections)
        for d in detections:
            if not isinstance(d, Detection):
                raise ValueError(f"expected fastorient.Detection objects, got {type(d).__name__}")
        hits = [d for d in detections if d.found]
        if not hits:
            return Estimate(found=False, detections=detections, n_frames=len(detections))
        angles = [d.object_angle for d in hits]
        if self.params.paper:
            angle, spread = plain_median(angles), plain_spread(angles)
        else:
            angle, spread = axial_median(angles), axial_spread(angles)
        return Estimate(
            found=True,
            object_angle=angle,
            gripper_angle=steps.gripper_angle(angle),
            spread=spread,
            n_found=len(hits),
            detections=detections,
            is_round=2 * sum(d.is_round for d in hits) > len(hits),
            n_frames=len(detections),
        )

    # ------------------------------------------------------------------ helpers
    def _working_image(self, rgb: np.ndarray) -> Tuple[np.ndarray, float]:
        scale = self.params.scale
        height, width = rgb.shape[:2]
        w, h = int(round(width * scale)), int(round(height * scale))
        if scale >= 1.0 or w < 8 or h < 8:
            return rgb, 1.0
        k = int(round(1.0 / scale))
        if k >= 2 and abs(k * scale - 1.0) < 1e-6 and len(range(k // 2, height, k)) >= h:
            # 1/k exactly: every k-th row, resampled along the row (halving averages pixel
            # pairs). Reading 1/k of the rows cuts the memory traffic, which is most of the cost
            # of a first look at a frame
            rows = rgb[::2] if k == 2 else rgb[k // 2::k][:h]
            small = cv2.resize(rows, (w, h), interpolation=cv2.INTER_LINEAR)
        else:
            small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
        return small, w / width

    @staticmethod
    def _contour_mask(contour: np.ndarray, scale: float, shape: Tuple[int, int]
                      ) -> Tuple[np.ndarray, Tuple[int, int, int, int]]:
        """The filled contour drawn at input resolution (0/1 uint8) and its bounding box."""
        height, width = shape
        full = np.zeros((height, width), np.uint8)
        pts = ((contour.astype(np.float32) + 0.5) / scale - 0.5) * 4.0
        poly = [np.round(pts).astype(np.int32)]
        cv2.fillPoly(full, poly, 1, lineType=cv2.LINE_8, shift=2)
        x, y, w, h = (int(v) for v in cv2.boundingRect(pts.astype(np.int32) // 4))
        x0, y0 = max(0, x - 2), max(0, y - 2)
        x1, y1 = min(width, x + w + 3), min(height, y + h + 3)
        bx, by, bw, bh = cv2.boundingRect(full[y0:y1, x0:x1])
        return full, (x0 + bx, y0 + by, bw, bh)

    @staticmethod
    def _full_mask(labels: np.ndarray, target: steps.Region, scale: float,
                   shape: Tuple[int, int]) -> Tuple[np.ndarray, Tuple[int, int, int, int]]:
        """The target's mask at input resolution (only its bounding box is resampled)."""
        height, width = shape
        x, y, w, h = target.bbox
        roi = cv2.compare(labels[y:y + h, x:x + w], target.label, cv2.CMP_EQ)
        full = np.zeros((height, width), np.uint8)
        if scale >= 1.0:
            np.greater(roi, 0, out=full[y:y + h, x:x + w])
            return full, (x, y, w, h)
        x0, y0 = int(math.floor(x / scale)), int(math.floor(y / scale))
        x1 = min(width, int(math.ceil((x + w) / scale)))
        y1 = min(height, int(math.ceil((y + h) / scale)))
        up = cv2.resize(roi, (x1 - x0, y1 - y0), interpolation=cv2.INTER_LINEAR)
        inside = cv2.compare(up, 127, cv2.CMP_GT)
        bx, by, bw, bh = cv2.boundingRect(inside)
        np.greater(inside, 0, out=full[y0:y1, x0:x1])
        return full, (x0 + bx, y0 + by, bw, bh)


def _search_mask(search_mask, shape: Tuple[int, int]) -> Optional[np.ndarray]:
    """``search_mask`` as a uint8 0/255 image of ``shape``, or None."""
    if search_mask is None:
        return None
    m = np.asarray(search_mask)
    if m.shape != tuple(shape):
        raise ValueError(f"expected a search_mask of shape {tuple(shape)}, got {m.shape}")
    return np.where(m != 0, 255, 0).astype(np.uint8) if m.dtype != np.uint8 else \
        cv2.compare(m, 0, cv2.CMP_GT)


def _label_roi(labels: np.ndarray, region: steps.Region) -> np.ndarray:
    """The labelled region over its bounding box (uint8 0/255)."""
    x, y, w, h = region.bbox
    return cv2.compare(labels[y:y + h, x:x + w], region.label, cv2.CMP_EQ)


def _label_in(labels: np.ndarray, region: steps.Region, search: np.ndarray) -> bool:
    """Whether the labelled region has a pixel in ``search``."""
    x, y, w, h = region.bbox
    return cv2.countNonZero(cv2.bitwise_and(_label_roi(labels, region), search[y:y + h, x:x + w])) > 0
