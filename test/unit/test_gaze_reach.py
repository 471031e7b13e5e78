"""GazeReach: a look moves the camera above it (levelled, never turned about its optical axis), a
confirm on an object at the image centre grasps once, bare table never, looking elsewhere before
GRASP cancels, no gaze holds the arm still."""
import math

import numpy as np
import pytest

from fastorient.gaze.fixation import Fixation
from fastorient.gaze.reach import GazeReach, ReachConfig

DT = 1 / 30
OBJECT = np.array([0.80, 0.10, 0.74])
TABLE_SPOT = np.array([0.60, -0.20, 0.74])


def _rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


# the optical frame looking straight down: x = world -y... any; z = world -z
DOWN_ROT = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])


class Rig:
    """A camera that moves as the twists say, a user whose fixations come every 0.2 s."""

    def __init__(self, config=None, pos=(0.75, 0.0, 1.10), tilt=0.0):
        self.reach = GazeReach(config or ReachConfig())
        self.pos = np.array(pos, float)
        self.rot = _rot([1, 0, 0], tilt) @ DOWN_ROT
        self.t = 0.0
        self.commands = []
        self.fix_start = None
        self.look = None

    def look_at(self, point):
        self.look = None if point is None else np.asarray(point, float)
        self.fix_start = self.t

    def detection_for(self, objects):
        """FastOrient's view: the object nearest the optical axis on the table, if in view."""
        best = None
        for obj in objects:
            cam = self.rot.T @ (obj + [0, 0, 0.02] - self.pos)
            if cam[2] <= 0:
                continue
            u, v = cam[0] / cam[2] * 521.0, cam[1] / cam[2] * 521.0
            off = np.array([u, v]) / 240.0
            if abs(u) < 320 and abs(v) < 240 and (best is None or np.linalg.norm(off) < np.linalg.norm(best[0])):
                ray = self.rot @ np.array([u / 521.0, v / 521.0, 1.0])
                best = (off, ray)
        if best is None:
            return False, None, None, None
        return True, best[0], self.pos.copy(), best[1]

    def run(self, seconds, objects=(), gaze=True, pose=True, on_cmd=None):
        end = self.t + seconds
        first = len(self.commands)
        while self.t < end - 1e-9:
            self.t += DT
            if gaze and self.look is not None:
                # fixations of 0.2 s: the ongoing one reported every frame
                k = int((self.t - self.fix_start) / 0.2)
                start = self.fix_start + 0.2 * k
                if self.t - start >= 0.15:
                    self.reach.fixation(Fixation(start, self.t, self.look, 0.004, 20, True))
                else:
                    self.reach.gaze(self.t)
            found, off, origin, ray = self.detection_for(objects)
            self.reach.detection(self.t, found, off, origin, ray)
            cmd = self.reach.update(self.t, self.pos if pose else None, self.rot if pose else None)
            self.commands.append(cmd)
            if on_cmd:
                on_cmd(self, cmd)
            if cmd.twist is not None:
                lin, ang = np.array(cmd.twist[:3]), np.array(cmd.twist[3:])
                self.pos = self.pos + self.rot @ lin * DT
                w = self.rot @ ang
                if np.linalg.norm(w) > 0:
                    self.rot = _rot(w, np.linalg.norm(w) * DT) @ self.rot
        return self.commands[first:]


def test_a_look_at_an_object_reaches_above_it_and_a_dwell_grasps_once():
    rig = Rig(tilt=math.radians(20))
    rig.look_at(OBJECT)
    cmds = rig.run(8.0, objects=[OBJECT, TABLE_SPOT + [0.5, 0, 0]])
    starts = [i for i, c in enumerate(cmds) if c.start_grasp]
    assert len(starts) == 1
    assert np.linalg.norm(rig.pos - (OBJECT + [0, 0, 0.30])) < 0.011
    assert math.degrees(math.acos(-rig.rot[2, 2])) < 3.0            # levelled: looking straight down
    assert all(c.twist is None or c.twist[5] == 0.0 for c in cmds)    # never about the optical axis
    assert all(c.twist is None or np.linalg.norm(c.twist[:3]) <= 0.15 + 1e-9 for c in cmds)
    assert cmds[-1].state == "grasping" and cmds[-1].twist is None  # nothing moves while it runs
    # the dwell counted from the arrival
    arrived = next(i for i, c in enumerate(cmds) if c.state == "hovering")
    assert (starts[0] - arrived) * DT >= 1.5 - 2 * DT


def test_a_dwell_on_bare_table_never_grasps():
    rig = Rig()
    rig.look_at(TABLE_SPOT)
    cmds = rig.run(8.0, objects=[OBJECT])            # the object is 36 cm away: not at the centre
    assert not any(c.start_grasp for c in cmds)
    assert cmds[-1].state == "hovering" and "no object" in cmds[-1].reason
    assert np.linalg.norm(rig.pos[:2] - TABLE_SPOT[:2]) < 0.011


def test_an_object_15_cm_from_a_bare_table_look_is_not_taken_for_it():
    rig = Rig()
    rig.look_at(TABLE_SPOT)
    cmds = rig.run(8.0, objects=[TABLE_SPOT + [0.15, 0.0, 0.0]])    # in view, but 15 cm away
    assert not any(c.start_grasp for c in cmds)
    assert np.linalg.norm(rig.pos[:2] - TABLE_SPOT[:2]) < 0.011       # the camera stayed on the look


def test_an_off_centre_gaze_is_centred_on_the_object_fastorient_sees():
    rig = Rig()
    rig.look_at(OBJECT + [0.0, 0.085, 0.0])          # the gaze 8.5 cm behind it (parallax, offset)
    cmds = rig.run(10.0, objects=[OBJECT])
    assert sum(c.start_grasp for c in cmds) == 1
    assert np.linalg.norm(rig.pos[:2] - OBJECT[:2]) < 0.012


