"""FastOrient: lightweight computer vision for wrist control in assistive robotic grasping.

The public API (see README "Library"):

- :class:`FastOrient` -- ``detect(rgb)`` on one frame, ``estimate(frames)`` over several;
- :class:`Params` -- every threshold of the paper's Algorithm 1, with ``mode="paper"`` for the
  paper's behaviour and the default ``mode="improved"``;
- :class:`Detection` and :class:`Estimate` -- the results.

Angles are radians in (-pi/2, pi/2], measured from the image +x axis counter-clockwise as seen
on screen (MATLAB regionprops' Orientation).

The names are imported lazily (PEP 562): ``import fastorient.msg`` -- what Debian's rostopic,
rosservice, rosbag and rqt do with ``/usr/bin/python3`` -- must not need OpenCV or numpy, and
dynamic_reconfigure's generator imports only :class:`Params` (pure Python).
"""
import importlib

_LAZY = {"FastOrient": "fastorient.vision.detector", "Detection": "fastorient.vision.detector",
         "Estimate": "fastorient.vision.detector", "Params": "fastorient.vision.params"}

__all__ = ["FastOrient", "Params", "Detection", "Estimate"]
__version__ = "0.1.0"


def __getattr__(name):
    if name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'fastorient' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
