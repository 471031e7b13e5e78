"""SimWorld: the ROS-free PyBullet simulation of the paper's V-REP set-up.

A :class:`SimWorld` owns one PyBullet client (DIRECT by default, GUI on request): the
``pybullet_utils.bullet_client.BulletClient`` ``world.bullet`` (``world.client`` is its integer
id, for code that calls pybullet itself). Every PyBullet call of the simulator goes through that
object (the robot, the camera, the backgrounds and the objects are handed it; only the robot's
private IK twin has a client of its own), and nothing uses PyBullet's global client. It holds a
UR10 with a two-finger gripper and a wrist camera between the fingers, a table with one of the
paper's backgrounds, and one object of daily living. Physics runs at
:data:`fastorient.sim.physics.PHYSICS_RATE` (240 Hz; ``TIME_STEP`` s a step) and only when asked:
every method that moves something steps the simulation itself until the motion is done
(lock-step), unless called with ``wait=False``, in
which case it only sets the motor targets and the caller steps.

API (the sim node's runner and driver, the evaluation and the tests are written against it; the
grasp moves the arm only through :mod:`fastorient.sim.driver`, the scripted moves are in
:mod:`fastorient.sim.scripted_motion`)::

    world = SimWorld(gui=False, renderer="auto")       # "auto" | "tiny" | "egl"
    spec = world.reset("banana", "beige", "top", yaw=None, seed=0)   # -> SceneSpec
    world.step(n=1)                                    # n physics steps of TIME_STEP = 1/240 s
    rgb = world.camera_rgb()                           # 480x640x3 uint8, wrist camera
    K, w, h = world.camera_intrinsics()                # from the projection matrix
    pose = world.camera_pose()                         # Pose(position, rotation, quaternion)
    gt = world.ground_truth()                          # GroundTruth (angle in image, held, lift)
    pos, quat = world.object_pose()                    # target's world position (3,), (x,y,z,w)
    world.hide_object()                                # target far below the floor, mass 0
    world.move_to_approach_start()                     # teleport to 0.35 m from the object
    world.move_along_approach(fraction)                # straight line, 0 = 0.35 m, 1 = 0.20 m
    world.set_wrist_angle(rad); world.wrist_angle()    # wrist_3, within its limits
    world.open_gripper(); world.close_gripper()        # -> close returns True if it holds something
    world.lift(dz=0.10)                                # straight up, keeps squeezing
    world.joint_states()                               # name -> (position, velocity, effort)
    world.outside_rgb()                                # a view of the whole scene
    world.close()                                      # also a context manager

``hide_object()`` takes the target out of the scene until the next ``reset()`` (which spawns it
again): it is moved far below the floor (out of every view, touching nothing) and made static
(mass 0) so that it stays there; its id stays valid, so ``object_pose()``, ``object_mask()``
(empty) and ``ground_truth()`` (``visible`` False) still answer.

Renderers: with ``"auto"`` the eglRenderer plugin is loaded and probed (a body drawn, found in the
segmentation buffer); if that fails TinyRenderer is used. See ``bench/bench_sim.py`` for the
figures on this machine.
"""
from __future__ import annotations

import importlib.util
import logging
import math
from dataclasses import dataclass

import numpy as np
from fastorient.sim.bullet import BulletClient, pybullet as p

from fastorient.sim.approaches import Approach, make_approach
from fastorient.sim.backgrounds import (BACKGROUND_NAMES, build_background, table_top,
                                         table_top_position)
from fastorient.sim.camera import WristCamera
from fastorient.sim.ground_truth import GroundTruth, mask_angle, segment_angle
from fastorient.sim.names import require_name
from fastorient.sim.native_output import native_stdout_to_stderr
from fastorient.sim.objects import ObjectSpec, get_object, long_axis_endpoints, spawn_object
from fastorient.sim.physics import TIME_STEP
from fastorient.sim.render_mirror import SceneLoggingClient, scene_state
from fastorient.sim.robot import UR10, rot_to_quat
from fastorient.sim.scripted_motion import ScriptedMotion
from fastorient.sim.scene import ROBOT_BASE, ROBOT_YAW, TABLE, SceneSpec, place
from fastorient.vision.axial import wrap_axial

