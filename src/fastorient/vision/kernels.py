"""The structuring elements of improved mode's morphology (a ROS-free leaf module, so that
every step can import it: :mod:`~fastorient.vision.steps` imports the foreground step)."""
from __future__ import annotations

import cv2
import numpy as np

#: The 3x3 square: one-pixel gradients, erosions and the learned cue's cleaning.
SQUARE = np.ones((3, 3), np.uint8)
SQUARE.flags.writeable = False


def ellipse(diameter: int) -> np.ndarray:
    """An elliptical (disc) structuring element ``diameter`` pixels across."""
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (diameter, diameter))
