"""RenderMirror (no ROS): the wrist frame rendered on a second client, in a thread of its own."""
import threading

import numpy as np
import pytest

from fastorient.sim.bullet import pybullet as p
from fastorient.sim.render_mirror import SCENE_CALLS, RenderMirror, SceneLoggingClient
from fastorient.sim.runner import SimRunner
from fastorient.sim.world import SimWorld

WAIT = 60.0  # [s] generous: a frame waits for the mirror's thread


def frame_of(mirror):
    """Request a frame and wait for it."""
    got, done = {}, threading.Event()
    assert mirror.request(lambda rgb: (got.setdefault("rgb", rgb), done.set()))
    assert done.wait(WAIT), "no frame delivered"
    return got["rgb"]


@pytest.fixture(scope="module")
def mirrored():
    world = SimWorld(renderer="tiny")
    messages = []
    mirror = RenderMirror(world, log=messages.append)
    yield world, mirror, messages
    mirror.close()
    world.close()


def test_the_log_holds_only_scene_calls_with_their_results():
    client = SceneLoggingClient(connection_mode=p.DIRECT)
    seen = []
    client.scene_sink = lambda name, args, kwargs, result: seen.append((name, kwargs, result))
    vis = client.createVisualShape(p.GEOM_SPHERE, radius=0.1, rgbaColor=[1, 0, 0, 1])
    body = client.createMultiBody(0, -1, vis, [0, 0, 0])
    client.resetBasePositionAndOrientation(body, [1, 0, 0], [0, 0, 0, 1])  # a pose: not logged
    client.stepSimulation()
    client.removeBody(body)
    client.disconnect()
    assert [s[0] for s in seen] == ["createVisualShape", "createMultiBody", "removeBody"]
    assert seen[0][1]["radius"] == 0.1 and seen[0][2] == vis and seen[1][2] == body
    assert {"loadURDF", "loadTexture", "changeVisualShape"} <= SCENE_CALLS


def test_the_mirror_frame_is_the_worlds_own_across_resets_and_a_hidden_object(mirrored):
    world, mirror, messages = mirrored
    for obj, background, approach, seed in (("banana", "desk", "angulated", 1),
                                            ("red_bottle", "open_lab", "lateral", 3)):
        world.reset(obj, background, approach, seed=seed)
        world.set_wrist_angle(0.6)
        mirrored_rgb = frame_of(mirror)
        assert np.array_equal(mirrored_rgb, world.camera_rgb()), (obj, background)
    world.hide_object()
    assert np.array_equal(frame_of(mirror), world.camera_rgb())
    assert mirror.failed is None and messages == []


def test_a_frame_shows_the_state_of_its_request_while_the_physics_goes_on():
    runner = SimRunner(renderer="tiny", real_time_factor=0.0, render_thread=True, state_rate=60.0)
    try:
        runner.reset_scene("banana", "beige", "top", yaw=0.5, seed=0)
        states = []
        runner.on_state = lambda: states.append(runner.sim_time)
        got, done = {}, threading.Event()
        before = runner.world.camera_rgb()
        assert runner.render_frame(lambda rgb: (got.setdefault("rgb", rgb), done.set()))
        runner.command_velocity([0, 0, 0, 0, 0, 0.8])  # turn the wrist after the request
        runner.world.step(60)
        assert len(states) >= 10, "the state hook did not run"
        assert done.wait(WAIT)
        assert np.array_equal(got["rgb"], before), "the frame is not the state it was asked in"
        assert not np.array_equal(runner.world.camera_rgb(), before), "the wrist did not turn"
        assert runner.mirror.failed is None and runner.mirror.renders == 1
        assert runner.render_frame(lambda rgb: (got.__setitem__("rgb", rgb), done.set()))
    finally:
        runner.mirror.close()
        runner.world.close()
    assert runner.mirror._proc.returncode == 0, "the render process did not end cleanly"


def test_a_mirror_out_of_step_stops_and_frames_render_on_the_caller_again():
    messages = []
    runner = SimRunner(renderer="tiny", real_time_factor=0.0, render_thread=True,
                       log=messages.append)
    try:
        runner.reset_scene("banana", "beige", "top", yaw=0.5, seed=0)
        stopped = threading.Event()
        runner.mirror.log = lambda text: (messages.append(text), stopped.set())
        # A logged call whose recorded id the replay cannot give: the mirror is out of step.
        runner.mirror._record("createVisualShape", (p.GEOM_SPHERE,), {"radius": 0.05}, 10 ** 6)
        assert stopped.wait(WAIT)
        assert isinstance(runner.mirror.failed, RuntimeError)
        assert "gave id" in messages[-1] and "simulation thread" in messages[-1]
        got = []
        assert runner.render_frame(got.append)  # at once, on this thread
        assert len(got) == 1 and np.array_equal(got[0], runner.world.camera_rgb())
    finally:
        runner.mirror.close()
        runner.world.close()


def test_lockstep_renders_on_the_simulation_thread():
    runner = SimRunner(renderer="tiny", lockstep=True, render_thread=True)
    try:
        assert runner.mirror is None
    finally:
        runner.world.close()
