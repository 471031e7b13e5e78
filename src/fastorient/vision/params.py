"""Every threshold of FastOrient's Algorithm 1 in one validated dataclass.

The defaults are the paper's (Methodology, "Color spaces" and "Post-processing"): 15 frames, the
dark-pixel count rule of 100,000 of 307,200 pixels, black ``[0, 0, 0]`` and dark-gray
``[95-125]`` ranges, the painting colour ``[77, 153, 77]`` and the 1,500 of 307,200 pixel
minimum area. Pixel counts are stored as fractions of the frame so that they scale with the
frame size. The paper names the "gray" and "white" painting ranges and the opening/closing
functions without giving numbers; those values are ours and are marked as such below.

``mode="paper"`` runs the pipeline as the paper describes it (grayscale painting, Otsu on S and V,
plain median over frames). ``mode="improved"`` (the default) segments by the deviation from a
background model estimated on the image border (shadow- and highlight-tolerant), uses the axial
median over frames and flags round objects; see :mod:`fastorient.vision.detector`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Optional, Tuple

#: Pixel count of the paper's 640x480 PS3 Eye frames; the paper's thresholds are relative to it.
PAPER_FRAME_PIXELS = 640 * 480

MODES = ("improved", "paper")

#: Improved mode's default processing scale: a 640x480 frame is looked at as 213x160 (every
#: third row and column). Orientation is scale invariant, and a third keeps a pen seen from
#: 35 cm about four pixels wide.
IMPROVED_SCALE = 1.0 / 3.0


@dataclass(frozen=True)
class Params:
    """Parameters of FastOrient. Invalid values raise ``ValueError`` naming the field.

    Attributes:
        mode: ``"improved"`` (default) or ``"paper"``.
        n_frames: frames per estimate (paper: 15).
        dark_count_fraction: the paper's dark-pixel rule, 100,000 of 307,200 pixels; above it the
            grayscale painting is limited to white pixels.
        black_range: channel range counted as black (paper: exactly [0, 0, 0]).
        dark_gray_range: channel range counted as dark gray (paper: [95-125] per channel).
        paint_black_range, paint_gray_range, white_range: per-channel ranges painted green when
            the dark-pixel count is below the threshold (ours: the paper gives no numbers).
        paint_colour: RGB the grayscale pixels are painted with (paper: [77, 153, 77]).
        otsu_polarity: which side of each Otsu threshold is the object (the paper does not say):
            ``"above"`` (MATLAB ``im2bw``: S above removes highlights, V above removes shadows)
            or ``"minority"`` (the side with fewer pixels).
        min_area_fraction: smallest region kept, 1,500 of 307,200 pixels (paper).
        max_area_fraction: largest region accepted as an object (improved mode only: a region
            larger than this is background; the paper has no such limit).
        open_kernel, close_kernel: diameters in pixels at 640x480 of the elliptical kernels of
            the opening and closing (ours; scaled with the frame).
        round_elongation: major/minor axis ratio below which an object is round (improved mode
            sets ``is_round``: its orientation does not matter, as the paper notes).
        work_scale: the image is processed at this scale (``None``: 1.0 in paper mode,
            :data:`IMPROVED_SCALE` in improved mode). Orientation and elongation are scale
            invariant.
        border_fraction: width of the image border band, as a fraction of the shorter side, used
            to estimate the background colours (improved mode).
        bg_clusters: number of background colour clusters fitted on the border (improved mode).
        bg_min_cluster_fraction: a border cluster smaller than this share is not background.
        shadow_ratio: a pixel with the background's chromaticity and at least this fraction of
            its brightness is background (a shadow; Horprasert-style brightness distortion).
        highlight_ratio: ... and at most this multiple of its brightness (a highlight).
        chroma_tolerance: smallest chromatic deviation (grey levels) from a background colour that
            makes a pixel foreground; widened by what the border itself shows.
        border_percentile: percentile of the border's own deviations that the background band
            must contain (improved mode, adapts the band to textured floors).
        border_margin: factor applied to that percentile.
        learned_cue: ask the learned cue (:mod:`fastorient.vision.pixels`) when the colour
            cues' target does not cover the centre or is not outlined by an edge (improved mode).
        learned_target: a doubtful colour target, or none, goes to the network of
            :mod:`fastorient.vision.target_net` (:func:`fastorient.vision.target.network_target`);
            false: to the per-pixel model's rules
            (:func:`fastorient.vision.target.second_opinion`).
    """

    mode: str = "improved"
    n_frames: int = 15
    # --- paper: grayscale painting ---
    dark_count_fraction: float = 100_000 / PAPER_FRAME_PIXELS
    black_range: Tuple[int, int] = (0, 0)
    dark_gray_range: Tuple[int, int] = (95, 125)
    paint_black_range: Tuple[int, int] = (0, 45)
    paint_gray_range: Tuple[int, int] = (95, 170)
    white_range: Tuple[int, int] = (200, 255)
    paint_colour: Tuple[int, int, int] = (77, 153, 77)
    otsu_polarity: str = "above"
    # --- post-processing ---
    min_area_fraction: float = 1_500 / PAPER_FRAME_PIXELS
    max_area_fraction: float = 0.5
    open_kernel: int = 5
    close_kernel: int = 7
    # --- improved mode ---
    round_elongation: float = 1.3
    work_scale: Optional[float] = None
    border_fraction: float = 0.05
    bg_clusters: int = 3
    bg_min_cluster_fraction: float = 0.08
    shadow_ratio: float = 0.5
    highlight_ratio: float = 1.12
    chroma_tolerance: float = 14.0
    border_percentile: float = 98.0
    border_margin: float = 1.3
    learned_cue: bool = True
    learned_target: bool = True

    def __post_init__(self) -> None:
        def bad(name: str, why: str) -> ValueError:
            return ValueError(f"Params.{name} = {getattr(self, name)!r}: {why}")

        if self.mode not in MODES:
            raise bad("mode", f"expected one of {MODES}")
        n = self.n_frames
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise bad("n_frames", "expected an int >= 1")
        for name in ("black_range", "dark_gray_range", "paint_black_range", "paint_gray_range",
                     "white_range"):
            value = getattr(self, name)
            if (not isinstance(value, (tuple, list)) or len(value) != 2
                    or not all(isinstance(v, int) and 0 <= v <= 255 for v in value)
                    or value[0] > value[1]):
                raise bad(name, "expected (low, high) ints with 0 <= low <= high <= 255")
        if self.otsu_polarity not in ("above", "minority"):
            raise bad("otsu_polarity", "expected 'above' or 'minority'")
        colour = self.paint_colour
        if (not isinstance(colour, (tuple, list)) or len(colour) != 3
                or not all(isinstance(v, int) and 0 <= v <= 255 for v in colour)):
            raise bad("paint_colour", "expected three ints in [0, 255] (RGB)")
        for name in ("dark_count_fraction", "min_area_fraction", "max_area_fraction",
                     "border_fraction", "bg_min_cluster_fraction"):
            value = getattr(self, name)
            if not _finite(value) or not 0.0 <= value <= 1.0:
                raise bad(name, "expected a fraction in [0, 1]")
        if self.min_area_fraction >= self.max_area_fraction:
            raise bad("min_area_fraction", "expected less than max_area_fraction")
        if not 0.0 < self.border_fraction <= 0.25:
            raise bad("border_fraction", "expected a fraction in (0, 0.25]")
        for name in ("open_kernel", "close_kernel"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 0 or value > 101:
                raise bad(name, "expected an int kernel diameter in [0, 101] (0 = skip)")
        if not isinstance(self.bg_clusters, int) or not 1 <= self.bg_clusters <= 3:
            raise bad("bg_clusters", "expected an int in [1, 3]")
        if not _finite(self.round_elongation) or self.round_elongation < 1.0:
            raise bad("round_elongation", "expected a number >= 1")
        if self.work_scale is not None and (not _finite(self.work_scale)
                                            or not 0.1 <= self.work_scale <= 1.0):
            raise bad("work_scale", "expected None or a number in [0.1, 1]")
        if not _finite(self.shadow_ratio) or not 0.0 < self.shadow_ratio < 1.0:
            raise bad("shadow_ratio", "expected a number in (0, 1)")
        if not _finite(self.highlight_ratio) or self.highlight_ratio <= 1.0:
            raise bad("highlight_ratio", "expected a number > 1")
        if not _finite(self.chroma_tolerance) or self.chroma_tolerance < 0:
            raise bad("chroma_tolerance", "expected a number >= 0 (grey levels)")
        if not _finite(self.border_percentile) or not 50.0 <= self.border_percentile <= 100.0:
            raise bad("border_percentile", "expected a percentile in [50, 100]")
        if not _finite(self.border_margin) or self.border_margin < 1.0:
            raise bad("border_margin", "expected a number >= 1")
        if not isinstance(self.learned_cue, bool):
            raise bad("learned_cue", "expected true or false")
        if not isinstance(self.learned_target, bool):
            raise bad("learned_target", "expected true or false")

    @property
    def paper(self) -> bool:
        """True in the paper's mode."""
        return self.mode == "paper"

    @property
    def scale(self) -> float:
        """The processing scale actually used (``work_scale`` or the mode's default)."""
        if self.work_scale is not None:
            return float(self.work_scale)
        return 1.0 if self.paper else IMPROVED_SCALE

    def pixels(self, fraction: float, n_pixels: int) -> int:
        """A pixel-count threshold given as a fraction, for a frame of ``n_pixels``."""
        return int(round(fraction * n_pixels))

    def kernel(self, diameter: int, scale: float) -> int:
        """An odd kernel diameter for the processing scale (0 stays 0: step skipped)."""
        if diameter == 0:
            return 0
        k = max(3, int(round(diameter * scale)))
        return k if k % 2 else k + 1

    def as_dict(self) -> dict:
        """The parameters as a plain dict (for logging)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
