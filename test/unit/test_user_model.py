"""The scripted user (fastorient.teleop.user_model) and its input counter, without a simulator.

A toy plant stands for the arm and the camera: the pad's Joy goes through the real
JoystickMapper; the camera's velocity moves the object in the image and the distance, the wrist
rate (or, with automatic wrist control, a first-order follower) turns the wrist error.
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from fastorient.teleop.arbiter import TeleopArbiter
from fastorient.teleop.input_counter import InputCounter
from fastorient.teleop.joystick import JoystickConfig, JoystickMapper
from fastorient.teleop.user_model import GRASP_STATES, Percept, UserConfig, UserModel
from fastorient.vision.axial import wrap_axial

PAD = JoystickConfig()            # the Xbox pad's layout (config/pads/xbox.yaml)
DT = 0.05                         # joy_node's 20 Hz
REST = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]   # triggers rest at +1


class Plant:
    """Object offset (half-heights), distance (m) and wrist error (rad) driven by the pad."""

    def __init__(self, offset=(0.3, -0.2), distance=0.36, error=math.radians(50), auto=False):
        self.ox, self.oy = offset
        self.d, self.e = distance, error
        self.auto = auto
        self.mapper = JoystickMapper(PAD)
        self.grasp = "idle"
        self.t = 0.0                  # the plant's clock (runs on across run() calls)
        self.presses = []             # (t, offset, distance, error) at each grasp edge

    def percept(self, t):
        return Percept(t=t, visible=abs(self.ox) < 1.4 and abs(self.oy) < 1.0, offset=(self.ox, self.oy),
                       distance=self.d, wrist_error=self.e, grasp=self.grasp)

    def apply(self, out, t):
        cmd = self.mapper.update(out.axes, out.buttons, t)
        assert not cmd.problem, cmd.problem
        vx, vy, vz = cmd.linear
        half = 0.46 * self.d                      # metres per half-height at this distance
        self.ox -= vx * DT / half
        self.oy -= vy * DT / half
        self.d -= vz * DT
        if self.auto:
            self.e -= self.e * min(1.0, DT / 0.4)
        else:
            self.e = wrap_axial(self.e + cmd.wrist_rate * DT)
        if cmd.grasp:
            self.presses.append((t, (self.ox, self.oy), self.d, self.e))
            self.grasp = "running"


def run(user, plant, seconds=30.0, until_press=True):
    """Closed loop for ``seconds`` more (or until a grasp press)."""
    outs, end = [], plant.t + seconds
    while plant.t < end:
        out = user.step(plant.percept(plant.t))
        outs.append(out)
        plant.apply(out, plant.t)
        plant.t = round(plant.t + DT, 6)
        if until_press and plant.presses:
            break
    return outs


def active(out):
    return any(abs(a - r) > 1e-9 for a, r in zip(out.axes, REST)) or any(out.buttons)


# ------------------------------------------------------------------ the Joy messages
@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), auto=st.booleans(),
       ox=st.floats(-1.5, 1.5), oy=st.floats(-1.0, 1.0), d=st.floats(0.05, 0.8),
       e=st.floats(-1.6, 1.6), visible=st.booleans(), grasp=st.sampled_from(GRASP_STATES))
def test_every_output_is_a_valid_joy_for_the_layout(seed, auto, ox, oy, d, e, visible, grasp):
    user = UserModel(UserConfig(auto_wrist=auto), PAD, seed=seed)
    mapper = JoystickMapper(PAD)
    for k in range(30):
        out = user.step(Percept(t=k * DT, visible=visible, offset=(ox, oy), distance=d, wrist_error=e,
                                grasp=grasp if k > 20 else "idle"))
        assert len(out.axes) == PAD.axes_count == 8 and len(out.buttons) == PAD.buttons_count == 11
        assert all(math.isfinite(a) and -1.0 <= a <= 1.0 for a in out.axes)
        assert set(out.buttons) <= {0, 1}
        assert out.axes[2] == 1.0 and out.axes[5] == 1.0          # triggers untouched
        assert not mapper.update(out.axes, out.buttons, k * DT).problem


def test_another_layout_gets_its_sizes_and_buttons():
    pad = JoystickConfig(axis_linear={"x": 0, "y": 1, "z": 3}, axes_count=6, buttons_count=13,
                         enable_button=6, enable_turbo_button=7, grasp_button=1, cancel_button=2,
                         auto_wrist_button=8, wrist_ccw_button=0, wrist_cw_button=3)
    user = UserModel(UserConfig(auto_wrist=False, trigger_axes=()), pad, seed=1)
    plant_out = [user.step(Percept(t=k * DT, visible=True, offset=(0.5, 0.0), distance=0.4,
                                   wrist_error=0.0)) for k in range(20)]
    last = plant_out[-1]
    assert len(last.axes) == 6 and len(last.buttons) == 13
    assert last.buttons[6] == 1 and last.axes[0] < 0 and last.axes[3] > 0   # deadman; right; forward


# ------------------------------------------------------------------ timing
@pytest.mark.parametrize("seed", range(8))
def test_it_reacts_after_its_reaction_time(seed):
    user = UserModel(UserConfig(), PAD, seed=seed)
    assert 0.15 <= user.reaction_time <= 0.6
    outs = run(user, Plant(), seconds=2.0)
    first = next(o.t for o in outs if active(o))
    assert user.reaction_time - 1e-9 <= first <= user.reaction_time + DT + 1e-9
    assert outs[0].phase == "reacting"


def test_seeded_runs_repeat_and_seeds_differ():
    def trace(seed):
        outs = run(UserModel(UserConfig(auto_wrist=False), PAD, seed=seed), Plant(), until_press=False, seconds=8)
        return [(o.axes, o.buttons) for o in outs]
    assert trace(3) == trace(3)
    assert trace(3) != trace(4)


# ------------------------------------------------------------------ the task, closed loop
@pytest.mark.parametrize("seed", range(6))
def test_auto_off_turns_the_wrist_to_within_10_deg_then_grasps(seed):
    plant = Plant(error=math.radians(60 if seed % 2 else -70))
    user = UserModel(UserConfig(auto_wrist=False), PAD, seed=seed)
    counter = InputCounter(PAD)
    for out in run(user, plant):
        counter.add(out.axes, out.buttons)
    assert plant.presses, f"no grasp press (phase {user.phase})"
    t, (ox, oy), d, e = plant.presses[0]
    assert abs(math.degrees(e)) <= 10.0
    assert math.hypot(ox, oy) <= user.config.grasp_centre + 0.05
    assert abs(d - user.target_distance) <= user.config.distance_tol + 0.01
    assert counter.presses["wrist"] >= 1 and counter.presses["grasp"] == 1
    assert user.phase in ("press", "wait_grasp")


@pytest.mark.parametrize("seed", range(4))
def test_auto_on_presses_no_wrist_button(seed):
    plant = Plant(error=math.radians(60), auto=True)
    user = UserModel(UserConfig(auto_wrist=True), PAD, seed=seed)
    counter = InputCounter(PAD)
    for out in run(user, plant):
        counter.add(out.axes, out.buttons)
    assert plant.presses
    assert counter.presses["wrist"] == 0
    assert abs(math.degrees(plant.presses[0][3])) <= 10.0


def test_auto_on_waits_for_the_wrist_but_not_for_ever():
    plant = Plant(offset=(0.0, 0.0), distance=0.30, error=math.radians(40), auto=False)   # it never turns
    user = UserModel(UserConfig(auto_wrist=True, target_distance=(0.30, 0.30)), PAD, seed=2)
    run(user, plant, seconds=10)
    assert plant.presses
    wait = user.config.wait_auto_wrist
    assert plant.presses[0][0] >= wait + user.reaction_time


def test_it_stops_when_centred_and_aligned():
    plant = Plant(offset=(0.0, 0.0), distance=0.30, error=0.0)
    user = UserModel(UserConfig(target_distance=(0.30, 0.30), auto_wrist=False), PAD, seed=5)
    outs = run(user, plant, seconds=5)
    moving = [o for o in outs if any(abs(o.axes[i]) > 0.0 for i in (0, 1, 4)) or o.buttons[2] or o.buttons[3]]
    assert moving == []                              # nothing to correct: no stick, no wrist button
    assert plant.presses and plant.presses[0][0] <= user.reaction_time + user.config.confirm_time + 0.3
    assert abs(plant.ox) < 1e-12 and abs(plant.e) < 1e-12


def test_it_overshoots_and_corrects_sometimes():
    overshoots = 0
    for seed in range(12):
        plant = Plant(offset=(0.5, 0.0), distance=0.30, error=0.0)
        user = UserModel(UserConfig(target_distance=(0.30, 0.30)), PAD, seed=seed)
        xs = []
        for _ in run(user, plant):
            xs.append(plant.ox)
        overshoots += min(xs) < -user.config.centre_stop
        assert abs(plant.presses[0][1][0]) <= user.config.grasp_centre + 0.05
    assert 1 <= overshoots < 12


def test_wrist_blocked_one_way_tries_the_other():
    plant = Plant(offset=(0.0, 0.0), distance=0.30, error=math.radians(30))
    user = UserModel(UserConfig(target_distance=(0.30, 0.30), auto_wrist=False), PAD, seed=1)
    while plant.t < 20 and not plant.presses:
        out = user.step(plant.percept(plant.t))
        if out.buttons[PAD.wrist_cw_button]:            # cw is at its joint limit: nothing turns
            out = out.__class__(out.t, out.axes, tuple(0 if i == PAD.wrist_cw_button else b
                                                       for i, b in enumerate(out.buttons)), out.phase)
        plant.apply(out, plant.t)
        plant.t = round(plant.t + DT, 6)
    assert plant.presses and abs(math.degrees(plant.presses[0][3])) <= 10.0   # went the long way round


def test_pushing_with_nothing_moving_it_grips_the_deadman_again():
    """teleop_node's arbiter ignores a deadman held since before a grasp ended: let go, grip again."""
    plant = Plant(offset=(0.4, 0.0), distance=0.36, error=0.0)
    user = UserModel(UserConfig(target_distance=(0.30, 0.30)), PAD, seed=2)
    arbiter = TeleopArbiter()
    counter = InputCounter(PAD)
    while plant.t < 20 and not plant.presses:
        out = user.step(plant.percept(plant.t))
        counter.add(out.axes, out.buttons)
        if abs(plant.t - 1.0) < 1e-9:                   # a grasp ends while the deadman is held
            arbiter.grasp_active = True
            arbiter.grasp_finished()
        decision = arbiter.step(plant.mapper.update(out.axes, out.buttons, plant.t))
        if decision.twist is not None:                  # what teleop_node would publish
            vx, vy, vz = decision.twist
            plant.ox -= vx * DT / (0.46 * plant.d)
            plant.oy -= vy * DT / (0.46 * plant.d)
            plant.d -= vz * DT
        if decision.start_grasp:
            plant.presses.append(plant.t)
        plant.t = round(plant.t + DT, 6)
    assert plant.presses, f"stuck: phase {user.phase}, offset {plant.ox:.2f}"
    assert counter.presses["deadman"] >= 2


