"""trials.jsonl: append-only, resumable after a kill, no id twice (fastorient.eval.store)."""
import json

from fastorient.eval.store import TrialStore


def rec(i, **kw):
    return dict({"trial_id": f"t{i:03d}", "value": i}, **kw)


def test_append_then_reopen_knows_what_is_done(tmp_path):
    path = tmp_path / "out" / "trials.jsonl"
    store = TrialStore(path)
    assert store.append([rec(1), rec(2)]) == 2
    again = TrialStore(path)
    assert again.done == {"t001", "t002"}
    assert [r["value"] for r in again.records()] == [1, 2]


def test_an_id_already_there_is_not_written_again(tmp_path):
    store = TrialStore(tmp_path / "trials.jsonl")
    store.append([rec(1)])
    assert store.append([rec(1, value=99), rec(2)]) == 1
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert [json.loads(x)["trial_id"] for x in lines] == ["t001", "t002"]
    assert json.loads(lines[0])["value"] == 1


def test_a_line_left_half_written_by_a_kill_is_cut(tmp_path):
    path = tmp_path / "trials.jsonl"
    TrialStore(path).append([rec(1), rec(2)])
    with path.open("a") as fh:
        fh.write('{"trial_id": "t003", "val')          # killed in the middle of a write
    store = TrialStore(path)
    assert store.repaired > 0
    assert store.done == {"t001", "t002"}
    store.append([rec(3)])
    assert [r["trial_id"] for r in TrialStore(path).records()] == ["t001", "t002", "t003"]


def test_an_unreadable_last_line_with_a_newline_is_cut_too(tmp_path):
    path = tmp_path / "trials.jsonl"
    TrialStore(path).append([rec(1)])
    with path.open("a") as fh:
        fh.write('{"trial_id": "t002", \n')
    assert TrialStore(path).done == {"t001"}
    assert path.read_text().count("\n") == 1
