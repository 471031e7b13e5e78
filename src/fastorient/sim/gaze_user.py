"""The simulated gaze user with a Pupil Core: intent -> Pupil's surface gaze, frame by frame (no ROS).

It composes the scene (:mod:`fastorient.sim.gaze_scene`: markers, head camera, objects), the
user model (:class:`fastorient.gaze.user_model.GazeUser`) and the Surface Tracker's mapping
(:class:`fastorient.gaze.marker_surface.MarkerSurface`), as Pupil Capture would:

1. :meth:`SimGazeUser.calibrate` renders the head camera, detects the markers and fits the
   image -> surface homography (once per scene: the user's head is still);
2. the user's intent (:meth:`look_at_object`, :meth:`look_at_table`, :meth:`look_away`,
   :meth:`look_nowhere`) gives the model its points of interest; this reads the simulator's
   truth (where the objects are), which is the user's knowledge, not the grasp path's;
3. :meth:`frames_until` turns the model's samples (gaze directions in the head camera) into
   pixels and, through the homography, into surface coordinates: one batch per scene-camera
   frame (``frame_rate``), each batch one ``surfaces.<name>`` message.

A parallax is real here as with Pupil: the surface map is the table's plane, so a gaze on the
top of an object maps onto the table behind it, seen from the seat.
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from fastorient.gaze.marker_surface import MarkerSurface, SurfaceFit
from fastorient.gaze.sample import GazeSample, on_surface
from fastorient.gaze.user_model import GazeUser, UserModelConfig
from fastorient.sim.scene import TABLE

#: Where "away" looks: the table in front of the seat, off the surface.
AWAY_POINT = (0.775, -0.62, TABLE.top_z)


class SimGazeUser:
    """One simulated user at the seat of a :class:`~fastorient.sim.gaze_scene.GazeScene`.

    Args:
        scene: the gaze scene (markers, head camera, objects).
        config: the user model's numbers.
        seed: the user's randomness (calibration offset, noise, blinks, ...).
        frame_rate: [Hz] scene-camera frames (one surface message each).
    """

    def __init__(self, scene, config: UserModelConfig = UserModelConfig(), seed: int = 0,
                 frame_rate: float = 30.0):
        if not frame_rate > 0:
            raise ValueError("frame_rate must be > 0")
        self.scene = scene
        self.config = config
        self.model = GazeUser(config, np.random.default_rng(seed))
        self.surface = MarkerSurface(scene.layout.marker_corners())
        self.fit: Optional[SurfaceFit] = None
        self.frame_period = 1.0 / frame_rate
        self.intent = "nowhere"
        self._target = None         # () -> (key, world points) or None
        self._next_sample = None
        self._next_frame = None
        self._pending: list = []
        self.model.glance_points(scene.head.to_eye([AWAY_POINT]))

    def calibrate(self) -> Optional[SurfaceFit]:
        """Detect the markers in the head camera's image and fit the surface (None: too few)."""
        self.fit = self.surface.fit(self.scene.head.render())
        return self.fit

    # ------------------------------------------------------------------ intent
    def look_at_object(self, index: int) -> None:
        """Look at the scene's object ``index`` (0 = the world's target, then the extras)."""
        if not 0 <= index < len(self.scene.objects):
            raise ValueError(f"object {index}: the scene has {len(self.scene.objects)} objects")
        obj = self.scene.objects[index]
        self.intent = f"object {index} ({obj.name})"
        self._target = lambda: (("object", index), self.scene.points_of_interest(obj))

    def look_at_table(self, x: float, y: float) -> None:
        """Look at the table at world (x, y)."""
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError("table point must be finite")
        self.intent = f"table {x:.3f} {y:.3f}"
        point = np.array([[x, y, TABLE.top_z]])
        self._target = lambda: (("table", x, y), point)

    def look_away(self) -> None:
        """Look off the surface (the table in front of the seat)."""
        self.intent = "away"
        self._target = lambda: (("away",), np.array([AWAY_POINT]))

    def look_nowhere(self) -> None:
        """No gaze at all (the tracker sees no eye)."""
        self.intent = "nowhere"
        self._target = None

    def double_blink(self, t: float) -> None:
        self.model.double_blink(t)

    # ------------------------------------------------------------------ samples
    def _aim(self) -> None:
        if self._target is None:
            self.model.look_at(None, None)
            return
        key, points = self._target()
        self.model.look_at(key, self.scene.head.to_eye(points))

    def _sample(self, t: float) -> Optional[GazeSample]:
        s = self.model.sample(t)
        if s is None or self.fit is None:
            return None
        px = self.scene.head.pixels(s.direction[None, :])
        if not np.all(np.isfinite(px)):
            return None
        x, y = self.fit.to_surface(px)[0]
        return GazeSample(float(x), float(y), s.confidence, on_surface(x, y), float(t))

    def frames_until(self, t: float) -> list:
        """The scene frames up to time ``t`` (s): a list of (frame time, [GazeSample]) batches;
        a frame without the surface (no fit) or without samples gives none."""
        if self._next_sample is None:
            self._next_sample = t
            self._next_frame = t + self.frame_period
        period = 1.0 / self.config.rate
        out = []
        while self._next_frame <= t + 1e-9:
            self._aim()   # the objects may have moved (a lift): once per frame
            while self._next_sample <= self._next_frame + 1e-9:
                s = self._sample(self._next_sample)
                if s is not None:
                    self._pending.append(s)
                self._next_sample += period
            if self._pending and self.fit is not None:
                out.append((self._next_frame, self._pending))
            self._pending = []
            self._next_frame += self.frame_period
        return out


__all__ = ["SimGazeUser", "AWAY_POINT"]
