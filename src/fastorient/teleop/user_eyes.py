"""The scripted user's eyes (no ROS): what it saw one reaction time ago, and how well.

:class:`Eyes` keeps the percepts handed to :class:`~fastorient.teleop.user_model.UserModel`,
gives back the newest one at least a reaction time old (:meth:`Eyes.delayed`) and sees it with
errors that drift rather than flicker (:meth:`Eyes.perceive`: an Ornstein-Uhlenbeck process of
time constant ``UserConfig.noise_tau`` on the image offset, the log of the distance and the
wrist angle, of spreads ``offset_noise``, ``distance_noise`` and ``angle_noise``). Every draw
comes from the user's generator.
"""
from __future__ import annotations

import collections
import math
from typing import Optional

import numpy as np

from fastorient.teleop.user_types import Percept, UserConfig
from fastorient.vision.axial import wrap_axial


class Eyes:
    """The user's view of its percepts: delayed and noisy (see the module docstring).

    Args:
        config: the user's habits (the noise settings).
        rng: the user's ``numpy.random.Generator``.
    """

    def __init__(self, config: UserConfig, rng: np.random.Generator):
        self.config = config
        self.rng = rng
        self._seen: collections.deque = collections.deque()
        self._noise, self._noise_t = np.zeros(4), None   # perception errors (offset x, y, log d, angle)
        self._last_seen: Optional[Percept] = None
        #: The newest percept, as seen, with the object in view (None before one).
        self.last_visible: Optional[Percept] = None

    @property
    def newest(self) -> Optional[Percept]:
        """The newest percept handed in (None before the first)."""
        return self._seen[-1] if self._seen else None

    def add(self, percept: Percept) -> None:
        """Keep ``percept`` unless it is no newer than the newest kept."""
        if not self._seen or percept.t > self._seen[-1].t:
            self._seen.append(percept)

    def delayed(self, t: float, reaction_time: float) -> Optional[Percept]:
        """The newest percept at least one reaction time old."""
        due = t - reaction_time + 1e-9
        while len(self._seen) > 1 and self._seen[1].t <= due:
            self._seen.popleft()
        return self._seen[0] if self._seen[0].t <= due else None

    def perceive(self, p: Percept) -> Percept:
        """``p`` through the user's eyes: errors that drift (Ornstein-Uhlenbeck, ``noise_tau``)."""
        if self._last_seen is not None and self._last_seen.t == p.t:
            return self._last_seen
        cfg = self.config
        sd = np.array([cfg.offset_noise, cfg.offset_noise, cfg.distance_noise, cfg.angle_noise])
        draw = self.rng.normal(size=4)
        if self._noise_t is None:
            self._noise = sd * draw
        else:
            a = math.exp(-max(p.t - self._noise_t, 0.0) / cfg.noise_tau)
            self._noise = a * self._noise + math.sqrt(1.0 - a * a) * sd * draw
        self._noise_t = p.t
        n = self._noise
        ox, oy = p.offset
        noisy = Percept(
            t=p.t, visible=bool(p.visible), offset=(float(ox + n[0]), float(oy + n[1])),
            distance=float(p.distance * math.exp(n[2])) if math.isfinite(p.distance) else math.nan,
            wrist_error=float(wrap_axial(p.wrist_error + n[3])) if math.isfinite(p.wrist_error) else math.nan,
            grasp=p.grasp)
        self._last_seen = noisy
        if noisy.visible:
            self.last_visible = noisy
        return noisy


__all__ = ["Eyes"]
