"""ORIENT: look at the object in view, decide the wrist, and (after a tilted view) look again from above.

A mixin of :class:`~fastorient.control.supervisor.machine.GraspSupervisor`; the state lives there.

The look takes ``n_frames`` fresh frames with the arm still and asks FastOrient for the axial
median. Its distance to the object comes from the table plane: the ray through the target's
centroid meets the plane ``object_centre_height`` above the table; from a camera looking nearly
level (more than ``level_tilt`` from straight down), where that ray meets the plane far behind a
tall object, the object's lowest image point is where it stands on the table instead, and the
centroid's ray is taken to that horizontal distance. Nothing found (or an object
too long to fit once turned) backs the camera off along its optical axis once (``retry_backoff``)
and looks again; nothing found again refuses the grasp with no wrist motion. An object so far off
the image centre that it would cross the border as the view turns about the optical axis is first
brought onto the axis by a move across it (``centre_before_turn``); then the wrist turns.
"""
from __future__ import annotations

import math

import numpy as np

from fastorient.control import grasp_geometry
from fastorient.control.supervisor.types import CommandKind, Stage


class LookStages:
    """ORIENT's sub-steps: "" (looking), "backing off", "centring", "rotating", "refining",
    "rerotating"."""

    def _orient(self, obs, frame, t):
        if self._sub == "backing off":
            if not self._motion_done(obs):
                return self._hold("backing off")
            self._sub = ""
            self._look_after = t
            return self._hold("looking again")
        if self._sub == "refining":
            return self._refine(obs, frame, t)
        if self._sub == "centring":
            if not self._motion_done(obs):
                return self._hold("centring the object before the turn")
            return self._rotate_wrist(self._info.wrist_target)
        if self._sub == "rerotating":
            if self._motion_done(obs):
                return self._begin_servo(t)
            return self._hold("correcting the wrist")
        if self._sub == "rotating":
            if not self._motion_done(obs):
                return self._hold("rotating the wrist" if not self._info.top_down else "to the pre-grasp")
            if self._info.top_down and self.config.refine_frames > 0:
                self._sub = "refining"
                self._look_after = t  # frames taken during the motion do not count
                return self._hold("from above: looking again")
            return self._begin_servo(t)
        return self._look(obs, frame, t)

    def _look(self, obs, frame, t):
        cfg = self.config
        est = self._decided_on
        if est is None:
            est = self._collect(obs, self._after_motion(obs, frame, t), cfg.n_frames)
            if est is None:
                return self._hold(f"frames {len(self._looked)}/{cfg.n_frames}")
        if obs.camera_position is None or obs.camera_rotation is None:
            self._decided_on = est  # decide once tf gives the pose again (ORIENT's timeout bounds it)
            return self._hold("waiting for the camera pose (tf)")
        self._decided_on = None
        hits = [d for d in est.detections if d.found]
        self.last_detection = hits[-1] if hits else est.detections[-1]
        self._info.found = bool(est.found)
        self._info.n_found = int(est.n_found)
        majors = [d.major_axis for d in hits if math.isfinite(d.major_axis)]
        too_big = bool(majors) and obs.intrinsics is not None and float(np.median(majors)) > \
            cfg.servo_fit * min(obs.intrinsics.width, obs.intrinsics.height)
        if (not est.found or too_big) and cfg.retry_backoff > 0 and not self._retried:
            # Not seen, or so long that turned along the image's short side it would cover the
            # border (where FastOrient's improved mode learns the background): look from farther.
            self._retried = True
            self._sub = "backing off"
            rot = np.asarray(obs.camera_rotation, dtype=float)
            back = np.asarray(obs.camera_position, dtype=float) - rot[:, 2] * cfg.retry_backoff
            return self._move(CommandKind.BACKOFF, back, rot, cfg.pregrasp_speed,
                              f"back off {cfg.retry_backoff * 100:.0f} cm and look again")
        # Only the look the grasp is decided on is the estimate (not one given up for a look
        # from farther back): its detections are of the frames taken since the last motion, the
        # ones a picture of ORIENT draws them on.
        self.estimate = est
        if not est.found:
            where = f" within {cfg.target_max_range:g} m on the table" if cfg.target_max_range else ""
            return self._finish(Stage.ABORTED, t, f"nothing in view: FastOrient found no target{where} in "
                                f"{len(est.detections)} frames (no wrist motion); bring the camera to the object")
        centroid = self._centroid(est)
        self._depth = self._look_depth(obs, centroid, self._foot(est))
        self._info.look_depth = self._depth
        self._info.object_angle = float(est.object_angle)
        self._info.gripper_angle = float(est.gripper_angle)
        self._info.spread = float(est.spread)
        self._info.is_round = bool(est.is_round)
        wrist_now = obs.wrist_angle
        if wrist_now is None or not math.isfinite(wrist_now):
            return self._finish(Stage.ABORTED, t, "wrist angle unknown (no joint_states)")
        wrist_now = float(wrist_now)
        self._info.wrist_start = wrist_now
        target = wrist_now
        if not est.is_round:
            try:
                target = float(self.wrist_rule(float(est.gripper_angle), wrist_now))
            except ValueError as exc:
                return self._finish(Stage.ABORTED, t, f"joint limits: {exc}")
        self._info.wrist_target = target
        self._info.wrist_rotation = target - wrist_now
        pregrasp = self._pregrasp_pose(obs, est, centroid)
        if pregrasp is not None:
            self._info.top_down = True
            self._sub = "rotating"
            return self._move(CommandKind.PREGRASP, pregrasp[0], pregrasp[1], cfg.pregrasp_speed,
                              "tilted view: take the grasp axis from straight above")
        if abs(self._info.wrist_rotation) < cfg.wrist_tolerance:
            self._info.wrist_rotation = 0.0
            self._info.wrist_target = wrist_now
            return self._begin_servo(t)
        centred = self._centring(obs, est, centroid)
        if centred is not None:
            self._sub = "centring"
            self._depth = centred[1]
            return self._move(CommandKind.CENTRE, centred[0], obs.camera_rotation, cfg.pregrasp_speed,
                              "centre the object before the wrist turns")
        return self._rotate_wrist(target)

    def _rotate_wrist(self, target):
        self._sub = "rotating"
        return self._motion(CommandKind.ROTATE_WRIST, wrist_angle=target,
                            message=f"rotate the wrist by {math.degrees(self._info.wrist_rotation):.1f} deg")

    def _centring(self, obs, est, centroid):
        """(camera position, distance) that put the object on the optical axis before the wrist
        turns; None when it stays clear of the border as the view turns (``centre_before_turn``)
        or its place on the table is unknown."""
        cfg = self.config
        k = obs.intrinsics
        majors = [d.major_axis for d in est.detections if d.found and math.isfinite(d.major_axis)]
        if not cfg.centre_before_turn or k is None or obs.surface_z is None or not majors:
            return None
        if grasp_geometry.swept_radius(centroid, float(np.median(majors)), k) <= \
                cfg.servo_fit * 0.5 * min(k.width, k.height):
            return None
        rot = np.asarray(obs.camera_rotation, dtype=float)
        pos = np.asarray(obs.camera_position, dtype=float)
        point = grasp_geometry.object_on_table(centroid, self._depth, k, pos, rot, obs.surface_z)
        if point is None:
            return None
        return grasp_geometry.centred_on(point, pos, rot)

    def _after_motion(self, obs, frame, t):
        """``frame`` unless it was taken before the last motion ended (it would be blurred or old)."""
        stamp = obs.frame_stamp if obs.frame_stamp is not None else t
        return frame if frame is not None and stamp >= self._look_after - 1e-9 else None

    def _collect(self, obs, frame, n):
        """Detect in ``frame`` (if any) for the look in progress; the look's estimate once ``n``
        frames are in, else None.

        Each frame is detected on the tick it comes (``FastOrient.detect``, then
        ``FastOrient.combine``: what ``estimate`` does), so no tick carries the whole look: on a
        loaded machine 15 detections at once took 0.6-1.7 s, in which nothing else was watched.
        The search mask is fixed at the look's first frame, so all its frames share it.
        """
        if frame is not None:
            if not self._looked:
                self._search = self._search_mask(obs)
            self._looked.append(self.detector.detect(frame, self._search))
        if len(self._looked) < n:
            return None
        detections, self._looked = self._looked, []
        return self.detector.combine(detections)

    @staticmethod
    def _centroid(est):
        hits = [d for d in est.detections if d.found]
        return (float(np.median([d.centroid[0] for d in hits])), float(np.median([d.centroid[1] for d in hits])))

    @staticmethod
    def _foot(est):
        """The median bottom-centre pixel (u, v) of the target's bounding box: where it meets the table."""
        hits = [d for d in est.detections if d.found]
        return (float(np.median([d.bbox[0] + d.bbox[2] / 2.0 for d in hits])),
                float(np.median([d.bbox[1] + d.bbox[3] for d in hits])))

    def _look_depth(self, obs, centroid, foot):
        """Camera-to-object distance from the table plane (see the module's docstring)."""
        cfg = self.config
        if obs.camera_position is None or obs.camera_rotation is None or obs.surface_z is None \
                or obs.intrinsics is None:
            return cfg.default_depth
        rot = np.asarray(obs.camera_rotation, dtype=float)
        pos = np.asarray(obs.camera_position, dtype=float)
        ray = grasp_geometry.pixel_ray(centroid[0], centroid[1], obs.intrinsics, rot)
        depth = None
        if grasp_geometry.tilt_from_vertical(rot) > cfg.level_tilt:
            contact = grasp_geometry.intersect_plane_z(
                pos, grasp_geometry.pixel_ray(foot[0], foot[1], obs.intrinsics, rot), float(obs.surface_z))
            horizontal = float(np.hypot(ray[0], ray[1]))
            if contact is not None and horizontal > 1e-3:
                depth = float(np.hypot(*(contact[:2] - pos[:2]))) / horizontal
        if depth is None:
            hit = grasp_geometry.intersect_plane_z(pos, ray, float(obs.surface_z) + cfg.object_centre_height)
            if hit is None:
                return cfg.default_depth
            depth = float(np.linalg.norm(hit - pos))
        return min(max(depth, cfg.servo_min_depth * 0.5), 2.0 * cfg.servo_max_depth)

    def _pregrasp_pose(self, obs, est, centroid):
        """The top-down pre-grasp (position, rotation) for a tilted camera, else None."""
        cfg = self.config
        if obs.camera_rotation is None or obs.camera_position is None or obs.surface_z is None \
                or obs.intrinsics is None:
            return None
        rot = np.asarray(obs.camera_rotation, dtype=float)
        pos = np.asarray(obs.camera_position, dtype=float)
        if grasp_geometry.tilt_from_vertical(rot) <= cfg.top_tilt:
            return None
        point = grasp_geometry.object_on_table(centroid, self._depth, obs.intrinsics, pos, rot, obs.surface_z)
        if point is None:
            return None
        axis = None if est.is_round else grasp_geometry.axis_on_table(
            centroid, float(est.object_angle), point, obs.intrinsics, pos, rot)
        toward = np.asarray(cfg.robot_xy, dtype=float) - point[:2]
        return grasp_geometry.top_down_pregrasp(point, axis, cfg.pregrasp_height, toward)

    def _refine(self, obs, frame, t):
        """The second look from the top-down pre-grasp: correct the wrist by what it sees."""
        est = self._collect(obs, self._after_motion(obs, frame, t), self.config.refine_frames)
        if est is None:
            return self._hold(f"from above: frames {len(self._looked)}/{self.config.refine_frames}")
        self.refined_estimate = est
        if not est.found:  # keep the first look's grasp; SERVO decides whether the target is there
            return self._begin_servo(t)
        hits = [d for d in est.detections if d.found]
        self.last_detection = hits[-1]
        self._info.refined = True
        self._info.refined_object_angle = float(est.object_angle)
        if est.is_round or obs.wrist_angle is None or not math.isfinite(obs.wrist_angle):
            return self._begin_servo(t)
        wrist_now = float(obs.wrist_angle)
        try:
            target = float(self.wrist_rule(float(est.gripper_angle), wrist_now))
        except ValueError:  # the pre-grasp's own wrist angle is within the limits: keep it
            return self._begin_servo(t)
        if abs(target - wrist_now) < self.config.wrist_tolerance:
            return self._begin_servo(t)
        self._info.refine_rotation = target - wrist_now
        self._info.wrist_target = target
        self._sub = "rerotating"
        return self._motion(CommandKind.ROTATE_WRIST, wrist_angle=target,
                            message=f"from above: correct the wrist by {math.degrees(target - wrist_now):.1f} deg")


__all__ = ["LookStages"]
