"""The simulator-only operations of :class:`~fastorient.sim.runner.SimRunner`, for the evaluation and tests.

A mixin: the scene reset, the ground truth (the object's true pose and axis, held, lift: for
scoring), hiding the object (lost-target tests), the evaluation's scripted approach and a stop.
sim_node offers them as services only with ``~evaluation_services``; nothing in the grasp path
calls them. They run on the runner's simulation thread (``self.call``, ``self._interrupted``).
"""
from __future__ import annotations

import math
from typing import Optional


class Stopped(Exception):
    """Raised inside a blocking motion's physics steps when a stop or a reset interrupts it."""


class SceneServices:
    """reset_scene, ground_truth, hide_object, stop, reach (needs SimRunner's world, driver, call)."""

    #: ``f(spec)`` run on the simulation thread right after every scene reset (quiet: no hooks).
    after_reset = None

    def reset_scene(self, object: str = "", background: str = "", approach: str = "",
                    yaw: Optional[float] = None, seed: int = 0):
        """Build a new scene (ends a running motion first); empty names take the defaults.

        Returns the SceneSpec. Raises ValueError for a bad name, yaw or seed (nothing changes).
        """
        if yaw is not None and not math.isfinite(yaw):
            raise ValueError(f"yaw must be a finite angle in rad (or None: drawn from the seed), got {yaw}")
        args = (object or "banana", background or "beige", approach or "top",
                None if yaw is None else float(yaw), int(seed))
        return self._interrupted(lambda: self._reset(*args))

    def _reset(self, obj, background, approach, yaw, seed):
        from fastorient.sim.scene import place
        place(obj, background, approach, yaw, seed)  # checked first: a bad scene changes nothing
        quiet, self._quiet = self._quiet, True
        try:
            spec = self.world.reset(obj, background, approach, yaw=yaw, seed=seed)
            if self.after_reset is not None:   # e.g. sim_node's extra objects and gaze user
                self.after_reset(spec)
        finally:
            self._quiet = quiet
        self.driver.reset()
        self._next_cam = self._next_state = 0.0
        return spec

    def scene_text(self) -> str:
        s = self.world.scene
        return (f"scene {s.object} on {s.background}, {s.approach} approach, yaw "
                f"{math.degrees(s.yaw):.1f} deg, seed {s.seed}")

    def ground_truth(self, with_mask: bool = False) -> dict:
        """What the simulator knows now: ``{"truth": GroundTruth, "scene": SceneSpec,
        "insert_limit": m, "sim_time": s}``."""
        def job():
            from fastorient.control.gripper_geometry import insert_limit
            from fastorient.sim.scene import TABLE
            w = self.world
            gt = w.ground_truth(with_mask=with_mask)
            pose = w.camera_pose()
            opening = float(w.robot.finger_q().mean())
            return {"truth": gt, "scene": w.scene, "sim_time": w.sim_time,
                    "insert_limit": insert_limit(pose.position, pose.rotation, TABLE.top_z, opening)}
        return self.call(job, in_motion_ok=True)

    def hide_object(self) -> None:
        """Take the target off the table until the next reset."""
        self.call(self.world.hide_object, in_motion_ok=True)

    def stop(self) -> None:
        """End a running motion; the arm holds still and a running gripper goal is canceled."""
        def job():
            self.driver.hold()
            self.driver.gripper_cancel()
        self._interrupted(job)

    def reach(self, fraction: float) -> tuple[bool, str]:
        """The evaluation's scripted approach: the camera along the approach line to ``fraction``.

        Blocks until done, failed or stopped. Returns (ok, message).

        Raises:
            ValueError: ``fraction`` not a finite number in [0, 1].
        """
        fraction = float(fraction)
        if not (math.isfinite(fraction) and 0.0 <= fraction <= 1.0):
            raise ValueError(f"REACH fraction must be in [0, 1], got {fraction!r}")

        def job():
            self.driver.hold()
            self._in_motion = True
            try:
                ok = self.world.move_along_approach(fraction)
            except Stopped:
                self.driver.hold()
                return False, "stopped"
            finally:
                self._in_motion = False
            if ok:
                return True, f"REACH {fraction:g} done"
            return False, f"REACH {fraction:g} could not be done (out of reach or joint limits)"
        return self.call(job)