# ------------------------------------------------------------------ the grasp's outcome
def _pressed(user, plant):
    run(user, plant)
    assert plant.presses


def test_refused_then_retried_then_succeeded():
    plant = Plant(offset=(0.0, 0.0), distance=0.30, error=0.0)
    user = UserModel(UserConfig(target_distance=(0.30, 0.30)), PAD, seed=0)
    _pressed(user, plant)
    plant.grasp = "refused"
    plant.presses.clear()
    _pressed(user, plant)                                 # pressed again
    assert user.attempts == 2
    plant.grasp = "running"
    for k in range(40):
        if k == 20:
            plant.grasp = "succeeded"
        out = user.step(plant.percept(plant.t))
        plant.t = round(plant.t + DT, 6)
        assert not any(out.axes[i] for i in (0, 1, 4))
        assert not any(out.buttons) or (out.phase == "press" and out.buttons[PAD.grasp_button])
    assert user.done and user.phase == "done"


def test_it_gives_up_after_max_attempts():
    plant = Plant(offset=(0.0, 0.0), distance=0.30, error=0.0)
    user = UserModel(UserConfig(target_distance=(0.30, 0.30), max_attempts=2), PAD, seed=0)
    for _ in range(2):
        _pressed(user, plant)
        plant.grasp = "failed"
        plant.presses.clear()
        run(user, plant, seconds=3, until_press=True)
    assert user.phase == "gave_up" and user.attempts == 2


