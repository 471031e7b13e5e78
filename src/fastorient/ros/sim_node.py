"""sim_node: the simulated UR10, gripper and wrist camera behind a real robot's ROS interface.

It stands in for ur_robot_driver (velocity controller, joint states) and a gripper driver
(control_msgs/GripperCommandAction), so that the grasp moves through exactly what the real arm
offers. The simulation, its pacing and its drivers are ROS-free
(fastorient.sim.runner.SimRunner with fastorient.sim.driver.SimDriver); this node converts
messages and runs the runner's loop on its main thread.

Subscribes
    joint_group_vel_controller/command  std_msgs/Float64MultiArray: six joint velocities
                              (rad/s, order shoulder_pan, shoulder_lift, elbow, wrist_1, wrist_2,
                              wrist_3), followed until the next command. A bad one (not 6 finite
                              values, or above a joint's velocity limit) is refused and logged,
                              and the arm holds still. ur_robot_driver holds the last command;
                              this stand-in also holds still once a command is
                              ~command_timeout simulated seconds old (the arm bridge's watchdog
                              is the real guard). Zero = hold still.

Action server
    gripper_controller/gripper_cmd  control_msgs/GripperCommandAction: goal command.position =
                              the gap between the finger pads (m, 0 closed .. 0.14 open),
                              command.max_effort = force per finger (N; <= 0: the default 60 N).
                              Succeeds with reached_goal (at the gap) or stalled (stopped short
                              of it: closing on an object stops at its width, and the fingers
                              keep squeezing); aborted on a bad goal, a timeout or a scene reset;
                              preempted (cancel) stops the fingers where they are. Feedback at
                              ~state_rate. The goal runs on the simulation thread.

Publishes
    joint_states              sensor_msgs/JointState: the six arm joints and the two finger
                              joints (left/right_finger_joint, m), position, velocity, effort;
                              at ~state_rate
    wrist_camera/image_raw    sensor_msgs/Image, rgb8 640x480, frame ~camera_frame, at
                              ~camera_rate (rendered only while someone subscribes)
    wrist_camera/camera_info  sensor_msgs/CameraInfo, K from the sim's projection matrix
    tf                        world -> base_link (static: the simulated base pose) and
                              world -> target_object (the object's true pose, at ~state_rate;
                              for scoring and tests only; ``extra_object_<i>`` likewise for
                              ~extra_objects, see fastorient.ros.sim_gaze_user, which also
                              runs the simulated gaze user). The arm's own frames (base_link ->
                              ... -> wrist_camera_optical_frame) come from robot_state_publisher
                              with the URDF, as on the real arm.
    /clock                    rosgraph_msgs/Clock, when ~publish_clock (always in lock-step)

Services (the simulator's own, for the evaluation and the tests; none of them with
``~evaluation_services`` false)
    reset_scene       fastorient/ResetScene     object, background, approach, yaw, seed
    get_ground_truth  fastorient/GetGroundTruth the target's angle in the image, held, lift, ...
    motion            fastorient/SimMotion      only kind REACH: the evaluation's scripted
                                                approach, value = fraction of the approach line
                                                (0 = 35 cm, 1 = 20 cm); other kinds are refused
                                                (the grasp moves through the robot interface)
    stop              std_srvs/Trigger          end a REACH, hold the arm, cancel a running
                                                gripper goal
    hide_object       std_srvs/Trigger          take the target off the table (lost-target tests)
    step              fastorient/StepSim        lock-step only: advance N physics steps

Timing: physics at fastorient.sim.physics.PHYSICS_RATE. By default it runs in real time
(``~real_time_factor`` 1; 2 = twice as fast, 0 = as fast as it goes); rendering a frame takes
tens of ms, after which the physics catches up, so simulated and wall time agree on average.
Real time comes first: while the physics is more than one camera period behind the clock (a
slow render on a loaded machine), a due frame waits, so the camera rate drops instead of the
simulation slowing down. With ``~lockstep`` the physics advances only through the ``step``
service and /clock is published (set /use_sim_time for the other nodes). One thread owns the
simulation (PyBullet is not shared between threads): ROS callbacks hand it their work and wait
for the answer. With ``~render_thread`` (real time only; on by default) the wrist frames are
rendered on a second client in a process of their own (fastorient.sim.render_mirror): a slow
frame (180-240 ms with Debian 13's Mesa) then lowers the camera rate but holds up neither the
physics nor joint_states; the arm moves on while a frame renders, as a real one does, and the
visual servo steps only on frames taken after its last twist
(:func:`fastorient.control.servo_stage.shows_last_twist`).

Parameters: :data:`PARAMS` (every one is listed, with its default, in config/sim.yaml).
"""
import math
import time

