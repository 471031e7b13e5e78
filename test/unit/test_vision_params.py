"""Params: the paper's defaults, scaling with the frame, and validation naming the field."""
import math

import pytest

from fastorient import Params


def test_paper_defaults():
    p = Params()
    assert p.mode == "improved" and Params(mode="paper").paper
    assert p.n_frames == 15
    assert round(p.dark_count_fraction * 640 * 480) == 100_000
    assert round(p.min_area_fraction * 640 * 480) == 1_500
    assert p.black_range == (0, 0) and p.dark_gray_range == (95, 125)
    assert p.paint_colour == (77, 153, 77)


def test_thresholds_scale_with_frame_size():
    p = Params()
    assert p.pixels(p.min_area_fraction, 640 * 480) == 1500
    assert p.pixels(p.min_area_fraction, 320 * 240) == 375
    assert p.pixels(p.dark_count_fraction, 1280 * 960) == 400_000


def test_scale_and_kernels():
    assert Params().scale == pytest.approx(1 / 3) and Params(mode="paper").scale == 1.0
    assert Params(work_scale=0.75).scale == 0.75
    p = Params()
    assert p.kernel(5, 1.0) == 5 and p.kernel(5, 0.5) == 3 and p.kernel(0, 0.5) == 0
    assert p.kernel(8, 1.0) % 2 == 1


@pytest.mark.parametrize("field, value", [
    ("mode", "fast"), ("n_frames", 0), ("n_frames", 2.5), ("n_frames", True),
    ("dark_count_fraction", 1.5), ("dark_count_fraction", math.nan), ("min_area_fraction", -0.1),
    ("max_area_fraction", 2), ("dark_gray_range", (125, 95)), ("white_range", (0, 300)),
    ("black_range", (0,)), ("paint_colour", (77, 153)), ("paint_colour", (77, 153, 256)),
    ("open_kernel", -1), ("close_kernel", 2.0), ("round_elongation", 0.9),
    ("work_scale", 0.0), ("work_scale", 2.0), ("shadow_ratio", 1.0), ("highlight_ratio", 1.0),
    ("chroma_tolerance", -1), ("border_percentile", 20), ("border_margin", 0.5),
    ("bg_clusters", 0), ("border_fraction", 0.5), ("otsu_polarity", "below"),
])
def test_invalid_value_is_rejected_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        Params(**{field: value})


def test_min_area_must_be_below_max_area():
    with pytest.raises(ValueError, match="min_area_fraction"):
        Params(min_area_fraction=0.6, max_area_fraction=0.5)


def test_frozen():
    with pytest.raises(Exception):
        Params().mode = "paper"
