"""AprilTag markers in a scene-camera image -> the image-to-surface homography (no ROS).

What Pupil's Surface Tracker does with the markers a user puts around a surface: it detects
them in the scene camera's image and, knowing where each marker's corners lie in the surface's
coordinates, fits the homography from the image to the surface; a gaze point in the image then
has surface coordinates (origin bottom-left, x right, y up). Markers are tag36h11 (OpenCV's
``DICT_APRILTAG_36h11``); at least ``min_markers`` of the surface's markers must be seen.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import cv2
import numpy as np

from fastorient.gaze.surface import apply_homography


@dataclass(frozen=True)
class SurfaceFit:
    """A fitted surface: ``h`` maps image pixels to surface coordinates; ``markers`` were seen."""

    h: np.ndarray
    markers: tuple
    rms_px: float

    def to_surface(self, pixels) -> np.ndarray:
        """Pixels (N, 2) -> surface coordinates (N, 2)."""
        return apply_homography(self.h, pixels)


class MarkerSurface:
    """A surface defined by markers.

    Args:
        marker_corners: id -> 4x2 surface coordinates of the marker's corners in OpenCV's order
            (the marker image's top-left, top-right, bottom-right, bottom-left).
        min_markers: markers needed for a fit.
        dictionary: an OpenCV aruco dictionary id.
    """

    def __init__(self, marker_corners: dict, min_markers: int = 2,
                 dictionary: int = cv2.aruco.DICT_APRILTAG_36h11):
        self.marker_corners = {int(k): np.asarray(v, float).reshape(4, 2) for k, v in marker_corners.items()}
        self.min_markers = int(min_markers)
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        params.adaptiveThreshWinSizeMin = 5
        params.adaptiveThreshWinSizeMax = 35
        params.minMarkerPerimeterRate = 0.01
        self.detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(dictionary), params)

    def detect(self, rgb: np.ndarray) -> dict:
        """id -> 4x2 image corners of this surface's markers seen in ``rgb``."""
        gray = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
        corners, ids, _ = self.detector.detectMarkers(gray)
        found = {}
        if ids is not None:
            for c, i in zip(corners, ids.ravel()):
                if int(i) in self.marker_corners:
                    found[int(i)] = c.reshape(4, 2).astype(float)
        return found

    def fit(self, rgb: np.ndarray) -> Optional[SurfaceFit]:
        """The image -> surface homography from the markers seen, or None (too few)."""
        found = self.detect(rgb)
        if len(found) < self.min_markers:
            return None
        img = np.concatenate([found[i] for i in sorted(found)])
        surf = np.concatenate([self.marker_corners[i] for i in sorted(found)])
        h, _ = cv2.findHomography(img, surf, 0)
        if h is None:
            return None
        # the reprojection error in pixels, through the inverse map
        back = apply_homography(np.linalg.inv(h), surf)
        rms = float(np.sqrt(np.mean(np.sum((back - img) ** 2, axis=1))))
        return SurfaceFit(h, tuple(sorted(found)), rms)


__all__ = ["MarkerSurface", "SurfaceFit"]
