"""SimRunner (no ROS): the simulation thread, its jobs, lock-step grants and the hooks."""
import math
import threading

import numpy as np
import pytest

from fastorient.sim.physics import PHYSICS_RATE, TIME_STEP
from fastorient.sim.runner import MAX_GRANT, SimRunner


@pytest.fixture(scope="module")
def runner():
    r = SimRunner(renderer="tiny", lockstep=True, state_rate=60.0, camera_rate=10.0,
                  call_timeout=20.0)
    r.reset_scene("banana", "beige", "top", yaw=0.5, seed=0)  # before run(): on this thread
    r.counts = {"step": 0, "state": 0, "camera": 0}
    r.on_step = lambda: r.counts.__setitem__("step", r.counts["step"] + 1)
    r.on_state = lambda: r.counts.__setitem__("state", r.counts["state"] + 1)
    r.on_camera = lambda: r.counts.__setitem__("camera", r.counts["camera"] + 1)
    thread = threading.Thread(target=r.run, daemon=True)
    thread.start()
    yield r
    r.shutdown()
    thread.join(10)
    assert not thread.is_alive()


def test_lockstep_grants_steps_and_hooks_follow_simulated_time(runner):
    assert runner.step(1)
    t0, c0, counts0 = runner.sim_time, runner.clock, dict(runner.counts)
    one_second = int(PHYSICS_RATE)
    assert runner.step(one_second)
    assert runner.sim_time - t0 == pytest.approx(1.0, abs=1e-9)
    assert runner.clock - c0 == pytest.approx(one_second * TIME_STEP, abs=1e-9)
    assert runner.counts["step"] - counts0["step"] == one_second
    assert runner.counts["state"] - counts0["state"] == pytest.approx(60, abs=1)
    assert runner.counts["camera"] - counts0["camera"] == pytest.approx(10, abs=1)
    t1 = runner.sim_time
    threading.Event().wait(0.2)
    assert runner.sim_time == t1  # nothing moves on its own
    for bad in (0, MAX_GRANT + 1):
        with pytest.raises(ValueError, match="steps"):
            runner.step(bad)


def test_velocity_and_gripper_through_the_thread(runner):
    q0 = runner.call(runner.world.robot.arm_q)
    runner.command_velocity([0, 0, 0, 0, 0, 0.5])
    runner.step(int(PHYSICS_RATE / 4))
    q1 = runner.call(runner.world.robot.arm_q)
    assert q1[5] - q0[5] == pytest.approx(0.125, abs=0.01)
    with pytest.raises(ValueError, match="non-finite"):
        runner.command_velocity([0, 0, 0, 0, 0, math.nan])
    runner.step(48)
    q2 = runner.call(runner.world.robot.arm_q)
    runner.step(48)
    assert float(np.max(np.abs(runner.call(runner.world.robot.arm_q) - q2))) < 1e-3
    gid = runner.gripper_goal(0.0, 30.0)
    assert runner.gripper_state().active
    runner.step(int(PHYSICS_RATE))
    s = runner.gripper_state()
    assert (s.goal_id, s.outcome, s.reached_goal) == (gid, "reached", True)


def test_scene_services(runner):
    with pytest.raises(ValueError, match="banana"):
        runner.reset_scene("bananna")
    with pytest.raises(ValueError, match="finite"):
        runner.reset_scene("banana", yaw=math.inf)
    assert runner.world.scene.object == "banana"
    spec = runner.reset_scene("red_bottle", "white", "top", yaw=0.3, seed=2)
    assert (spec.object, spec.yaw) == ("red_bottle", 0.3)
    gt = runner.ground_truth(with_mask=False)
    assert gt["scene"].object == "red_bottle" and gt["truth"].visible
    assert gt["insert_limit"] > 0.05
    runner.hide_object()
    assert runner.ground_truth()["truth"].object_position[2] < -10
    with pytest.raises(ValueError, match="fraction"):
        runner.reach(1.5)


def _in_thread(fn):
    out = {}
    t = threading.Thread(target=lambda: out.setdefault("result", fn()), daemon=True)
    t.start()
    return t, out


def test_reach_in_lockstep_needs_granted_steps_and_stop_ends_it(runner):
    runner.reset_scene("banana", "beige", "top", yaw=0.5, seed=0)
    t, out = _in_thread(lambda: runner.reach(1.0))
    while t.is_alive():
        runner.step(24)
    assert out["result"][0], out["result"]
    assert runner.ground_truth()["truth"].distance == pytest.approx(0.20, abs=0.02)
    runner.reset_scene("banana", "beige", "top", yaw=0.5, seed=0)
    t, out = _in_thread(lambda: runner.reach(1.0))
    runner.step(48)
    assert t.is_alive() and runner.in_motion
    runner.stop()
    t.join(10)
    assert out["result"] == (False, "stopped")