def test_it_toggles_automatic_wrist_control_when_the_pad_starts_otherwise():
    user = UserModel(UserConfig(auto_wrist=False), PAD, seed=0, auto_wrist_at_start=True)
    outs = run(user, Plant(), seconds=1.0, until_press=False)
    counter = InputCounter(PAD)
    for o in outs:
        counter.add(o.axes, o.buttons)
    assert counter.presses["toggle"] == 1
    assert user.auto_wrist is False


# ------------------------------------------------------------------ counting inputs
def test_input_counter_counts_onsets_and_presses():
    c = InputCounter(PAD)
    rng = np.random.default_rng(0)
    axes = list(REST)
    for k in range(20):                                  # one held push with tremor
        axes[0] = 0.5 + rng.normal(0, 0.05)
        c.add(axes, [0] * 4 + [1] + [0] * 6)
    axes[0] = 0.0
    c.add(axes, [0] * 11)
    axes[0] = -0.3
    c.add(axes, [0] * 11)                                # a second push
    axes[2] = -1.0                                       # a trigger is not a motion axis
    c.add(axes, [1] + [0] * 10)
    assert c.stick_onsets == 2
    assert c.presses["deadman"] == 1 and c.presses["grasp"] == 1
    assert c.total == 4
    assert c.summary()["inputs"] == 4


def test_bad_settings_are_refused():
    with pytest.raises(ValueError):
        UserConfig(reaction_time=0.0)
    with pytest.raises(ValueError):
        UserConfig(wrist_aim=math.radians(12))
    with pytest.raises(ValueError):
        UserConfig(target_distance=(0.3, 0.2))
    with pytest.raises(ValueError):
        UserModel(UserConfig(auto_wrist=False), JoystickConfig(wrist_cw_button=-1))
    with pytest.raises(ValueError):
        InputCounter(PAD, onset=0.1, rest=0.2)
    user = UserModel(seed=0)
    user.step(Percept(t=1.0, visible=False))
    with pytest.raises(ValueError):
        user.step(Percept(t=0.5, visible=False))
    with pytest.raises(ValueError):
        user.step(Percept(t=2.0, visible=False, grasp="maybe"))
