"""What makes one repetition of a reach differ from the next: light, sensor, placement, shake.

The paper repeated every reach ten times by hand, in a lab with the lights on and the curtains
open, at different times of day. :func:`draw_variation` draws, from one seed, everything that
changes between two such repetitions:

- **light**: the direction the light comes from (azimuth, elevation above the table: daylight
  and ceiling lights), its intensity (a gain on the whole image) and colour (white balance), a
  slow brightness gradient across the frame (a window on one side), and how dark the object's
  cast shadow is (ambient share);
- **sensor**: exposure (gamma of the response curve), Gaussian read noise per frame;
- **placement**: the object put down again, up to +-1 cm and +-4 degrees from where it was;
- **shake**: the hand's sway (1-3 Hz, a few mm and degrees) and tremor (8-12 Hz, a fraction of
  a mm) on the camera along the approach, the hand's roll, and the reach's duration.

PyBullet's eglRenderer shades with the light direction (diffuse and specular highlights) but
draws no cast shadows and ignores the light's intensity and colour; so the cast shadow is
darkened in here (:func:`apply_light_and_sensor`, with the mask from
:mod:`fastorient.sim.hand_scene`) and intensity, colour and the sensor are applied to the
rendered image, in that order: shadow, gradient, gain and white balance, response curve, noise,
8-bit rounding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np


@dataclass(frozen=True)
class Shake:
    """The hand's motion on top of the straight reach.

    Attributes:
        sway_mm: amplitude (mm) of the 1-3 Hz sway, per camera axis (x, y, z).
        sway_hz: frequencies (Hz) per axis.
        sway_phase: phases (rad) per axis.
        sway_rot_deg: amplitude (deg) of the rotational sway about the camera's x, y, z axes.
        rot_hz, rot_phase: its frequencies and phases.
        tremor_mm, tremor_deg: amplitude of the 8-12 Hz physiological tremor.
        tremor_hz, tremor_phase: its frequency and phases (6: 3 position, 3 rotation).
        roll_deg: the hand's constant roll about the optical axis during this reach.
        duration_s: time of the 35 -> 20 cm reach.
    """

    sway_mm: tuple[float, float, float]
    sway_hz: tuple[float, float, float]
    sway_phase: tuple[float, float, float]
    sway_rot_deg: tuple[float, float, float]
    rot_hz: tuple[float, float, float]
    rot_phase: tuple[float, float, float]
    tremor_mm: float
    tremor_deg: float
    tremor_hz: float
    tremor_phase: tuple[float, ...]
    roll_deg: float
    duration_s: float

    def offset(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(position offset in the camera frame (m, 3), rotation offset (rad, about x, y, z))."""
        w = 2 * math.pi
        pos = np.array([a * 1e-3 * math.sin(w * f * t + ph) for a, f, ph in
                        zip(self.sway_mm, self.sway_hz, self.sway_phase)])
        rot = np.radians([a * math.sin(w * f * t + ph) for a, f, ph in
                          zip(self.sway_rot_deg, self.rot_hz, self.rot_phase)])
        tr = [math.sin(w * self.tremor_hz * t + ph) for ph in self.tremor_phase]
        pos = pos + self.tremor_mm * 1e-3 * np.array(tr[:3])
        rot = rot + math.radians(self.tremor_deg) * np.array(tr[3:])
        rot[2] += math.radians(self.roll_deg)
        return pos, rot


