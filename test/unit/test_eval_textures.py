"""The tuning pool's generated tables (issue 14): deterministic, and the surfaces they stand for
(a printed page, paving stones with joints, gravel) rather than plain boards."""
import cv2
import numpy as np
import pytest

from fastorient.eval.holdout.sources import all_texture_sources, texture_image
from fastorient.eval.holdout.textures import GENERATED, SIZE, generated_texture


@pytest.mark.parametrize("name", GENERATED)
def test_a_generated_texture_is_the_same_each_time_and_tuning_only(name):
    a, b = generated_texture(name), generated_texture(name)
    assert a.shape == (SIZE, SIZE, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    assert f"generated:{name}" in all_texture_sources("tuning")
    assert f"generated:{name}" not in all_texture_sources("holdout")
    for look in ("natural", "gray", "bright", "dark"):
        assert texture_image(f"generated:{name}", None, look).shape[2] == 3


def test_the_page_is_dark_print_on_light_paper():
    gray = cv2.cvtColor(generated_texture("page"), cv2.COLOR_RGB2GRAY)
    ink = np.count_nonzero(gray < 120) / gray.size
    assert 0.02 < ink < 0.3
    assert np.median(gray) > 220


def test_paving_has_joints_that_differ_from_the_stones():
    gray = cv2.cvtColor(generated_texture("paving"), cv2.COLOR_RGB2GRAY).astype(np.float32)
    rows = gray.mean(axis=1)   # the horizontal joints are rows of the mortar's level
    assert rows.max() - np.median(rows) > 25 or np.median(rows) - rows.min() > 25
    assert gray.std() > 15


def test_gravel_has_pebbles_of_many_grays_over_dark_gaps():
    gray = cv2.cvtColor(generated_texture("gravel"), cv2.COLOR_RGB2GRAY)
    lo, hi = np.percentile(gray, [5, 95])
    assert hi - lo > 100
    edges = cv2.magnitude(cv2.Sobel(gray.astype(np.float32), cv2.CV_32F, 1, 0),
                          cv2.Sobel(gray.astype(np.float32), cv2.CV_32F, 0, 1))
    assert np.median(edges) > 20   # textured everywhere, not a plain board


def test_an_unknown_generated_texture_is_refused():
    with pytest.raises(ValueError):
        generated_texture("marble")
