"""sim_node's gaze extras: more objects on the table, and the simulated gaze user with its Pupil
Capture stand-in.

With ``~extra_objects`` sim_node spawns more objects after every scene reset and publishes their
true poses on tf (``world -> extra_object_<i>``, i = 1, 2, ...; for scoring and tests only, as
``target_object``). With ``~gaze_user`` it also lays the surface's AprilTag markers, puts the
user's head camera at the seat (:mod:`fastorient.sim.gaze_scene`), fits the surface from the
markers it sees, and serves the simulated user's gaze (:mod:`fastorient.sim.gaze_user`) on Pupil
Capture's network API (:class:`fastorient.gaze.pupil_standin.PupilCaptureStandIn`, Pupil Remote
on ``~gaze_user_port``), one ``surfaces.<~gaze_user_surface>`` message per 30 Hz scene frame in
simulated time. When that port is taken (a real Pupil Capture, or another stand-in), the
simulated user is off and says so: gaze_node then reads whoever serves the port.

The user's intent (the simulator's truth: what the user wants, never read by the grasp path):

    gaze_user/intent   std_msgs/String in: ``object N`` (0 = the target, N = extra_object_N),
                       ``table X Y`` (world m), ``away`` (off the surface), ``nowhere`` (no gaze),
                       ``double_blink``; ``~gaze_user_intent`` is the first one
    gaze_user/state    std_msgs/String out (latched): the intent and the markers seen
"""
from __future__ import annotations

import rospy
from std_msgs.msg import String

from fastorient.sim.gaze_scene import parse_extra_objects

INTENTS = ("object N", "table X Y", "away", "nowhere", "double_blink")


def parse_intent(text: str) -> tuple:
    """``"object 1"`` -> ("object", 1); ``"table 0.9 0.2"`` -> ("table", 0.9, 0.2); ValueError."""
    parts = str(text).split()
    try:
        if len(parts) == 2 and parts[0] == "object":
            return ("object", int(parts[1]))
        if len(parts) == 3 and parts[0] == "table":
            return ("table", float(parts[1]), float(parts[2]))
    except ValueError:
        pass
    if len(parts) == 1 and parts[0] in ("away", "nowhere", "double_blink"):
        return (parts[0],)
    raise ValueError(f"gaze user intent {text!r}: one of {', '.join(INTENTS)}")