@dataclass(frozen=True)
class Variation:
    """Everything that differs between two repetitions (see the module docstring).

    Attributes:
        light_azimuth_deg, light_elevation_deg: where the light comes from (world; elevation
            above the table plane).
        gain: the light's intensity as a gain on the image.
        white_balance: per-channel (R, G, B) gains of the light's colour.
        gradient: (gx, gy) relative brightness change from the image centre to its right and
            bottom edges.
        shadow_strength: share of the light the object's cast shadow takes away.
        gamma: exponent of the sensor's response (exposure curve).
        noise_sigma: read noise (grey levels, standard deviation).
        dx, dy: placement offset of the object (m, world).
        dyaw_deg: placement turn of the object (deg).
        shake: the hand's motion.
        noise_seed: seeds the per-frame noise.
    """

    light_azimuth_deg: float
    light_elevation_deg: float
    gain: float
    white_balance: tuple[float, float, float]
    gradient: tuple[float, float]
    shadow_strength: float
    gamma: float
    noise_sigma: float
    dx: float
    dy: float
    dyaw_deg: float
    shake: Shake
    noise_seed: int

    @property
    def light_direction(self) -> np.ndarray:
        """Unit vector toward the light (world), as PyBullet's ``lightDirection``."""
        az, el = math.radians(self.light_azimuth_deg), math.radians(self.light_elevation_deg)
        return np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])


#: Largest placement offset (m) and turn (deg) between repetitions.
PLACEMENT_JITTER_M = 0.01
PLACEMENT_JITTER_DEG = 4.0


def draw_variation(seed: int) -> Variation:
    """The variation of one repetition, from its seed (the same seed, the same repetition)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), 77])

    def three(lo, hi):
        return tuple(float(v) for v in rng.uniform(lo, hi, 3))

    shake = Shake(
        sway_mm=three(1.5, 6.0), sway_hz=three(1.0, 3.0), sway_phase=three(0, 2 * math.pi),
        sway_rot_deg=three(0.4, 2.0), rot_hz=three(1.0, 3.0), rot_phase=three(0, 2 * math.pi),
        tremor_mm=float(rng.uniform(0.1, 0.5)), tremor_deg=float(rng.uniform(0.05, 0.3)),
        tremor_hz=float(rng.uniform(8, 12)),
        tremor_phase=tuple(float(v) for v in rng.uniform(0, 2 * math.pi, 6)),
        roll_deg=float(rng.uniform(-4, 4)), duration_s=float(rng.uniform(0.7, 1.3)))
    return Variation(
        light_azimuth_deg=float(rng.uniform(-180, 180)),
        light_elevation_deg=float(rng.uniform(35, 85)),
        gain=float(rng.uniform(0.8, 1.2)),
        white_balance=tuple(float(v) for v in np.clip(rng.normal(1.0, 0.035, 3), 0.9, 1.1)),
        gradient=tuple(float(v) for v in rng.uniform(-0.12, 0.12, 2)),
        shadow_strength=float(rng.uniform(0.25, 0.55)),
        gamma=float(rng.uniform(0.85, 1.15)),
        noise_sigma=float(rng.uniform(1.0, 4.0)),
        dx=float(rng.uniform(-PLACEMENT_JITTER_M, PLACEMENT_JITTER_M)),
        dy=float(rng.uniform(-PLACEMENT_JITTER_M, PLACEMENT_JITTER_M)),
        dyaw_deg=float(rng.uniform(-PLACEMENT_JITTER_DEG, PLACEMENT_JITTER_DEG)),
        shake=shake, noise_seed=int(rng.integers(2 ** 31)))


def min_jerk(tau: float) -> float:
    """The fraction of a point-to-point reach done at normalised time ``tau`` (minimum jerk)."""
    tau = min(max(float(tau), 0.0), 1.0)
    return tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)


_NOISE_BANK_SIZE = 1 << 21
_LUT_STEPS = 1024


@lru_cache(maxsize=1)
def _noise_bank() -> np.ndarray:
    """Unit Gaussian noise, the same in every process; frames take shifted windows of it."""
    return np.random.default_rng(20240611).standard_normal(_NOISE_BANK_SIZE, dtype=np.float32)


@lru_cache(maxsize=4)
def _light_field(h: int, w: int, gx: float, gy: float, gain: float) -> np.ndarray:
    """HxW float32: the window gradient times the light's gain (the same for a reach's frames)."""
    xs = np.linspace(-1.0, 1.0, w, dtype=np.float32)[None, :]
    ys = np.linspace(-1.0, 1.0, h, dtype=np.float32)[:, None]
    field = (1.0 + gx * xs + gy * ys) * np.float32(gain)
    field.flags.writeable = False
    return field


def _channel_gains(white_balance) -> np.ndarray:
    return np.asarray(white_balance, np.float32) * np.float32((_LUT_STEPS - 1) / 255.0)


@lru_cache(maxsize=4)
def _light_gains(h: int, w: int, gx: float, gy: float, gain: float, white_balance) -> np.ndarray:
    """HxWx3 float32: :func:`_light_field` times the white balance, in LUT steps per grey level."""
    gains = _light_field(h, w, gx, gy, gain)[..., None] * _channel_gains(white_balance)
    gains.flags.writeable = False
    return gains


@lru_cache(maxsize=4)
def _response_lut(gamma: float) -> np.ndarray:
    lut = (np.linspace(0.0, 1.0, _LUT_STEPS, dtype=np.float32) ** np.float32(gamma)) * np.float32(255.0)
    lut.flags.writeable = False
    return lut


@lru_cache(maxsize=2)
def _buffers(shape: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Work arrays of :func:`apply_light_and_sensor` for one image shape (float32 gains applied,
    LUT index, response, noise); each call overwrites them and returns a new image."""
    return (np.empty(shape, np.float32), np.empty(shape, np.intp), np.empty(shape, np.float32),
            np.empty(shape, np.float32))


