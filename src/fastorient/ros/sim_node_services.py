"""sim_node's evaluation services (``~evaluation_services``): a mixin of :class:`~fastorient.ros.sim_node.SimNode`.

``reset_scene``, ``get_ground_truth`` (the truth, for scoring only), ``motion`` (the evaluation's
scripted reach), ``stop``, ``hide_object`` and ``step`` (lock-step). Each converts its request,
calls the node's :class:`~fastorient.sim.runner.SimRunner` (``self.runner``), and answers
``success=False`` with the reason on a bad request or a failed call: the node keeps running.
"""
import math

import rospy
from std_srvs.srv import Trigger, TriggerResponse

from fastorient.ros.sim_commands import CommandRejected, check_motion
from fastorient.srv import (GetGroundTruth, GetGroundTruthResponse, ResetScene, ResetSceneResponse,
                            SimMotion, SimMotionResponse, StepSim, StepSimResponse)

#: The evaluation's services (none with ~evaluation_services false).
EVALUATION_SERVICES = ("reset_scene", "get_ground_truth", "motion", "stop", "hide_object", "step")


class EvaluationServices:
    """The services; needs ``self.runner``."""

    def advertise_services(self):
        """Offer :data:`EVALUATION_SERVICES`."""
        rospy.Service("reset_scene", ResetScene, self._srv_reset)
        rospy.Service("get_ground_truth", GetGroundTruth, self._srv_ground_truth)
        rospy.Service("motion", SimMotion, self._srv_motion)
        rospy.Service("stop", Trigger, self._srv_stop)
        rospy.Service("hide_object", Trigger, self._srv_hide)
        rospy.Service("step", StepSim, self._srv_step)

    def _srv_reset(self, req):
        if math.isinf(req.yaw):
            message = f"yaw must be a finite angle in rad (NaN = drawn from the seed), got {req.yaw}"
            rospy.logerr("sim_node: reset_scene refused: %s", message)
            return ResetSceneResponse(success=False, message=message)
        yaw = None if math.isnan(req.yaw) else float(req.yaw)
        try:
            self.runner.reset_scene(req.object, req.background, req.approach, yaw, req.seed)
        except (ValueError, RuntimeError, TimeoutError) as err:
            rospy.logerr("sim_node: reset_scene refused: %s", err)
            return ResetSceneResponse(success=False, message=str(err))
        text = self.runner.scene_text()
        rospy.loginfo("sim_node: %s", text)
        return ResetSceneResponse(success=True, message=text)

    def _srv_ground_truth(self, req):
        try:
            found = self.runner.ground_truth(with_mask=bool(req.with_mask))
        except (RuntimeError, ValueError, TimeoutError) as err:
            return GetGroundTruthResponse(success=False, message=str(err))
        gt, s = found["truth"], found["scene"]
        r = GetGroundTruthResponse(success=True, message="")
        r.object, r.background, r.approach = s.object, s.background, s.approach
        r.yaw, r.seed, r.round = float(s.yaw), int(s.seed), bool(gt.round)
        r.object_angle, r.gripper_angle = float(gt.object_angle), float(gt.gripper_angle)
        r.mask_angle = float("nan") if gt.mask_angle is None else float(gt.mask_angle)
        r.area = int(gt.area_px or 0)
        r.visible = bool(gt.visible)
        r.centroid.x, r.centroid.y = map(float, gt.centroid_px)
        r.distance, r.held, r.lift_height = float(gt.distance), bool(gt.held), float(gt.lift_height)
        (r.object_pose.position.x, r.object_pose.position.y,
         r.object_pose.position.z) = map(float, gt.object_position)
        (r.object_pose.orientation.x, r.object_pose.orientation.y, r.object_pose.orientation.z,
         r.object_pose.orientation.w) = map(float, gt.object_quaternion)
        r.wrist_angle = float(gt.wrist_angle)
        r.insert_limit = float(found["insert_limit"])
        r.sim_time = float(found["sim_time"])
        return r

    def _srv_motion(self, req):
        try:
            fraction = check_motion(req.kind, req.value)
        except CommandRejected as err:
            rospy.logerr("sim_node: motion refused: %s", err)
            return SimMotionResponse(success=False, message=f"bad request: {err}")
        try:
            ok, message = self.runner.reach(fraction)
        except (TimeoutError, RuntimeError, ValueError) as err:
            ok, message = False, str(err)
        if not ok:
            rospy.logwarn("sim_node: motion REACH(%g) failed: %s", fraction, message)
        return SimMotionResponse(success=ok, message=message)

    def _srv_stop(self, req):
        return self._trigger(self.runner.stop, "stopped")

    def _srv_hide(self, req):
        return self._trigger(self.runner.hide_object, "object hidden (reset_scene brings it back)")

    @staticmethod
    def _trigger(call, done: str) -> TriggerResponse:
        """A Trigger service's answer: ``done`` when ``call()`` worked, else why it did not."""
        try:
            call()
        except (RuntimeError, TimeoutError) as err:
            return TriggerResponse(success=False, message=str(err))
        return TriggerResponse(success=True, message=done)

    def _srv_step(self, req):
        try:
            ok = self.runner.step(int(req.steps))
            message = "" if ok else "timeout"
        except ValueError as err:
            ok, message = False, str(err)
        return StepSimResponse(success=ok, message=message, sim_time=self.runner.sim_time,
                               frames=self.runner.frames)


__all__ = ["EvaluationServices", "EVALUATION_SERVICES"]
