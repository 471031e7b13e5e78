"""fastorient.vision.evidence: the pixel-noise estimate and the target's contrast against its ring."""
import math

import cv2
import numpy as np
import pytest

from fastorient.vision import evidence


def disc_scene(noise, rng, size=(120, 160), colour=(200, 40, 40), floor=(222, 206, 180)):
    img = np.empty(size + (3,), np.float64)
    img[:] = floor
    mask = np.zeros(size, np.uint8)
    cv2.ellipse(mask, (80, 60), (30, 14), 25, 0, 360, 255, -1)
    img[mask > 0] = colour
    img += rng.normal(0, noise, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), mask


def region(mask):
    x, y, w, h = cv2.boundingRect(mask)
    return mask[y:y + h, x:x + w], (x, y, w, h)


@pytest.mark.parametrize("sigma", [2.0, 10.0, 30.0])
def test_pixel_noise_is_the_gaussian_sigma(sigma):
    img = np.clip(np.random.default_rng(0).normal(128, sigma, (80, 80, 3)), 0, 255).astype(np.uint8)
    assert evidence.pixel_noise(img) == pytest.approx(sigma * math.sqrt(3), rel=0.12)


def test_pixel_noise_of_binary_and_block_noise_is_not_zero():
    rng = np.random.default_rng(1)
    binary = (rng.integers(0, 2, (80, 80, 3)) * 255).astype(np.uint8)
    assert evidence.pixel_noise(binary) > 150          # its median difference may well be 0
    blocks = cv2.resize(rng.integers(0, 256, (10, 10, 3), dtype=np.uint8), (80, 80),
                        interpolation=cv2.INTER_NEAREST)
    assert evidence.pixel_noise(blocks) > 5             # flat blocks, but jumps between them
    assert evidence.pixel_noise(np.full((80, 80, 3), 90, np.uint8)) == 0.0


@pytest.mark.parametrize("noise", [1.0, 4.0, 12.0])
def test_an_object_stands_out_and_noise_does_not(noise):
    rng = np.random.default_rng(2)
    img, mask = disc_scene(noise, rng)
    roi, bbox = region(mask)
    assert evidence.target_contrast(img, roi, bbox) > 4 * evidence.MIN_CONTRAST
    assert evidence.stands_out(img, roi, bbox)
    garbage = rng.integers(0, 256, img.shape, dtype=np.uint8)   # the same region, in noise
    assert evidence.target_contrast(garbage, roi, bbox) < evidence.MIN_CONTRAST / 2
    assert not evidence.stands_out(garbage, roi, bbox)


def test_a_region_without_a_ring_or_without_pixels_has_no_contrast():
    img, _ = disc_scene(2.0, np.random.default_rng(3))
    everything = np.full(img.shape[:2], 255, np.uint8)
    assert evidence.target_contrast(img, everything, (0, 0, img.shape[1], img.shape[0])) == 0.0
    assert evidence.target_contrast(img, np.zeros((5, 5), np.uint8), (10, 10, 5, 5)) == 0.0


def test_frame_size_check_names_the_size():
    evidence.check_frame_size((32, 32, 3))
    with pytest.raises(ValueError, match="frame of 40x31 pixels is too small"):
        evidence.check_frame_size((31, 40, 3))
