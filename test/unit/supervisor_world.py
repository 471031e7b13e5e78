"""The camera model the grasp supervisor's tests step against (no simulator), and its run loops.

The "world" is a flat coloured ellipse seen face-on by a pinhole camera; the real FastOrient
detects it in rendered frames and the real ViSP servo drives the camera. Discrete motions finish
at once (or never, for the timeout test); twists move the camera as in bench/bench_servo.py.
Used by test_supervisor_path.py, test_supervisor_faults.py and test_supervisor_timing.py.
"""
import math

import cv2
import numpy as np

from fastorient.control.intrinsics import Intrinsics
from fastorient.control.supervisor import MOTION_KINDS, Command, CommandKind, GripperState, Observation

W, H, F = 640, 480, 520.0
INTR = Intrinsics(F, F, (W - 1) / 2, (H - 1) / 2, W, H)
DT = 0.1


DOWN = np.column_stack([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # optical frame looking down


class CameraWorld:
    """An ellipse (semi axes in m) at (tx, ty, tz) in the camera frame, long axis at ``angle``.

    The camera looks straight down at a table (z = 0) on which the ellipse's centre lies 2 cm
    high (SupervisorConfig.object_centre_height); Cartesian moves finish at once (or never),
    the gripper stalls on the object at a 4 cm gap.
    """

    def __init__(self, angle_deg=30.0, semi=(0.06, 0.02), offset=(0.02, -0.015), depth=0.20):
        self.tx, self.ty = offset
        self.tz = depth
        self.angle = math.radians(angle_deg)  # on screen, counter-clockwise
        self.semi = semi
        self.wrist = 0.3
        self.visible = True
        self.done_seq = -1
        self.failed_seq = -1
        self.complete_motions = True
        self.gripper = None
        self.gap = 0.14
        self.lifted = 0.0
        self.object_width = 0.04
        self.t = 0.0
        self.seq = 0
        self.log = []

    def render(self):
        img = np.full((H, W, 3), (205, 185, 150), np.uint8)  # beige
        if self.visible:
            c = (F * self.tx / self.tz + INTR.cx, F * self.ty / self.tz + INTR.cy)
            axes = (2 * F * self.semi[0] / self.tz, 2 * F * self.semi[1] / self.tz)
            cv2.ellipse(img, (c, axes, -math.degrees(self.angle)), (200, 30, 30), -1)
        return img

    def camera_position(self):
        return np.array([0.0, 0.0, self.tz + 0.02 + self.lifted])

    def observe(self, frame=True, stamp_age=0.0, repeat_seq=False):
        if frame and not repeat_seq:
            self.seq += 1
        return Observation(t=self.t, rgb=self.render() if frame else None, frame_seq=self.seq if frame else None,
                           frame_stamp=self.t - stamp_age if frame else None, intrinsics=INTR,
                           wrist_angle=self.wrist, joint_positions=(0, -1.5, -1.5, -1.5, 1.57, self.wrist),
                           camera_position=self.camera_position(), camera_rotation=DOWN, surface_z=0.0,
                           done_seq=self.done_seq, failed_seq=self.failed_seq, gripper=self.gripper,
                           gripper_opening=self.gap)

    def execute(self, cmd: Command):
        self.log.append(cmd)
        if cmd.kind == CommandKind.TWIST:
            vx, vy, vz, _, _, wz = np.asarray(cmd.twist) * DT
            self.tx, self.ty, self.tz, self.angle = self.tx - vx, self.ty - vy, self.tz - vz, self.angle + wz
        elif cmd.kind in MOTION_KINDS:
            if cmd.seq > self.done_seq and self.complete_motions:
                if cmd.kind == CommandKind.ROTATE_WRIST:
                    d = cmd.wrist_angle - self.wrist  # +d on the wrist turns the image by +d
                    self.angle += d                   # about the optical axis: the offset turns too
                    c, s = math.cos(d), math.sin(d)
                    self.tx, self.ty = c * self.tx + s * self.ty, -s * self.tx + c * self.ty
                    self.wrist = cmd.wrist_angle
                elif cmd.kind == CommandKind.CENTRE:  # across the optical axis (camera y is world -y)
                    move = np.asarray(cmd.position, dtype=float) - self.camera_position()
                    self.tx, self.ty, self.tz = self.tx - move[0], self.ty + move[1], self.tz - move[2]
                elif cmd.kind in (CommandKind.INSERT, CommandKind.BACKOFF):
                    self.tz += float(cmd.position[2] - self.camera_position()[2])
                elif cmd.kind == CommandKind.LIFT:
                    self.lifted += float(cmd.position[2] - self.camera_position()[2])
                elif cmd.kind == CommandKind.CLOSE_GRIPPER:
                    held = self.visible and self.tz < 0.1
                    self.gap = self.object_width if held else 0.0
                    self.gripper = GripperState(self.gap, 40.0, stalled=held, reached_goal=not held, seq=cmd.seq)
                self.done_seq = cmd.seq
        self.t += DT


def run(world, sup, max_steps=400, **observe_kwargs):
    """Start ``sup`` and step it against ``world`` until done; the stages it went through."""
    sup.start(world.t)
    stages = [sup.stage]
    for _ in range(max_steps):
        cmd = sup.update(world.observe(**observe_kwargs))
        world.execute(cmd)
        if sup.stage != stages[-1]:
            stages.append(sup.stage)
        if sup.done:
            break
    return stages


def run_to(world, sup, stage, max_steps=200):
    """Start ``sup`` and step it against ``world`` until it is in ``stage``."""
    sup.start(world.t)
    for _ in range(max_steps):
        world.execute(sup.update(world.observe()))
        if sup.stage == stage:
            return
    raise AssertionError(f"never reached {stage}")


def run_with_camera(world, sup, frame_every, max_steps=2000):
    """Run with a camera that delivers a new frame every ``frame_every`` updates."""
    sup.start(world.t)
    for i in range(max_steps):
        world.execute(sup.update(world.observe(frame=i % frame_every == 0)))
        if sup.done:
            break


def kinds(world):
    """The kinds of the commands ``world`` has executed, in order."""
    return [c.kind for c in world.log]