def test_a_detection_from_before_the_arrival_does_not_count():
    cfg = ReachConfig(dwell_time=0.0)
    rig = Rig(cfg, pos=OBJECT + [0, 0, 0.30])
    rig.reach.detection(0.0, True, np.zeros(2))      # an old frame, then nothing is seen
    rig.look_at(OBJECT)
    cmds = rig.run(2.0, objects=[])
    assert not any(c.start_grasp for c in cmds)


def test_looking_elsewhere_before_grasp_cancels_and_goes_there():
    rig = Rig()
    rig.look_at(OBJECT)

    def script(r, cmd):
        if cmd.start_grasp:
            r.reach.grasp_feedback("ORIENT")
            r.look_at(TABLE_SPOT)
    cmds = rig.run(10.0, objects=[OBJECT], on_cmd=script)
    assert sum(c.cancel_grasp for c in cmds) == 1
    assert cmds[-1].state == "cancelling"
    rig.reach.grasp_done(rig.t, False)
    cmds = rig.run(5.0, objects=[OBJECT])
    assert np.linalg.norm(rig.pos[:2] - TABLE_SPOT[:2]) < 0.011    # the new look is the target


def test_looking_elsewhere_after_grasp_began_does_not_cancel():
    rig = Rig()
    rig.look_at(OBJECT)

    def script(r, cmd):
        if cmd.start_grasp:
            r.reach.grasp_feedback("GRASP")
            r.look_at(TABLE_SPOT)
    cmds = rig.run(10.0, objects=[OBJECT], on_cmd=script)
    assert not any(c.cancel_grasp for c in cmds) and cmds[-1].state == "grasping"


def test_after_a_success_the_arm_holds_until_the_gaze_leaves():
    rig = Rig()
    rig.look_at(OBJECT)

    def script(r, cmd):
        if cmd.start_grasp:
            r.reach.grasp_done(r.t, True)
            r.look_at(OBJECT + [0.0, 0.25, 0.0])    # watching the lifted object: its parallax
    cmds = rig.run(6.0, objects=[OBJECT], on_cmd=script)
    assert sum(c.start_grasp for c in cmds) == 1
    after = cmds[next(i for i, c in enumerate(cmds) if c.start_grasp) + 1:]
    assert after and all(c.twist is None and c.state == "holding" for c in after)
    rig.run(1.0, gaze=False)                       # the user looks off the table
    rig.look_at(TABLE_SPOT)
    rig.run(5.0)
    assert np.linalg.norm(rig.pos[:2] - TABLE_SPOT[:2]) < 0.011


def test_a_short_glance_does_not_retarget():
    rig = Rig(pos=OBJECT + [0, 0, 0.30])
    rig.look_at(OBJECT)
    rig.run(1.0, objects=[OBJECT])
    rig.look_at(TABLE_SPOT)
    rig.reach.fixation(Fixation(rig.t, rig.t + 0.15, TABLE_SPOT, 0.004, 18, False))  # 150 ms
    rig.look_at(OBJECT)
    rig.run(0.5, objects=[OBJECT])
    assert np.linalg.norm(rig.reach.target_look.centre - OBJECT) < 1e-9


def test_no_gaze_holds_the_arm_still_until_a_new_fixation():
    rig = Rig()
    rig.look_at(OBJECT)
    rig.run(0.8)
    assert rig.commands[-1].twist is not None and rig.commands[-1].state == "reaching"
    cmds = rig.run(1.0, gaze=False)
    moving = [c for c in cmds if c.twist is not None and any(c.twist)]
    assert cmds[-1].state == "holding" and cmds[-1].twist is None
    stop = next(i for i, c in enumerate(cmds) if c.state == "holding")
    assert cmds[stop].twist == (0.0,) * 6                            # one zero twist, then nothing
    assert all(c.twist is None for c in cmds[stop + 1:])
    assert len(moving) <= int(0.5 / DT) + 1
    rig.look_at(OBJECT)
    cmds = rig.run(0.1)
    assert all(c.twist is None for c in cmds)                        # back, but no fixation yet
    cmds = rig.run(1.0)
    assert any(c.twist is not None and any(c.twist) for c in cmds)  # moving again after a fixation


def test_no_camera_pose_holds_the_arm_still():
    rig = Rig()
    rig.look_at(OBJECT)
    rig.run(0.8)
    cmds = rig.run(0.5, pose=False)
    assert cmds[0].twist == (0.0,) * 6 and all(c.twist is None for c in cmds[1:])


@pytest.mark.parametrize("mode", ["double_blink", "button"])
def test_other_confirms_need_their_event(mode):
    rig = Rig(ReachConfig(confirm=mode))
    rig.look_at(OBJECT)
    cmds = rig.run(8.0, objects=[OBJECT])
    assert not any(c.start_grasp for c in cmds)                     # a long dwell is not a confirm
    if mode == "double_blink":
        rig.reach.blink(rig.t)
        rig.run(0.3, objects=[OBJECT])
        assert not any(c.start_grasp for c in rig.commands[-10:])   # one blink is not enough
        rig.reach.blink(rig.t)
    else:
        rig.reach.button(rig.t)
    cmds = rig.run(0.2, objects=[OBJECT])
    assert sum(c.start_grasp for c in rig.commands) == 1


def test_bad_config():
    with pytest.raises(ValueError, match="confirm"):
        ReachConfig(confirm="wink")
    with pytest.raises(ValueError, match="approach_height"):
        ReachConfig(approach_height=0.0)
