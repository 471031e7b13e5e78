"""Ground truth of a scene: the object's long-axis angle as the wrist camera sees it, and holding.

The angle follows the vision API: radians in (-pi/2, pi/2], from image +x counter-clockwise as
seen on screen (image y points down), i.e. MATLAB regionprops' Orientation. It is computed from
the model: the two ends of the object's long axis (:func:`fastorient.sim.objects.long_axis_endpoints`)
projected with the camera's intrinsics. :func:`mask_angle` gives the same quantity from the
segmentation mask (second-order moments, as regionprops does), as a cross-check.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from fastorient.vision.axial import wrap_axial


def segment_angle(uv0, uv1) -> float:
    """Image angle of the segment from pixel ``uv0`` to ``uv1`` (screen counter-clockwise)."""
    return wrap_axial(math.atan2(-(uv1[1] - uv0[1]), uv1[0] - uv0[0]))


def mask_angle(mask: np.ndarray) -> float | None:
    """Orientation of a binary mask's equivalent ellipse (regionprops convention), or None."""
    m = cv2.moments(mask.astype(np.uint8), binaryImage=True)
    if m["m00"] < 1:
        return None
    return wrap_axial(-0.5 * math.atan2(2 * m["mu11"], m["mu20"] - m["mu02"]))


@dataclass(frozen=True)
class GroundTruth:
    """What the simulator knows about the target at one instant.

    Attributes:
        object_name: the object's name.
        round: the object has no meaningful long axis (the wrist should not rotate).
        object_angle: long-axis angle in the wrist image from the model (rad, vision convention).
        gripper_angle: the perpendicular axis, where the fingers should close (rad).
        mask_angle: the same angle from the segmentation mask, None when not visible/rendered.
        visible: the object's centre projects inside the image in front of the camera (False
            while the object is hidden, see SimWorld.hide_object).
        centroid_px: (u, v) of the projected centre.
        area_px: segmentation mask area (px), None when no mask was rendered.
        distance: camera to object centre (m).
        held: both fingers touch the object.
        lift_height: height of the object above its resting height (m).
        object_position: world position of the object's centre (m).
        object_quaternion: world orientation (x, y, z, w).
        wrist_angle: wrist_3 joint angle when this was taken (rad).
    """

    object_name: str
    round: bool
    object_angle: float
    gripper_angle: float
    mask_angle: float | None
    visible: bool
    centroid_px: tuple[float, float]
    area_px: int | None
    distance: float
    held: bool
    lift_height: float
    object_position: tuple[float, float, float]
    object_quaternion: tuple[float, float, float, float]
    wrist_angle: float
