"""One gaze-teleoperated grasp in lock-step: the simulated user looks at one of 2-3 objects (no ROS).

The whole gaze path of the ROS graph, on one thread in simulated time:

    SimGazeUser (head camera, markers, user model) --Pupil's network API (PupilCaptureStandIn ->
    PupilClient, real sockets) or direct--> GazeStream (confidence, staleness, surface -> table)
    -> FixationDetector (I-DT) -> GazeReach (+ FastOrient on the wrist camera) -> camera twists
    through LockstepRobot (arm bridge core, driver) -> on confirm, GraspSupervisor through the
    same LockstepRobot.

Nothing on the grasp path reads the simulator's truth: the user does (it is the user's intent)
and the scoring does (which object rose). With the ``zmq`` transport each scene frame is
published and then read back before the simulation goes on, so the trial stays deterministic.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Optional

import numpy as np

from fastorient import FastOrient
from fastorient.control.supervisor import Command, CommandKind, GraspSupervisor, Stage
from fastorient.eval.lockstep import LockstepRobot
from fastorient.eval.trial import default_config
from fastorient.gaze.blink import BlinkDetector
from fastorient.gaze.fixation import FixationConfig, FixationDetector
from fastorient.gaze.reach import GazeReach, ReachConfig
from fastorient.gaze.stream import GazeStream
from fastorient.gaze.surface import SurfaceMap
from fastorient.gaze.user_model import UserModelConfig
from fastorient.sim.gaze_scene import ExtraObject, build_gaze_scene
from fastorient.sim.gaze_user import SimGazeUser

#: Objects the trials draw from (daily-living objects the grasp takes from above).
GAZE_OBJECTS = ("banana", "red_bottle", "phone", "box", "remote", "toothbrush", "red_tool", "sponge",
                "marker", "pen")
#: Where extra objects go (world x, y ranges, m) and how far apart objects stay (m).
PLACE_X, PLACE_Y, MIN_GAP = (0.58, 0.98), (-0.20, 0.20), 0.20
LIFT_SUCCESS = 0.08
SURFACE_NAME = "table"


@dataclass
class GazeTrialResult:
    """One trial.

    Attributes:
        seed, background: the scene.
        objects: object names (index 0 = the world's target, placed by the scene's seed).
        target: the index the user looked at.
        success: the target rose ``LIFT_SUCCESS`` and the grasp ended SUCCEEDED.
        wrong_object: another object rose ``LIFT_SUCCESS``.
        lifted: index of the object that rose first, or None.
        first_fixation_s: [s, simulated] the first fixation's start after the user began to look.
        lift_s: [s] when the target had risen ``LIFT_SUCCESS``, None if never.
        fixation_to_lift_s: lift_s - first_fixation_s.
        grasps, cancels: grasp goals started and cancelled.
        reason: the last grasp's end, or why the trial stopped.
        attempts: every grasp's end.
        markers: the surface markers the head camera saw.
        samples: gaze samples received; accepted: those used.
        wall_s: wall-clock seconds.
    """

    seed: int
    background: str
    objects: list
    target: int
    success: bool = False
    wrong_object: bool = False
    lifted: Optional[int] = None
    first_fixation_s: Optional[float] = None
    lift_s: Optional[float] = None
    fixation_to_lift_s: Optional[float] = None
    grasps: int = 0
    cancels: int = 0
    reason: str = ""
    attempts: list = field(default_factory=list)
    markers: list = field(default_factory=list)
    samples: int = 0
    accepted: int = 0
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return asdict(self)


def draw_scene(seed: int, n_objects: int):
    """(object names, extra objects, target index) for a seed: 2-3 distinct objects, the extras
    at least MIN_GAP from each other and from where the scene puts its own object."""
    rng = np.random.default_rng(10_000 + seed)
    names = [str(n) for n in rng.choice(GAZE_OBJECTS, size=n_objects, replace=False)]
    placed = [np.array([0.78, 0.0])]
    extras = []
    for name in names[1:]:
        for _ in range(500):
            xy = np.array([rng.uniform(*PLACE_X), rng.uniform(*PLACE_Y)])
            if all(np.linalg.norm(xy - q) >= MIN_GAP for q in placed):
                break
        else:
            raise RuntimeError(f"seed {seed}: no room for {name}")
        placed.append(xy)
        extras.append(ExtraObject(name, float(xy[0]), float(xy[1]), float(rng.uniform(-math.pi / 2, math.pi / 2))))
    return names, extras, int(rng.integers(n_objects))


class _Transport:
    """Scene frames to the gaze path: over Pupil's network API (real sockets) or directly."""

    def __init__(self, kind: str):
        self.kind = kind
        if kind == "zmq":
            from fastorient.gaze.pupil import PupilClient
            from fastorient.gaze.pupil_standin import PupilCaptureStandIn
            self.tracker = PupilCaptureStandIn(remote_port=0)
            self.client = PupilClient(self.tracker.remote_address, SURFACE_NAME, reconnect_after=30.0)
            self._join()
        elif kind != "direct":
            raise ValueError(f"transport must be zmq or direct, got {kind!r}")

    def _join(self) -> None:
        from fastorient.gaze.sample import GazeSample
        deadline = time.monotonic() + 10.0
        self.client.read(timeout=0.01)
        while time.monotonic() < deadline:
            self.tracker.publish_surface(SURFACE_NAME, [GazeSample(0.5, 0.5, 0.0, True, -1e9)])
            if self.client.read(timeout=0.05):
                self.client.read(timeout=0.05)
                return
        raise RuntimeError("the Pupil client never received the stand-in's messages")

    def send(self, frame_t: float, batch) -> list:
        if self.kind == "direct":
            return list(batch)
        self.tracker.publish_surface(SURFACE_NAME, batch, frame_t)
        last = batch[-1].timestamp
        got, deadline = [], time.monotonic() + 5.0
        while time.monotonic() < deadline:
            got += self.client.read(timeout=0.05)
            if got and got[-1].timestamp == last:
                return got
        raise RuntimeError("a surface message was lost on loopback")

    def close(self) -> None:
        if self.kind == "zmq":
            self.client.close()
            self.tracker.close()