class SimGazeExtras:
    """Built by sim_node before its first reset (it hooks the runner's ``after_reset``)."""

    def __init__(self, runner, cfg):
        self.runner, self.cfg = runner, cfg
        self.extras = parse_extra_objects(cfg["extra_objects"])
        self.tracker = None
        self.scene = self.user = None
        self.intent = parse_intent(cfg["gaze_user_intent"])
        self.node = None
        if cfg["gaze_user"]:
            import zmq
            from fastorient.gaze.pupil_standin import PupilCaptureStandIn
            try:
                self.tracker = PupilCaptureStandIn(remote_port=cfg["gaze_user_port"])
            except zmq.ZMQError as err:
                # another Pupil Capture (a real one, or someone's stand-in) owns the port: use it
                rospy.logerr(f"sim_node: Pupil Remote port {cfg['gaze_user_port']} is taken ({err}): "
                             "the simulated gaze user is off; gaze_node reads whoever serves that port")
            else:
                rospy.loginfo(f"sim_node: Pupil Capture stand-in: Pupil Remote on {self.tracker.remote_address}, "
                              f"surface {cfg['gaze_user_surface']!r}")
        self._closing = False
        runner.after_reset = self._after_reset
        # The stand-in's sockets belong to the simulation thread: at shutdown it only stops
        # publishing (the process's exit closes them).
        rospy.on_shutdown(self.close)

    # --------------------------------------------------------------- simulation thread
    def _after_reset(self, spec) -> None:
        from fastorient.sim.gaze_scene import build_gaze_scene
        world = self.runner.world
        self.scene = build_gaze_scene(world, self.extras, markers=self.tracker is not None)
        names = ", ".join(f"{i}: {o.name}" for i, o in enumerate(self.scene.objects))
        rospy.loginfo(f"sim_node: objects on the table: {names}")
        if self.tracker is None:
            return
        from fastorient.sim.gaze_user import SimGazeUser
        self.user = SimGazeUser(self.scene, seed=self.cfg["gaze_user_seed"] + spec.seed)
        fit = self.user.calibrate()
        if fit is None:
            rospy.logwarn("sim_node: the gaze user's head camera sees too few surface markers: no surface gaze")
        else:
            rospy.loginfo(f"sim_node: surface fitted from markers {list(fit.markers)} "
                          f"(reprojection {fit.rms_px:.2f} px)")
        self._apply(self.intent)

    def _apply(self, intent) -> None:
        self.intent = intent
        user = self.user
        if user is None:
            return
        kind = intent[0]
        if kind == "object" and not 0 <= intent[1] < len(self.scene.objects):
            rospy.logerr(f"sim_node: gaze user intent object {intent[1]}: the table has objects "
                         f"0..{len(self.scene.objects) - 1}; looking away")
            kind, self.intent = "away", ("away",)
        if kind == "object":
            user.look_at_object(intent[1])
        elif kind == "table":
            user.look_at_table(intent[1], intent[2])
        elif kind == "away":
            user.look_away()
        elif kind == "nowhere":
            user.look_nowhere()
        elif kind == "double_blink":
            user.double_blink(self.runner.clock)
        self._say()

    def _on_step(self) -> None:
        if self.user is None or self._closing:
            return
        for t, batch in self.user.frames_until(self.runner.clock):
            self.tracker.publish_surface(self.cfg["gaze_user_surface"], batch, t)

    def _on_state(self) -> None:
        node, scene = self.node, self.scene
        if node is None or scene is None:
            return
        from fastorient.ros.sim_node import _transform
        stamp = node.sim_stamp()
        b = self.runner.world.bullet
        for i, obj in enumerate(scene.objects[1:], start=1):
            pos, quat = b.getBasePositionAndOrientation(obj.body)
            node.tf.sendTransform(_transform(stamp, self.cfg["world_frame"], f"extra_object_{i}", pos, quat))

    # --------------------------------------------------------------- ROS side
    def connect(self, node) -> None:
        """Chain the runner's hooks (set by sim_node) and subscribe the intent."""
        self.node = node
        runner = self.runner
        step, state = runner.on_step, runner.on_state

        def on_step():
            if step is not None:
                step()
            self._on_step()

        def on_state():
            if state is not None:
                state()
            self._on_state()

        runner.on_step, runner.on_state = on_step, on_state
        self.state_pub = rospy.Publisher("gaze_user/state", String, queue_size=1, latch=True)
        if self.tracker is not None:
            rospy.Subscriber("gaze_user/intent", String, self._on_intent, queue_size=10)
        self._say()

    def _say(self) -> None:
        pub = getattr(self, "state_pub", None)
        if pub is None:
            return
        fit = None if self.user is None else self.user.fit
        seen = "no surface" if fit is None else f"markers {list(fit.markers)}"
        pub.publish(String(data=f"{' '.join(map(str, self.intent))}; {seen}"))

    def _on_intent(self, msg) -> None:
        try:
            intent = parse_intent(msg.data)
            if intent[0] == "object" and self.scene is not None and not 0 <= intent[1] < len(self.scene.objects):
                raise ValueError(f"object {intent[1]}: the table has objects 0..{len(self.scene.objects) - 1}")
        except ValueError as err:
            rospy.logerr(f"sim_node: {err}")
            return
        rospy.loginfo(f"sim_node: the gaze user now: {msg.data}")
        self.runner.post(lambda: self._apply(intent), in_motion_ok=True)

    def close(self) -> None:
        """Stop publishing gaze (called at shutdown)."""
        self._closing = True


__all__ = ["SimGazeExtras", "parse_intent", "INTENTS"]