import actionlib
import numpy as np
import rospy
import tf2_ros
from control_msgs.msg import GripperCommandAction, GripperCommandFeedback, GripperCommandResult
from geometry_msgs.msg import TransformStamped
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float64MultiArray, Header

from fastorient.ros.image_conversion import rgb_to_image
from fastorient.ros.node_params import (Param, at_least_one, non_negative, positive, read_params)
from fastorient.ros.pose_conversion import rot_to_quaternion
from fastorient.ros.sim_commands import pinhole_matrices
from fastorient.ros.sim_node_services import EVALUATION_SERVICES, EvaluationServices


def _yaw(value):
    if value != "":
        try:
            ok = math.isfinite(float(value))
        except ValueError:
            ok = False
        if not ok:
            raise ValueError('must be "" (drawn from the seed) or a finite angle in rad')


def _renderer(value):
    if value not in ("auto", "tiny", "egl"):
        raise ValueError("must be auto, tiny or egl")


def _extra_objects(value):
    from fastorient.sim.gaze_scene import parse_extra_objects
    parse_extra_objects(value)


def _intent(value):
    from fastorient.ros.sim_gaze_user import parse_intent
    parse_intent(value)


#: Private parameters, their defaults and checks (logged at start-up; config/sim.yaml lists them).
PARAMS = {
    "object": Param("banana", str, doc="the target object"),
    "background": Param("beige", str, doc="the table's background"),
    "approach": Param("top", str, doc="top | lateral | angulated | variable"),
    "yaw": Param("", str, _yaw, '[rad] the object\'s yaw; "" = drawn from the seed'),
    "seed": Param(0, int, non_negative, "places the object and the clutter"),
    "gui": Param(False, bool, doc="open PyBullet's window"),
    "renderer": Param("auto", str, _renderer, "auto | tiny | egl"),
    "render_thread": Param(True, bool, doc="render the wrist camera on a second client in a "
                                           "process of its own, so that a slow frame does not hold "
                                           "up the physics and joint_states (real time only)"),
    "camera_rate": Param(15.0, float, positive, "[Hz] wrist camera (simulated time)"),
    "state_rate": Param(50.0, float, positive, "[Hz] joint_states, tf and gripper feedback"),
    "real_time_factor": Param(1.0, float, non_negative, "simulated s per wall s; 0 = as fast as possible"),
    "lockstep": Param(False, bool, doc="simulated time advances only through the step service"),
    "publish_clock": Param(False, bool, doc="publish /clock (always on in lock-step)"),
    "command_timeout": Param(0.5, float, positive,
                             "[s, simulated] a velocity command older than this stops the arm"),
    "gripper_tolerance": Param(0.002, float, positive, "[m] a gripper goal is reached this close"),
    "gripper_stall_speed": Param(0.01, float, positive, "[m/s] the gap changing slower: not moving"),
    "gripper_stall_steps": Param(12, int, at_least_one, "physics steps not moving that make a stall"),
    "gripper_timeout": Param(3.0, float, positive, "[s, simulated] a gripper goal ends then"),
    "evaluation_services": Param(True, bool, doc="advertise reset_scene, get_ground_truth, motion, "
                                                 "stop, hide_object, step"),
    "camera_frame": Param("wrist_camera_optical_frame", str, doc="the image's frame_id"),
    "base_frame": Param("base_link", str, doc="the robot's base frame"),
    "world_frame": Param("world", str, doc="the world frame"),
    "object_frame": Param("target_object", str, doc="the target's true pose (scoring only)"),
    "service_timeout": Param(60.0, float, positive, "[s, wall] a call waits this long for the simulation"),
    # more objects and the simulated gaze user: fastorient.ros.sim_gaze_user
    "extra_objects": Param("", str, _extra_objects, 'more objects: "name x y [yaw]; ..." (world m, rad); '
                                                   "their true poses on tf extra_object_<i>"),
    "gaze_user": Param(False, bool, doc="the simulated gaze user: surface markers, head camera, "
                                        "a Pupil Capture stand-in"),
    "gaze_user_port": Param(50020, int, positive, "Pupil Remote port of the gaze user's stand-in"),
    "gaze_user_surface": Param("table", str, doc="the surface name the stand-in publishes"),
    "gaze_user_seed": Param(0, int, non_negative, "the user's noise, blinks, offset (plus the scene seed)"),
    "gaze_user_intent": Param("object 0", str, _intent, "what the user looks at first (gaze_user/intent)"),
}

