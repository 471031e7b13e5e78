"""One worker, two worker processes and Ray's local mode write the same records
(fastorient.eval.parallel); a chunk is skipped once all its trials are in the store."""
import importlib.util

import pytest

from fastorient.eval.grasp_test import GraspChunk
from fastorient.eval.main_eval import MainChunk
from fastorient.eval.parallel import close_world, pending, run_tasks
from fastorient.eval.store import TrialStore

TASKS = [MainChunk("beige_top", "banana", (0,)), MainChunk("dark_top_lateral", "can", (3,)),
         GraspChunk("paper_method", "orange", "white", "top", (0,))]


def results(path):
    return sorted(({k: v for k, v in r.items() if k not in ("wall_time_s", "cpu_time_s")} for r in TrialStore(path).records()),
                  key=lambda r: r["trial_id"])


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    path = tmp_path_factory.mktemp("one") / "trials.jsonl"
    store = TrialStore(path)
    assert run_tasks(TASKS, store, workers=1, progress=False) == 6
    yield path
    close_world()


def test_every_trial_once_with_its_id(one_worker):
    ids = [r["trial_id"] for r in TrialStore(one_worker).records()]
    assert len(ids) == len(set(ids)) == 6
    assert set(ids) == {tid for t in TASKS for tid in t.trial_ids()}


def test_a_finished_chunk_is_not_run_again(one_worker):
    store = TrialStore(one_worker)
    assert pending(TASKS, store.done) == []
    assert run_tasks(TASKS, store, workers=2, progress=False) == 0


def test_two_workers_give_the_same_records(one_worker, tmp_path):
    store = TrialStore(tmp_path / "trials.jsonl")
    assert run_tasks(TASKS, store, workers=2, progress=False) == 6
    assert results(tmp_path / "trials.jsonl") == results(one_worker)


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray is an optional extra")
def test_ray_local_mode_gives_the_same_records(one_worker, tmp_path):
    store = TrialStore(tmp_path / "trials.jsonl")
    assert run_tasks(TASKS, store, ray_address="local", progress=False) == 6
    assert results(tmp_path / "trials.jsonl") == results(one_worker)