def apply_light_and_sensor(rgb: np.ndarray, variation: Variation, shadow: np.ndarray | None = None,
                           frame_index: int = 0) -> np.ndarray:
    """The camera's image of a rendered frame under ``variation`` (HxWx3 uint8 -> uint8).

    Args:
        rgb: the renderer's image (shaded with the variation's light direction).
        variation: the repetition's light and sensor.
        shadow: HxW bool, the object's cast shadow on the table (darkened with a soft edge).
        frame_index: which frame of the reach (its own noise).

    The light field, the per-channel gains and the response curve depend only on the
    repetition, so they are computed once for its 15 frames (cached); the cast shadow changes
    the gains only around the shadow. The arithmetic is the same float32 operations in the same
    order as computing everything per frame, so the image is the same to the bit.
    """
    h, w = rgb.shape[:2]
    gx, gy = variation.gradient
    key = (h, w, float(gx), float(gy), float(variation.gain))
    gains = _light_gains(*key, tuple(float(v) for v in variation.white_balance))
    x, index, img, noise = _buffers(rgb.shape)   # reused: fresh 4 MB arrays cost page faults
    np.multiply(rgb, gains, out=x, dtype=np.float32)
    if shadow is not None and shadow.any():
        rows, cols = np.nonzero(shadow)
        r0, r1 = max(rows.min() - 6, 0), min(rows.max() + 7, h)
        c0, c1 = max(cols.min() - 6, 0), min(cols.max() + 7, w)
        soft = cv2.GaussianBlur(shadow[r0:r1, c0:c1].astype(np.float32), (0, 0), 1.5)
        field = _light_field(*key)[r0:r1, c0:c1] * (1.0 - np.float32(variation.shadow_strength) * soft)
        np.multiply(rgb[r0:r1, c0:c1], field[..., None] * _channel_gains(variation.white_balance),
                    out=x[r0:r1, c0:c1], dtype=np.float32)
    # x >= 0; truncating to an index and clipping the index to the table is clipping x first
    index[...] = x
    np.take(_response_lut(float(variation.gamma)), index, mode="clip", out=img)
    n = img.size
    start = int(np.random.default_rng([variation.noise_seed, int(frame_index)]).integers(_NOISE_BANK_SIZE - n))
    np.multiply(_noise_bank()[start:start + n].reshape(img.shape), np.float32(variation.noise_sigma),
                out=noise)
    img += noise
    img += np.float32(0.5)
    np.maximum(img, 0, out=img)
    np.minimum(img, 255, out=img)
    return img.astype(np.uint8)


__all__ = ["Shake", "Variation", "draw_variation", "apply_light_and_sensor", "min_jerk",
           "PLACEMENT_JITTER_M", "PLACEMENT_JITTER_DEG"]