def run_gaze_trial(world, seed: int, n_objects: int = 2, background: str = "beige", transport: str = "zmq",
                   reach_config: ReachConfig = ReachConfig(), fixation_config: FixationConfig = FixationConfig(),
                   user_config: UserModelConfig = UserModelConfig(), timeout: float = 60.0,
                   frame_period: float = 0.1, scene: Optional[tuple] = None,
                   yaw: Optional[float] = None, table_spot: Optional[tuple] = None,
                   approach: str = "top") -> GazeTrialResult:
    """One trial on ``world`` (a SimWorld, reset here). See the module's docstring.

    ``scene`` = (names, extras, target) instead of :func:`draw_scene`'s (names[0] is the world's
    own object, placed by ``seed`` with ``yaw``). ``table_spot`` = world (x, y): the user dwells
    there (bare table) instead of looking at the target; nothing may be grasped. ``approach``:
    where the camera starts (the scene's approach line, 35 cm from its own object).
    """
    wall0 = time.perf_counter()
    names, extras, target = scene if scene is not None else draw_scene(seed, n_objects)
    world.reset(names[0], background, approach, yaw=yaw, seed=seed)
    gaze_scene = build_gaze_scene(world, extras)
    user = SimGazeUser(gaze_scene, user_config, seed=seed)
    fit = user.calibrate()
    res = GazeTrialResult(seed, background, list(names), target, markers=[] if fit is None else list(fit.markers))
    if fit is None:
        res.reason = "the head camera saw too few markers"
        return res
    link = _Transport(transport)
    try:
        _loop(world, gaze_scene, user, link, res, reach_config, fixation_config, timeout, frame_period,
              table_spot)
    finally:
        link.close()
    res.wall_s = round(time.perf_counter() - wall0, 3)
    return res