def _transform(stamp, parent, child, trans, quat):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = map(float, trans)
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = map(float, quat)
    return t


def _gripper_fields(msg, state, done=True):
    msg.position, msg.effort = float(state.position), float(state.effort)
    msg.stalled = bool(state.stalled) and done
    msg.reached_goal = bool(state.reached_goal) and done
    return msg


class SimNode(EvaluationServices):
    """Reads the private parameters, builds the runner, and connects it to ROS.

    Raises:
        ValueError: a bad parameter or initial scene (the message says which).
    """

    def __init__(self):
        from fastorient.sim.runner import SimRunner

        cfg = read_params(PARAMS, rospy.get_param, "sim_node", rospy.loginfo)
        self.cfg = cfg
        self.lockstep = cfg["lockstep"]
        if self.lockstep and not cfg["evaluation_services"]:
            raise ValueError("~lockstep needs ~evaluation_services (the step service advances it)")
        self.publish_clock = cfg["publish_clock"] or self.lockstep
        self.runner = SimRunner(
            gui=cfg["gui"], renderer=cfg["renderer"], real_time_factor=cfg["real_time_factor"],
            lockstep=self.lockstep, camera_rate=cfg["camera_rate"], state_rate=cfg["state_rate"],
            call_timeout=cfg["service_timeout"], render_thread=cfg["render_thread"],
            should_stop=rospy.is_shutdown,
            log=lambda text: rospy.logwarn("sim_node: %s", text),
            driver_options={"command_timeout": cfg["command_timeout"],
                            "gripper_tolerance": cfg["gripper_tolerance"],
                            "stall_speed": cfg["gripper_stall_speed"],
                            "stall_steps": cfg["gripper_stall_steps"],
                            "gripper_timeout": cfg["gripper_timeout"]})
        self.runner.claim()  # this thread runs the simulation: callbacks queue their work for it
        self.world = self.runner.world
        self.gaze_extras = None
        if cfg["extra_objects"] or cfg["gaze_user"]:
            from fastorient.ros.sim_gaze_user import SimGazeExtras
            self.gaze_extras = SimGazeExtras(self.runner, cfg)   # hooks every scene reset
        yaw = None if cfg["yaw"] == "" else float(cfg["yaw"])
        self.runner.reset_scene(cfg["object"], cfg["background"], cfg["approach"], yaw, cfg["seed"])
        rospy.loginfo("sim_node: renderer %s, %s", self.world.renderer, self.runner.scene_text())

        self.image_pub = rospy.Publisher("wrist_camera/image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher("wrist_camera/camera_info", CameraInfo, queue_size=2)
        self.joint_pub = rospy.Publisher("joint_states", JointState, queue_size=10)
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10) if self.publish_clock else None
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self._publish_static()
        self.runner.on_step = self._publish_clock if self.clock_pub is not None else None
        self.runner.on_state = self._publish_state
        self.runner.on_camera = self._publish_camera
        self.runner.camera_wanted = lambda: (self.image_pub.get_num_connections() > 0
                                             or self.info_pub.get_num_connections() > 0)
        if self.gaze_extras is not None:
            self.gaze_extras.connect(self)

        rospy.Subscriber("joint_group_vel_controller/command", Float64MultiArray, self._on_velocity,
                         queue_size=1, tcp_nodelay=True)
        self.gripper_server = actionlib.SimpleActionServer(
            "gripper_controller/gripper_cmd", GripperCommandAction, execute_cb=self._gripper_execute,
            auto_start=False)
        self.gripper_server.start()
        if cfg["evaluation_services"]:
            self.advertise_services()

    # ------------------------------------------------------------ publishing
    def sim_stamp(self):
        """The stamp of the current physics state."""
        if self.publish_clock:
            return rospy.Time.from_sec(self.runner.clock)
        return rospy.Time.now()

    def _publish_clock(self):
        self.clock_pub.publish(Clock(clock=rospy.Time.from_sec(self.runner.clock)))

    def _publish_camera(self):
        header = Header(stamp=self.sim_stamp(), frame_id=self.cfg["camera_frame"])
        return self.runner.render_frame(lambda rgb: self._send_frame(rgb, header))

    def _send_frame(self, rgb, header):
        """Publish one frame, stamped with the physics state it shows (any thread)."""
        msg = rgb_to_image(rgb, header=header)
        k, w, h = self.world.camera_intrinsics()
        info = CameraInfo(header=header, width=int(w), height=int(h), distortion_model="plumb_bob")
        info.K, info.D, info.R, info.P = pinhole_matrices(k)
        self.image_pub.publish(msg)
        self.info_pub.publish(info)

    def _publish_state(self):
        stamp = self.sim_stamp()
        states = self.runner.driver.joint_states()
        js = JointState(header=Header(stamp=stamp))
        js.name = list(states)
        js.position = [float(s[0]) for s in states.values()]
        js.velocity = [float(s[1]) for s in states.values()]
        js.effort = [float(s[2]) for s in states.values()]
        self.joint_pub.publish(js)
        pos, quat = self.world.object_pose()
        self.tf.sendTransform(_transform(stamp, self.cfg["world_frame"], self.cfg["object_frame"], pos, quat))

    def _publish_static(self):
        from fastorient.sim.scene import ROBOT_BASE, ROBOT_YAW
        c, s = math.cos(ROBOT_YAW), math.sin(ROBOT_YAW)
        rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        self.static_tf.sendTransform(_transform(rospy.Time.now(), self.cfg["world_frame"],
                                                self.cfg["base_frame"], ROBOT_BASE,
                                                rot_to_quaternion(rot)))

    # ------------------------------------------------------------ main loop
    def run(self):
        """The simulation thread (this one) until shutdown."""
        rospy.on_shutdown(self.runner.shutdown)
        self.runner.run()

    # ------------------------------------------------------- robot interface
    def _on_velocity(self, msg):
        try:
            self.runner.command_velocity(list(msg.data))
        except ValueError as err:
            rospy.logerr_throttle(1.0, f"sim_node: joint_group_vel_controller/command refused: {err}; "
                                       "holding still")
        except RuntimeError:
            pass  # shutting down

    def _gripper_execute(self, goal):
        server = self.gripper_server
        position, effort = goal.command.position, goal.command.max_effort
        try:
            gid = self.runner.gripper_goal(position, effort)
        except (ValueError, TimeoutError, RuntimeError) as err:
            rospy.logerr("sim_node: gripper goal refused: %s", err)
            server.set_aborted(self._gripper_result(), text=f"refused: {err}")
            return
        period = 1.0 / self.cfg["state_rate"]
        while True:
            try:
                if server.is_preempt_requested() or rospy.is_shutdown():
                    self.runner.gripper_cancel(gid)
                    server.set_preempted(self._gripper_result(), text="canceled: the fingers stopped")
                    return
                state = self.runner.gripper_state()
            except (TimeoutError, RuntimeError) as err:
                server.set_aborted(GripperCommandResult(), text=str(err))
                return
            if state.goal_id != gid:
                server.set_aborted(_gripper_fields(GripperCommandResult(), state, done=False),
                                   text="ended by a scene reset")
                return
            if not state.active:
                result = _gripper_fields(GripperCommandResult(), state)
                text = f"{state.outcome}: gap {state.position:.4f} m, effort {state.effort:.1f} N"
                if state.outcome in ("reached", "stalled"):
                    server.set_succeeded(result, text=text)
                else:
                    server.set_aborted(result, text=text)
                return
            server.publish_feedback(_gripper_fields(GripperCommandFeedback(), state, done=False))
            time.sleep(period)  # wall time: in lock-step the goal waits for granted steps

    def _gripper_result(self):
        try:
            return _gripper_fields(GripperCommandResult(), self.runner.gripper_state())
        except (TimeoutError, RuntimeError):
            return GripperCommandResult()


def main():
    """Entry point of scripts/sim_node."""
    rospy.init_node("sim_node")
    try:
        node = SimNode()
    except (ValueError, RuntimeError) as err:
        rospy.logfatal("sim_node: %s", err)
        raise SystemExit(1)
    node.run()


__all__ = ["SimNode", "PARAMS", "EVALUATION_SERVICES", "main"]
