"""GRASP, LIFT and VERIFY: the blind final approach, the grip, the lift, and whether it holds.

A mixin of :class:`~fastorient.control.supervisor.machine.GraspSupervisor`; the state lives there.

Everything here is what a real arm knows: the camera's pose from tf, the table plane (a
parameter), the gripper's shape (:mod:`fastorient.control.gripper_geometry`) and the gripper
action's result. The object is held when the fingers stalled on it before closing fully (a gap
wider than ``hold_min_gap``) and their gap has not closed since (an object that slips out lets
the squeezing fingers close); it is lifted when the camera rose by ``lift_success`` of the lift.
"""
from __future__ import annotations

import math

import numpy as np

from fastorient.control import gripper_geometry
from fastorient.control.supervisor.types import CommandKind, Stage
from fastorient.sim import urdf_model


class GraspStages:
    """GRASP's sub-steps: "to insert" (waiting for a pose), "inserting", "closing"."""

    def _start_insert(self, obs, t):
        self._enter(Stage.GRASP, t)
        self._sub = "to insert"
        return self._insert(obs, t)

    def _insert(self, obs, t):
        cfg = self.config
        if obs.camera_position is None or obs.camera_rotation is None:
            return self._hold("waiting for the camera pose (tf) for the final approach")
        depth = self.servo_stage.depth_estimate if self.servo_stage is not None else self._depth
        rot = np.asarray(obs.camera_rotation, dtype=float)
        down = -float(rot[2, 2])
        if obs.surface_z is not None and down > 0.5:
            # The table plane says how far the object's centre is along the optical axis; the
            # servo's area-based estimate is short when the target entered the view cut by the
            # border (its first area was too small). The deeper of the two, bounded by the table.
            above = float(obs.camera_position[2]) - float(obs.surface_z) - cfg.object_centre_height
            depth = max(depth, above / down)
        distance = max(0.0, depth - cfg.grasp_depth)
        if obs.surface_z is not None:
            opening = obs.gripper_opening / 2 if obs.gripper_opening is not None else urdf_model.FINGER_TRAVEL
            limit = gripper_geometry.insert_limit(obs.camera_position, obs.camera_rotation, obs.surface_z,
                                                  opening, cfg.table_margin)
            distance = min(distance, limit)
        self._info.insert_distance = distance
        self._sub = "inserting"
        if distance <= 1e-4:
            self._sub = "closing"
            return self._motion(CommandKind.CLOSE_GRIPPER, message="close the gripper")
        target = np.asarray(obs.camera_position, dtype=float) + rot[:, 2] * distance
        return self._move(CommandKind.INSERT, target, rot, cfg.insert_speed,
                          f"final approach {distance * 100:.1f} cm")

    def _grasp(self, obs, frame, t):
        if self._sub == "to insert":
            return self._insert(obs, t)
        if not self._motion_done(obs):
            return self._hold(self._sub)
        if self._sub == "inserting":
            self._sub = "closing"
            return self._motion(CommandKind.CLOSE_GRIPPER, message="close the gripper")
        if obs.camera_position is None or obs.camera_rotation is None:
            return self._hold("closed: waiting for the camera pose (tf) for the lift")
        g, pending = obs.gripper, self._pending
        if g is None or (pending is not None and g.seq != pending.seq):
            return self._finish(Stage.ABORTED, t, "no result from the gripper")
        self._info.grip_width = float(g.position)
        if not (g.stalled and g.position > self.config.hold_min_gap):
            return self._finish(Stage.ABORTED, t, f"nothing between the fingers: the gripper closed to "
                                f"{g.position * 1000:.1f} mm without stalling")
        self._enter(Stage.LIFT, t)
        self._lift_from = float(obs.camera_position[2])
        target = np.asarray(obs.camera_position, dtype=float) + np.array([0.0, 0.0, self.config.lift_height])
        return self._move(CommandKind.LIFT, target, obs.camera_rotation, self.config.lift_speed,
                          f"lift {self.config.lift_height * 100:.0f} cm")

    def _lift(self, obs, frame, t):
        if not self._motion_done(obs):
            return self._hold("lifting")
        self._enter(Stage.VERIFY, t)
        self._verify_t0 = t
        return self._hold("verifying the hold")

    def _verify(self, obs, frame, t):
        cfg = self.config
        if obs.camera_position is None:
            return self._hold("verifying: waiting for the camera pose (tf)")
        rise = float(obs.camera_position[2]) - self._lift_from
        self._info.lift_height = rise
        gap = obs.gripper_opening
        # The fingers keep squeezing after the stall: if the object slips out they close.
        still = gap is None or not math.isfinite(gap) or gap > cfg.hold_min_gap
        self._info.held = bool(still)
        if not still:
            return self._finish(Stage.ABORTED, t, f"object not held: the fingers closed to {gap * 1000:.1f} mm")
        if not (rise >= cfg.lift_success * cfg.lift_height):
            return self._finish(Stage.ABORTED, t, f"lifted only {rise * 100:.1f} cm")
        if t - self._verify_t0 >= cfg.verify_time:
            return self._finish(Stage.SUCCEEDED, t, "")
        return self._hold("verifying the hold")


__all__ = ["GraspStages"]
