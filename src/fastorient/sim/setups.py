"""The paper's six experiment setups and the hand-held camera's reach in each.

The paper (Evaluation, "General conditions") put the PS3 Eye on an operator's closed fist and
reached for each of 26 objects ten times in six setups of a background and an approach:

1. Beige Table + Top, 2. White + Top/Lateral (depending on the object), 3. Desk + Lateral,
4. Dark + Top/Lateral (depending on the object), 5. Open Lab + Angulated (Open Lab 1),
6. Open Lab + Variable (Open Lab 2).

Top is perpendicular to the table, lateral parallel to it, angulated at about 60 degrees, and
variable "the most natural approach for each object, as preferred by the human operator". The
arm moves in a straight line from about 35 cm to about 20 cm from the object. Where the paper
chose top or lateral "depending on the object", standing objects (:data:`UPRIGHT`) are
approached from the side and lying ones from above. The variable approach is drawn once per
object (lower for standing objects, steeper for lying ones) and kept for its ten repetitions.

:func:`hand_path` gives the camera's 15 poses during the 35 -> 20 cm reach: frames at even times
of a minimum-jerk reach, with the repetition's hand sway, tremor and roll
(:class:`fastorient.sim.variation.Shake`) on top. The operator aims at the object: the path's
line runs to the object's centre (the lateral one at a fist's height, looking slightly down).
"""
from __future__ import annotations

import math
import zlib
from dataclasses import dataclass

import numpy as np

from fastorient.sim.names import require_name
from fastorient.sim.variation import Shake, min_jerk

START_DISTANCE = 0.35
END_DISTANCE = 0.20
N_FRAMES = 15
#: Objects that stand upright on the table (approached laterally where the paper says "depending
#: on the object").
UPRIGHT = frozenset({"blue_mug", "can", "cup", "water_bottle"})
#: Lowest camera height above the table on a lateral reach (the camera sits on top of a fist).
LATERAL_MIN_HEIGHT = 0.05


@dataclass(frozen=True)
class Setup:
    """One of the paper's six experiment setups.

    Attributes:
        number: the paper's number (1-6).
        key: snake_case name used in trial ids and files.
        title: the paper's name.
        background: one of the simulator's backgrounds.
        approach: "top", "lateral", "angulated", "variable" or "top_or_lateral" (by object).
    """

    number: int
    key: str
    title: str
    background: str
    approach: str


SETUPS: tuple[Setup, ...] = (
    Setup(1, "beige_top", "Beige Table + Top", "beige", "top"),
    Setup(2, "white_top_lateral", "White + Top/Lateral", "white", "top_or_lateral"),
    Setup(3, "desk_lateral", "Desk + Lateral", "desk", "lateral"),
    Setup(4, "dark_top_lateral", "Dark + Top/Lateral", "dark", "top_or_lateral"),
    Setup(5, "open_lab_1", "Open Lab + Angulated (Open Lab 1)", "open_lab", "angulated"),
    Setup(6, "open_lab_2", "Open Lab + Variable (Open Lab 2)", "open_lab", "variable"),
)
SETUP_KEYS: tuple[str, ...] = tuple(s.key for s in SETUPS)


def get_setup(key: str) -> Setup:
    """The setup named ``key`` (ValueError listing :data:`SETUP_KEYS` otherwise)."""
    return SETUPS[SETUP_KEYS.index(require_name("setup", key, SETUP_KEYS))]


def stable_seed(*parts) -> int:
    """A seed from names (the same in every process and run, unlike ``hash``)."""
    return zlib.crc32("/".join(str(p) for p in parts).encode())


def approach_for(setup: Setup, object_name: str) -> str:
    """The approach of ``object_name`` in ``setup`` (resolves "top_or_lateral")."""
    if setup.approach == "top_or_lateral":
        return "lateral" if object_name in UPRIGHT else "top"
    return setup.approach


def nominal_yaw(setup: Setup, object_name: str) -> float:
    """Where the object lies in this setup (rad): drawn once, kept over the ten repetitions."""
    rng = np.random.default_rng(stable_seed("yaw", setup.key, object_name))
    return float(rng.uniform(-math.pi / 2, math.pi / 2))


