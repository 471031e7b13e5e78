"""ServoStage: the one SERVO implementation (supervisor and servo_node), with a fake servo."""
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from fastorient.control.intrinsics import Intrinsics
from fastorient.control.servo_stage import ServoConfig, ServoStage, goal_for

INTR = Intrinsics(520.0, 520.0, 319.5, 239.5, 640, 480)


@dataclass
class Det:
    found: bool = True
    area: float = 20000.0
    major_axis: float = 200.0
    mask: np.ndarray = field(default_factory=lambda: np.ones((4, 4), bool))
    bbox: tuple = (220, 140, 200, 200)  # clear of the 24 px border band


@dataclass
class Cmd:
    twist: np.ndarray
    converged: bool
    steps: int
    error_vector: np.ndarray
    depth_estimate: float = 0.2


class FakeServo:
    """Its error shrinks by half each step; converged below 3 mm."""

    def __init__(self, intrinsics, area, depth, error=0.05, fail=None):
        self.goal = (area, depth)
        self.error = error
        self.n = 0
        self.fail = fail
        self.retargets = []

    def set_desired(self, area, depth):
        self.retargets.append((area, depth))

    def step(self, mask):
        if self.fail:
            raise self.fail
        self.n += 1
        self.error /= 2
        return Cmd(np.array([self.error, 0, self.error, 0, 0, 0]), self.error < 0.003, self.n,
                   np.array([self.error, 0, 0]))


def stage(config=ServoConfig(), **servo_kwargs):
    return ServoStage(config, INTR, 0.25, lambda i, a, d: FakeServo(i, a, d, **servo_kwargs))


def test_it_servos_then_converges_and_holds_the_wrist():
    s = stage()
    steps = []
    while not (steps and steps[-1].done) and len(steps) < 20:
        steps.append(s.step(Det()))
    assert [x.status for x in steps] == ["servoing"] * (len(steps) - 1) + ["converged"]
    assert len(steps) == 5  # 0.05 m halved five times is under 3 mm
    assert steps[-1].ok and not np.any(steps[-1].twist)
    assert all(x.twist[5] == 0 for x in steps) and all(np.any(x.twist) for x in steps[:-1])
    assert s.converged and s.steps == 5


def test_a_target_in_the_border_band_moves_the_goal_farther_back_never_closer():
    s = stage()
    s.step(Det())
    first = s.target_depth  # 200 px long at 25 cm: as close as 384 px (0.8 x 480) allows, 13 cm
    assert abs(first - 0.25 * 200 / 384) < 1e-9
    # a part the goal did not count came into view: 420 px, up to the top border, at 20 cm
    s.step(Det(bbox=(220, 10, 200, 420), major_axis=420.0))
    assert s.retargets == 1 and abs(s.target_depth - 0.2 * 420 / 384) < 1e-9
    assert s.servo.retargets == [(s.servo.retargets[0][0], s.target_depth)]
    s.step(Det(bbox=(220, 10, 200, 420), major_axis=100.0))  # at the border, but it would aim closer
    s.step(Det())  # clear of the band again: the goal stays
    assert s.retargets == 1 and abs(s.target_depth - 0.2 * 420 / 384) < 1e-9
    for bbox in [(0, 140, 200, 200), (440, 140, 200, 200), (220, 140, 200, 330)]:  # left, right, bottom
        t = stage()
        t.step(Det())
        t.step(Det(bbox=bbox, major_axis=420.0))
        assert t.retargets == 1, bbox


def test_lost_after_lost_frames_and_no_motion_while_unseen():
    s = stage(ServoConfig(lost_frames=3))
    s.step(Det())
    out = [s.step(Det(found=False)) for _ in range(3)]
    assert [o.status for o in out] == ["not seen", "not seen", "lost"]
    assert all(not np.any(o.twist) for o in out)


def test_step_limit_good_enough_or_not():
    ok = stage(ServoConfig(max_steps=3, position_tolerance=1e-9, accept_error=0.02), error=0.05)
    assert [ok.step(Det()).status for _ in range(3)] == ["servoing", "servoing", "good enough"]
    bad = stage(ServoConfig(max_steps=3, position_tolerance=1e-9, accept_error=0.001), error=0.05)
    last = [bad.step(Det()) for _ in range(3)][-1]
    assert last.status == "not converged" and not last.ok and "after 3 steps" in last.message


def test_a_mask_visp_cannot_use_is_a_lost_frame_without_motion():
    s = stage(ServoConfig(lost_frames=2), fail=ValueError("empty mask"))
    out = [s.step(Det()), s.step(Det())]
    assert [o.status for o in out] == ["error", "lost"] and not any(np.any(o.twist) for o in out)


def test_another_region_is_aimed_at_anew():
    s = stage()
    s.step(Det(area=20000.0))
    s.step(Det(area=5000.0))  # a quarter: another part of the object
    assert s.retargets == 1 and len(s.servo.retargets) == 1
    s.step(Det(area=5200.0))
    assert s.retargets == 1


def test_goal_depth_fits_the_object_and_stays_in_range():
    cfg = ServoConfig()
    _, near = goal_for(Det(major_axis=50.0), INTR, 0.25, cfg)
    assert near == cfg.min_depth
    _, fit = goal_for(Det(major_axis=400.0), INTR, 0.25, cfg)
    assert fit == pytest.approx(0.25 * 400.0 / (0.8 * 480))
    _, far = goal_for(Det(major_axis=2000.0), INTR, 0.25, cfg)
    assert far == cfg.max_depth


@pytest.mark.parametrize("kwargs", [{"gain": 0.0}, {"max_linear": math.nan}, {"lost_frames": 0},
                                    {"accept_error": -1.0}, {"min_depth": 0.5, "max_depth": 0.3}])
def test_bad_config_is_refused(kwargs):
    with pytest.raises(ValueError):
        ServoConfig(**kwargs)


def test_bad_starting_depth_is_refused():
    with pytest.raises(ValueError):
        ServoStage(ServoConfig(), INTR, 0.0)