def _loop(world, scene, user, link, res, reach_config, fixation_config, timeout, frame_period, table_spot):
    stream = GazeStream(SurfaceMap(scene.layout.surface_corners()), blinks=BlinkDetector())
    fixations = FixationDetector(fixation_config)
    reach = GazeReach(reach_config)
    robot = LockstepRobot(world)
    detector = FastOrient()
    k, _, h = world.camera_intrinsics()
    sup: Optional[GraspSupervisor] = None
    t0 = world.sim_time
    if table_spot is None:
        user.look_at_object(res.target)
    else:
        user.look_at_table(*table_spot)
    next_frame, last_sample = -math.inf, -math.inf
    while world.sim_time - t0 < timeout:
        t = world.sim_time
        for frame_t, batch in user.frames_until(t):
            samples = link.send(frame_t, batch)
            res.samples += len(samples)
            out = stream.process(samples, arrival=t)
            for blink in out.blinks:
                reach.blink(blink.start)
            for gp in out.points:
                if not gp.accepted:
                    continue
                ts = t - gp.age
                if ts < last_sample:
                    continue
                last_sample = ts
                res.accepted += 1
                reach.gaze(ts)
                for fix in fixations.add(ts, gp.point):
                    if res.first_fixation_s is None:
                        res.first_fixation_s = round(fix.start - t0, 3)
                    reach.fixation(fix)
        if sup is None and t >= next_frame:
            next_frame = t + frame_period
            pos, rot = robot.camera_pose()
            det = detector.detect(world.camera_rgb())
            if det.found:
                u, v = det.centroid
                offset = ((u - k[0, 2]) / (h / 2.0), (v - k[1, 2]) / (h / 2.0))
                ray = rot @ np.array([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], 1.0])
                reach.detection(t, True, offset, pos, ray)
            else:
                reach.detection(t, False)
        pos, rot = robot.camera_pose()
        cmd = reach.update(t, pos, rot)
        if cmd.start_grasp:
            res.grasps += 1
            sup = GraspSupervisor(default_config(world), detector)
            sup.start(t)
        if cmd.cancel_grasp and sup is not None:
            res.cancels += 1
            sup.cancel("the user looked elsewhere")
        if sup is not None:
            obs = robot.observe(sup.stage, sup.wants_frame)
            robot.execute(sup.update(obs))
            reach.grasp_feedback(sup.stage.value)
            if sup.done:
                res.reason = f"{sup.stage.value}: {sup.result.reason or 'lifted and held'}"
                res.attempts.append(res.reason)
                reach.grasp_done(world.sim_time, bool(sup.result.success))
                if sup.stage == Stage.SUCCEEDED and _score(scene, res, world.sim_time - t0):
                    return
                sup = None
        else:
            twist = np.zeros(6) if cmd.twist is None else np.asarray(cmd.twist, float)
            robot.execute(Command(CommandKind.TWIST, Stage.IDLE, twist=twist))
        if _score(scene, res, world.sim_time - t0) and res.wrong_object:
            return
    if not res.reason:
        res.reason = f"timeout ({timeout:g} s): {reach.state}, {reach.reason}"


def _score(scene, res, t_rel) -> bool:
    """Truth, for scoring only: which object rose LIFT_SUCCESS (True once one has)."""
    if res.lifted is None:
        for i, obj in enumerate(scene.objects):
            if scene.lift(obj) >= LIFT_SUCCESS:
                res.lifted = i
                break
    if res.lifted is None:
        return False
    if res.lifted == res.target:
        if res.lift_s is None:
            res.lift_s = round(t_rel, 3)
            if res.first_fixation_s is not None:
                res.fixation_to_lift_s = round(res.lift_s - res.first_fixation_s, 3)
        res.success = res.reason.startswith("SUCCEEDED")
    else:
        res.wrong_object = True
    return True


__all__ = ["GazeTrialResult", "run_gaze_trial", "draw_scene", "GAZE_OBJECTS", "LIFT_SUCCESS"]