LOG = logging.getLogger(__name__)
RENDERERS = ("auto", "tiny", "egl")
#: Largest change of any body coordinate or joint (m, rad) for which a render is reused (10 um or
#: 1e-5 rad: a fortieth of a pixel at 25 cm). The evaluation's world reuses more
#: (:attr:`fastorient.sim.hand_scene.HandWorld.render_tolerance`).
RENDER_TOLERANCE = 1e-5
#: Where hide_object() puts the target: below the floor, far from the robot and the table.
HIDDEN_POSITION = (5.0, 5.0, -20.0)



@dataclass(frozen=True)
class Pose:
    """A world pose: position (3,), rotation (3x3) and quaternion (x, y, z, w)."""

    position: np.ndarray
    rotation: np.ndarray
    quaternion: tuple[float, float, float, float]


class SimWorld(ScriptedMotion):
    """The simulated UR10 + gripper + wrist camera + table + object.

    Args:
        gui: open PyBullet's GUI instead of DIRECT.
        renderer: "auto" (EGL plugin if it works, else TinyRenderer), "tiny" or "egl".
        width: wrist image width (px).
        height: wrist image height (px).
        diagonal_fov_deg: wrist camera diagonal field of view (deg).
    """

    #: See :data:`RENDER_TOLERANCE`.
    render_tolerance: float = RENDER_TOLERANCE

    def __init__(self, gui: bool = False, renderer: str = "auto", width: int = 640,
                 height: int = 480, diagonal_fov_deg: float = 75.0):
        require_name("renderer", renderer, RENDERERS)
        # BulletClient connects with options "", which PyBullet's C code echoes ("argv[0]=") on fd 1.
        with native_stdout_to_stderr():
            # It logs the calls that build the scene for a RenderMirror (fastorient.sim.render_mirror).
            self.bullet: BulletClient | None = SceneLoggingClient(
                connection_mode=p.GUI if gui else p.DIRECT)
        #: The client's integer id (for code that calls pybullet itself); None once closed.
        self.client: int | None = self.bullet._client
        if self.client < 0:
            raise RuntimeError("could not connect to PyBullet")
        self._plugin = -1
        self.renderer = self._choose_renderer(renderer, gui)
        flag = p.ER_BULLET_HARDWARE_OPENGL if self.renderer == "egl" else p.ER_TINY_RENDERER
        self.camera = WristCamera(self.bullet, width, height, diagonal_fov_deg, renderer=flag)
        self.robot: UR10 | None = None
        self.scene: SceneSpec | None = None
        self.object_spec: ObjectSpec | None = None
        self.object_id = -1
        self._object_hidden = False
        self.approach: Approach | None = None
        self.steps = 0
        self._rest_z = 0.0
        self._frame_cache = None  # (steps, rgb, seg, state signature)
        self.renders = 0          # wrist-camera renders actually made (a reused one is not)
        # Every background's table top is made now and kept for the world's life: with the EGL
        # plugin a texture loaded after any body was removed is not drawn, and textures of
        # removed bodies are dropped (see backgrounds.table_top).
        self._tables = {name: table_top(self.bullet, name, TABLE) for name in BACKGROUND_NAMES}

    # ------------------------------------------------------------ lifecycle
    def _choose_renderer(self, renderer: str, gui: bool) -> str:
        if renderer == "tiny" or (gui and renderer == "auto"):
            return "tiny"
        # importlib, not pkgutil.get_loader (deprecated in Python 3.12, gone in 3.14)
        spec = importlib.util.find_spec("eglRenderer")
        if spec is not None and spec.origin:
            with native_stdout_to_stderr():
                self._plugin = self.bullet.loadPlugin(spec.origin, "_eglRendererPlugin")
        if self._plugin >= 0 and self._quiet_probe_egl():
            return "egl"
        if self._plugin >= 0:
            self.bullet.unloadPlugin(self._plugin)
            self._plugin = -1
        if renderer == "egl":
            raise RuntimeError("PyBullet's eglRenderer plugin could not be loaded or drew nothing")
        LOG.info("eglRenderer unavailable, using TinyRenderer")
        return "tiny"

    def _quiet_probe_egl(self) -> bool:
        # The plugin's first draw prints the GL vendor to fd 1.
        with native_stdout_to_stderr():
            return self._probe_egl()

    def _probe_egl(self) -> bool:
        # The plugin must draw a body and report it in the segmentation buffer.
        vis = self.bullet.createVisualShape(p.GEOM_SPHERE, radius=0.2, rgbaColor=[1, 0, 0, 1])
        body = self.bullet.createMultiBody(0, -1, vis, [0, 0, 0])
        view = self.bullet.computeViewMatrix([0, 0, 1], [0, 0, 0], [0, 1, 0])
        proj = self.bullet.computeProjectionMatrixFOV(60, 4 / 3, 0.01, 5)
        _, _, rgba, _, seg = self.bullet.getCameraImage(64, 48, view, proj,
                                                        renderer=p.ER_BULLET_HARDWARE_OPENGL)
        rgba = np.asarray(rgba, np.uint8).reshape(48, 64, 4)
        seg = np.asarray(seg).reshape(48, 64)
        # Start from a clean server (no textures were loaded yet, so this is safe with EGL).
        self.bullet.resetSimulation()
        return bool(seg[24, 32] == body and rgba[24, 32, 0] > 100 and rgba[24, 32, 2] < 80)

    def close(self) -> None:
        """Release the robot's kinematic twin, the plugin and the client."""
        if self.robot is not None:
            self.robot.close()
            self.robot = None
        if self.bullet is not None and self.bullet.isConnected():
            with native_stdout_to_stderr():
                if self._plugin >= 0:
                    self.bullet.unloadPlugin(self._plugin)
                self.bullet.disconnect()
        self.bullet = None
        self.client = None

    def __enter__(self) -> "SimWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _require_scene(self) -> None:
        if self.robot is None or self.scene is None:
            raise RuntimeError("no scene: call reset() first")

    # ---------------------------------------------------------------- scene
    def reset(self, object: str = "banana", background: str = "beige", approach: str = "top",
              yaw: float | None = None, seed: int = 0) -> SceneSpec:
        """Build a scene and put the camera at the start of the approach (0.35 m away).

        Args:
            object: object name (see ``fastorient.sim.objects.OBJECT_NAMES``).
            background: "beige", "white", "dark", "desk" or "open_lab".
            approach: "top", "lateral", "angulated" or "variable".
            yaw: object yaw on the table (rad); None draws it from ``seed``.
            seed: places the object, the clutter and the variable approach.

        Returns:
            The scene's :class:`SceneSpec`.

        Raises:
            ValueError: a bad name, yaw or seed (the world is left as it was).
        """
        spec = place(object, background, approach, yaw, seed)
        if self.robot is not None:
            self.robot.close()
            self.robot = None
        self._clear()
        self.bullet.setGravity(0, 0, -9.81)
        self.bullet.setTimeStep(TIME_STEP)
        self.bullet.setPhysicsEngineParameter(numSolverIterations=80)
        self._show_table(spec.background)
        build_background(self.bullet, spec.background, spec.object_xy, spec.seed, TABLE)
        self.robot = UR10(self.bullet, ROBOT_BASE, ROBOT_YAW)
        self.object_spec = get_object(spec.object)
        self.object_id = spawn_object(self.bullet, self.object_spec, spec.object_xy, spec.yaw,
                                      TABLE.top_z)
        self.scene = spec
        self._object_hidden = False
        self.steps = 0
        self._frame_cache = None
        centre = long_axis_endpoints(self.bullet, self.object_id, self.object_spec).mean(axis=0)
        self.approach = make_approach(spec.approach, centre, TABLE.top_z, ROBOT_BASE[:2], spec.seed)
        self.move_to_approach_start()
        self.step(60)  # let the object settle on the table
        self._rest_z = self._object_position()[2]
        return spec

    def _clear(self) -> None:
        # Everything but the table tops goes: the EGL plugin drops a texture with the last body
        # using it and keeps stale ones across resetSimulation (see backgrounds.table_top).
        keep = set(self._tables.values())
        for i in reversed(range(self.bullet.getNumConstraints())):
            self.bullet.removeConstraint(self.bullet.getConstraintUniqueId(i))
        for i in reversed(range(self.bullet.getNumBodies())):
            body = self.bullet.getBodyUniqueId(i)
            if body not in keep:
                self.bullet.removeBody(body)

    def _show_table(self, background: str) -> None:
        for name, body in self._tables.items():
            pos = table_top_position(TABLE) if name == background else [0.0, 0.0, -50.0 - 5 * len(name)]
            self.bullet.resetBasePositionAndOrientation(body, pos, [0, 0, 0, 1])

    def _object_position(self) -> np.ndarray:
        return np.array(self.bullet.getBasePositionAndOrientation(self.object_id)[0])

    def object_pose(self) -> tuple[np.ndarray, tuple[float, float, float, float]]:
        """World pose of the target object's base: (position (3,), quaternion (x, y, z, w))."""
        self._require_scene()
        pos, quat = self.bullet.getBasePositionAndOrientation(self.object_id)
        return np.array(pos, dtype=float), tuple(float(v) for v in quat)

    def hide_object(self) -> None:
        """Move the target far below the floor with mass 0: nothing sees or touches it.

        It stays hidden until the next :meth:`reset`, which spawns it again.
        """
        self._require_scene()
        self.bullet.resetBasePositionAndOrientation(self.object_id, list(HIDDEN_POSITION),
                                                    [0, 0, 0, 1])
        self.bullet.changeDynamics(self.object_id, -1, mass=0)
        self._object_hidden = True
        self._frame_cache = None

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` steps of ``TIME_STEP`` (1/240 s)."""
        for _ in range(int(n)):
            self.bullet.stepSimulation()
        self.steps += int(n)

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the last reset."""
        return self.steps * TIME_STEP

    # --------------------------------------------------------------- camera
    def camera_pose(self) -> Pose:
        """World pose of the wrist camera's optical frame (z forward, x right, y down)."""
        self._require_scene()
        pos, rot = self.robot.camera_pose()
        return Pose(pos, rot, rot_to_quat(rot))

    def camera_intrinsics(self) -> tuple[np.ndarray, int, int]:
        """(K 3x3, width, height) of the wrist camera, K derived from the projection matrix."""
        return self.camera.intrinsics(), self.camera.width, self.camera.height

    def _state_signature(self) -> np.ndarray:
        """Every body's base pose, then the robot's joint positions, from :func:`scene_state`
        (:mod:`fastorient.sim.render_mirror`): what a render depends on."""
        parts, robot_joints = [], ()
        for body, pos, orn, joints in scene_state(self.bullet):
            parts.extend(pos)
            parts.extend(orn)
            if body == self.robot.id:
                robot_joints = joints
        parts.extend(robot_joints)
        return np.asarray(parts, dtype=float)

    def _render(self, segmentation: bool) -> tuple[np.ndarray, np.ndarray | None]:
        # One render per scene state: the renderer is deterministic, so while nothing has moved
        # by more than render_tolerance since the last render -- the arm holding still for
        # ORIENT's 15 frames -- that image is the frame (a 640x480 render costs 25-50 ms of CPU,
        # the signature ~0.1 ms). The segmentation buffer (about 20% more time with EGL) only
        # when asked for, e.g. by ground_truth().
        self._require_scene()
        cache = self._frame_cache
        signature = None
        fresh = cache is not None and not (segmentation and cache[2] is None)
        if fresh and cache[0] != self.steps:
            signature = self._state_signature()
            fresh = signature.shape == cache[3].shape and \
                float(np.max(np.abs(signature - cache[3]))) <= self.render_tolerance
        if not fresh:
            pose = self.camera_pose()
            rgb, seg = self.camera.render(pose.position, pose.rotation, segmentation=segmentation)
            if signature is None:
                signature = self._state_signature()
            self._frame_cache = (self.steps, rgb, seg, signature)
            self.renders += 1
        return self._frame_cache[1], self._frame_cache[2]

    def camera_rgb(self) -> np.ndarray:
        """The wrist camera image, HxWx3 uint8 RGB (rendered once per physics state)."""
        return self._render(False)[0].copy()

    def camera_segmentation(self) -> np.ndarray:
        """The wrist camera's segmentation buffer, HxW int32 body ids (-1 = nothing)."""
        return self._render(True)[1].copy()

    def object_mask(self) -> np.ndarray:
        """HxW bool: the target object's pixels in the wrist image."""
        return self._render(True)[1] == self.object_id

    def outside_rgb(self, width: int = 960, height: int = 720, eye=(1.55, -1.05, 1.45),
                    target=(0.55, 0.0, 0.92), fov_deg: float = 45.0) -> np.ndarray:
        """A view of the whole scene from outside (RGB uint8), for pictures."""
        self._require_scene()
        view = self.bullet.computeViewMatrix(list(eye), list(target), [0, 0, 1])
        proj = self.bullet.computeProjectionMatrixFOV(fov_deg, width / height, 0.02, 10)
        with native_stdout_to_stderr():
            _, _, rgba, _, _ = self.bullet.getCameraImage(width, height, view, proj,
                                                          renderer=self.camera.renderer,
                                                          flags=p.ER_NO_SEGMENTATION_MASK,
                                                          shadow=1,
                                                          lightDirection=[-0.4, -0.3, 1.0],
                                                          lightAmbientCoeff=0.55,
                                                          lightDiffuseCoeff=0.5,
                                                          lightSpecularCoeff=0.05)
        return np.asarray(rgba, np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    # --------------------------------------------------------- ground truth
    def ground_truth(self, with_mask: bool = True) -> GroundTruth:
        """The object's angle in the wrist image (model, and mask as a cross-check), held, lift."""
        self._require_scene()
        pose = self.camera_pose()
        ends = long_axis_endpoints(self.bullet, self.object_id, self.object_spec)
        uv, z = self.camera.project(ends, pose.position, pose.rotation)
        centre_uv, centre_z = self.camera.project(ends.mean(axis=0), pose.position, pose.rotation)
        cu, cv = float(centre_uv[0, 0]), float(centre_uv[0, 1])
        visible = bool(centre_z[0] > 0 and 0 <= cu < self.camera.width
                       and 0 <= cv < self.camera.height) and not self._object_hidden
        angle = segment_angle(uv[0], uv[1]) if np.all(z > 0) else float("nan")
        m_angle, area = None, None
        if with_mask:
            mask = self.object_mask()
            area = int(mask.sum())
            m_angle = mask_angle(mask)
        pos, quat = self.bullet.getBasePositionAndOrientation(self.object_id)
        return GroundTruth(
            object_name=self.scene.object, round=self.object_spec.round, object_angle=angle,
            gripper_angle=wrap_axial(angle + math.pi / 2) if math.isfinite(angle) else float("nan"),
            mask_angle=m_angle, visible=visible, centroid_px=(cu, cv), area_px=area,
            distance=float(np.linalg.norm(ends.mean(axis=0) - pose.position)),
            held=self.is_held(), lift_height=float(pos[2] - self._rest_z),
            object_position=tuple(pos), object_quaternion=tuple(quat),
            wrist_angle=self.wrist_angle())

    def is_held(self) -> bool:
        """Both fingers touch the object with some normal force."""
        self._require_scene()
        for finger in self.robot.body.fingers:
            contacts = self.bullet.getContactPoints(self.robot.id, self.object_id,
                                                    linkIndexA=finger)
            if not any(c[9] > 0.05 for c in contacts):
                return False
        return True
