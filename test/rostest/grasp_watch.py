"""What the grasp fault checkers watch (imported by check_grasp_faults and check_sim_killed).

:class:`GraspWatch` records every camera_twist (arrival time, stamp, values) and every arm joint
position in joint_states against the URDF's limits, and runs one grasp goal with actions at
given stages (:meth:`GraspWatch.run_goal`). Its assertions are the issue 13 set: a result with
its reason, a zero twist after the event and no motion after that zero, no joint beyond its
limits, the arm still afterwards.

Times are the nodes' wall clock (rospy.get_time(), bringup_sim runs on wall time), and twists
are ordered by their header stamps, set by the node that published them: camera_twist and the
action's result come on different connections, whose arrival order says nothing.
"""
import os
import signal
import threading
import time
import xmlrpc.client

import actionlib
import rosgraph
import rosnode
import rospy
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import JointState

from fastorient.control.arm_kinematics import ArmChain
from fastorient.eval.trial import REACH_FRACTION
from fastorient.msg import GraspAction, GraspActionResult, GraspGoal
from fastorient.srv import ResetScene, SimMotion

ZERO = (0.0,) * 6


class GraspWatch:
    def __init__(self):
        self.lock = threading.Lock()
        self.twists = []          # (arrival, header stamp [s], (6 floats))
        self.results = {}         # goal id -> header stamp [s] of its result
        self.violations = []      # (joint, position)
        self.joints = None
        self.joints_at = 0.0
        chain = ArmChain.from_urdf(rospy.get_param("/robot_description"))
        self.names, self.lower, self.upper = chain.joint_names, chain.lower, chain.upper
        self._subs = [rospy.Subscriber("camera_twist", TwistStamped, self._on_twist, queue_size=100),
                      rospy.Subscriber("joint_states", JointState, self._on_joints, queue_size=20),
                      rospy.Subscriber("grasp/result", GraspActionResult, self._on_result, queue_size=10)]

    def _on_result(self, msg):
        with self.lock:
            self.results[msg.status.goal_id.id] = msg.header.stamp.to_sec()

    def _on_twist(self, msg):
        t = msg.twist
        with self.lock:
            self.twists.append((rospy.get_time(), msg.header.stamp.to_sec(),
                                (t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z)))

    def _on_joints(self, msg):
        pos = dict(zip(msg.name, msg.position))
        if not all(n in pos for n in self.names):
            return
        with self.lock:
            self.joints = [pos[n] for n in self.names]
            self.joints_at = time.monotonic()
            for name, lo, hi in zip(self.names, self.lower, self.upper):
                if not lo <= pos[name] <= hi:
                    self.violations.append((name, pos[name]))

    # ------------------------------------------------------------------ the scene and the goal
    def reset(self, scene):
        """reset_scene, then the evaluation's scripted approach (as check_grasp does)."""
        for name in ("reset_scene", "motion"):
            rospy.wait_for_service(name, timeout=40.0)
        resp = rospy.ServiceProxy("reset_scene", ResetScene)(
            object=scene["object"], background=scene["background"], approach=scene["approach"],
            yaw=float(scene["yaw"]), seed=int(scene["seed"]))
        assert resp.success, resp.message
        resp = rospy.ServiceProxy("motion", SimMotion)(kind="REACH", value=REACH_FRACTION.get(scene["approach"], 1.0))
        assert resp.success, resp.message

    def client(self, timeout=40.0):
        """The grasp action client, once the server is up and every topic watched here is connected
        to all its publishers (a twist sent before a subscriber connects is never seen)."""
        client = actionlib.SimpleActionClient("grasp", GraspAction)
        assert client.wait_for_server(rospy.Duration(timeout)), "no grasp action server"
        deadline = time.monotonic() + timeout
        while True:
            missing = [s.resolved_name for s in self._subs if s.get_num_connections() < len(publishers(s.resolved_name))]
            if not missing:
                return client
            assert time.monotonic() < deadline, f"not connected to every publisher of {missing}"
            time.sleep(0.05)

    def run_goal(self, client, actions=None, goal_timeout=0.0, wait=60.0):
        """Send one goal; ``actions`` = {stage: (delay [s], f(client))} run once when feedback first
        reports the stage. Returns a dict: state, result, stages, sent, ended, events ({stage: time
        the action ran}), goal_id."""
        actions = dict(actions or {})
        out = {"stages": [], "events": {}}

        def fire(stage, fn):
            out["events"][stage] = rospy.get_time()
            fn(client)

        def on_feedback(fb):
            if out["stages"] and out["stages"][-1] == fb.stage:
                return
            out["stages"].append(fb.stage)
            if fb.stage in actions:
                delay, fn = actions.pop(fb.stage)
                threading.Timer(delay, fire, (fb.stage, fn)).start()

        out["sent"] = rospy.get_time()
        client.send_goal(GraspGoal(timeout=goal_timeout), feedback_cb=on_feedback)
        out["goal_id"] = client.gh.comm_state_machine.action_goal.goal_id.id
        out["done"] = client.wait_for_result(rospy.Duration(wait))
        out["ended"] = rospy.get_time()
        out["state"], out["result"] = client.get_state(), client.get_result()
        return out

    def run_to(self, client, stage, actions, scene, attempts=2, wait=60.0):
        """:meth:`run_goal` until the action at ``stage`` has run: a goal that ended before it (the
        grasp failed on its own: a missed object, or a loaded machine where arm_bridge_node's
        joint_states watchdog dropped a wrist target) is tried again from a reset scene, up to
        ``attempts`` times. What the callers check is what happens after the action."""
        for attempt in range(attempts):
            run = self.run_goal(client, actions, wait=wait)
            if stage in run["events"] or not run["done"] or attempt == attempts - 1:
                return run
            rospy.logwarn("grasp_watch: the goal ended before %s (%s); once more", stage, self.describe(run))
            self.reset(scene)
        return run

    # ------------------------------------------------------------------ assertions
    def describe(self, run):
        r = run["result"]
        text = f"state {run['state']} stages {run['stages']}"
        if r is not None:
            text += f" result: success={r.success} stage={r.stage} message={r.message!r}"
        return text + f" ({run['ended'] - run['sent']:.1f} s)"

    def check_stop(self, test, since, run, strict=True, settle=0.0, still_after=0.5, still_tolerance=2e-3):
        """Twists stamped after ``since``: a zero one was sent before the result and the last one
        sent before it is zero; nothing but zeros after the result; with ``strict`` (a cancel: the
        node stops the moment it hears of it) nothing but zeros after the first zero. No joint
        left its limits; the arm stays still after the result (from ``settle`` s after it)."""
        where = self.describe(run)
        deadline = time.monotonic() + 2.0
        while run.get("goal_id") not in self.results and time.monotonic() < deadline:
            time.sleep(0.02)
        test.assertIn(run.get("goal_id"), self.results, f"no result message seen: {where}")
        ended = self.results[run["goal_id"]]
        # twists published before the result may still be on their way (camera_twist and the
        # result are two connections; on a loaded machine the twist can come seconds later):
        # wait for one stamped in [since, ended], then 0.2 s for any after it (one connection
        # delivers in order)
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            with self.lock:
                if any(since <= stamp <= ended for _, stamp, _ in self.twists):
                    break
            time.sleep(0.02)
        time.sleep(0.2)
        with self.lock:
            after = sorted((stamp, tw) for _, stamp, tw in self.twists if stamp >= since)
        before = [tw for stamp, tw in after if stamp <= ended]
        test.assertTrue(before and before[-1] == ZERO,
                        f"the last camera_twist sent before the result is not zero: {before[-3:]}; {where}")
        if strict:
            first = [i for i, (_, tw) in enumerate(after) if tw == ZERO][0]
            late = [tw for _, tw in after[first:] if tw != ZERO]
            test.assertEqual(late, [], f"motion after the stop: {late[:3]}; {where}")
        test.assertEqual(self.violations, [], f"joints beyond their limits: {self.violations[:3]}")
        time.sleep(max(0.0, ended + settle - rospy.get_time()))
        if self.joints is not None and time.monotonic() - self.joints_at < 0.5:
            q0 = list(self.joints)
            time.sleep(still_after)
            moved = max(abs(a - b) for a, b in zip(q0, self.joints))
            test.assertLess(moved, still_tolerance, f"the arm moved {moved:.4f} rad after the result; {where}")
        with self.lock:
            late = [tw for _, stamp, tw in self.twists if stamp > ended and tw != ZERO]
        test.assertEqual(late, [], f"motion after the result: {late[:3]}; {where}")

    def nonzero_after(self, since):
        """Nonzero twists stamped after ``since``."""
        with self.lock:
            return [tw for _, stamp, tw in self.twists if stamp >= since and tw != ZERO]


def publishers(topic):
    """The nodes the master lists as publishing ``topic`` (a resolved name)."""
    pubs, _, _ = rosgraph.Master(rospy.get_name()).getSystemState()
    return next((nodes for name, nodes in pubs if name == topic), [])


def wait_respawned(name, old_pid, timeout=30.0):
    """Wait until node ``name`` runs again with another pid than ``old_pid``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if node_pid(name) != old_pid:
                return True
        except Exception:  # not registered (yet), or the old one's API is gone
            pass
        time.sleep(0.2)
    return False


def node_pid(name):
    """The pid of a running node (its XML-RPC getPid)."""
    uri = rosnode.get_api_uri(rosgraph.Master(rospy.get_name()), name, skip_cache=True)
    return int(xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())[2])


def kill_node(name, sig=signal.SIGKILL):
    pid = node_pid(name)
    os.kill(pid, sig)
    return pid