def variable_direction(object_name: str) -> tuple[float, float]:
    """(elevation, azimuth offset) in rad of the operator's natural approach to an object."""
    rng = np.random.default_rng(stable_seed("variable", object_name))
    lo, hi = (10.0, 30.0) if object_name in UPRIGHT else (45.0, 80.0)
    return math.radians(rng.uniform(lo, hi)), math.radians(rng.uniform(-25.0, 25.0))


def look_rotation(forward, azimuth: float = 0.0) -> np.ndarray:
    """Camera optical frame (columns x, y, z) looking along ``forward``, image y "down" in the
    vertical plane of sight (toward the operator when looking straight down, at ``azimuth``)."""
    z = np.asarray(forward, dtype=float)
    z = z / np.linalg.norm(z)
    horiz = np.array([z[0], z[1], 0.0])
    if np.linalg.norm(horiz) < 1e-6:
        horiz = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    horiz = horiz / np.linalg.norm(horiz)
    up = np.array([0.0, 0.0, 1.0])
    y = -(up - np.dot(up, z) * z)
    if np.linalg.norm(y) < 1e-6:      # looking straight down: "down" is toward the operator
        y = -horiz
    y = y / np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def _axis_rotation(rx: float, ry: float, rz: float) -> np.ndarray:
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rot_x @ rot_y @ rot_z


def reach_line(approach: str, centre, table_z: float, object_name: str = "",
               azimuth: float = 0.0):
    """The straight reach: ``f(distance) -> camera position`` and the camera rotation.

    Args:
        approach: "top", "lateral", "angulated" or "variable".
        centre: the object's centre (world, m), where the operator aims.
        table_z: the table's height (m).
        object_name: chooses the variable approach.
        azimuth: the operator's direction of reach (world yaw, rad; 0 = along +x).
    """
    require_name("approach", approach, ("top", "lateral", "angulated", "variable"))
    c = np.asarray(centre, dtype=float)
    if approach == "lateral":
        height = max(table_z + LATERAL_MIN_HEIGHT, c[2] + 0.03)
        h = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
        mid = (START_DISTANCE + END_DISTANCE) / 2
        rot = look_rotation(c - (np.array([c[0], c[1], height]) - h * mid), azimuth)

        def position(distance: float) -> np.ndarray:
            return np.array([c[0], c[1], height]) - h * distance
        return position, rot
    if approach == "top":
        elevation = math.pi / 2
    elif approach == "angulated":
        elevation = math.radians(60.0)
    else:
        elevation, offset = variable_direction(object_name)
        azimuth += offset
    h = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    d = math.cos(elevation) * h - math.sin(elevation) * np.array([0.0, 0.0, 1.0])
    rot = look_rotation(d, azimuth)
    return (lambda distance: c - d * distance), rot


def hand_path(approach: str, centre, table_z: float, shake: Shake, object_name: str = "",
              n_frames: int = N_FRAMES) -> list[tuple[np.ndarray, np.ndarray]]:
    """The camera's (position, rotation) at each of ``n_frames`` frames of the reach.

    Frames are taken at even times over the reach's ``shake.duration_s``, the distance following
    a minimum-jerk profile from :data:`START_DISTANCE` to :data:`END_DISTANCE`; the shake's
    offsets (in the camera frame) are added at each frame's time.
    """
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    position, rot = reach_line(approach, centre, table_z, object_name)
    poses = []
    for k in range(n_frames):
        tau = (k + 0.5) / n_frames
        dist = START_DISTANCE + (END_DISTANCE - START_DISTANCE) * min_jerk(tau)
        dpos, drot = shake.offset(tau * shake.duration_s)
        poses.append((position(dist) + rot @ dpos, rot @ _axis_rotation(*drot)))
    return poses


__all__ = ["Setup", "SETUPS", "SETUP_KEYS", "UPRIGHT", "get_setup", "approach_for", "nominal_yaw",
           "variable_direction", "look_rotation", "reach_line", "hand_path", "stable_seed",
           "N_FRAMES", "START_DISTANCE", "END_DISTANCE"]
