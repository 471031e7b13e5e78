"""trials.jsonl: the evaluation's append-only record, one JSON line per trial, resumable.

Every line has a unique ``trial_id``. Results are appended (a chunk's lines in one write, then
flushed and synced) as they come, so a killed run loses at most the chunks that were running.
Opening the file again (:class:`TrialStore`) cuts a last line the kill left half written, reads
the ids that are done, and the run goes on with the rest: no trial is lost or written twice
(:meth:`TrialStore.append` drops an id it already has, e.g. the finished part of a chunk that is
run again after a kill in the middle of its write).
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Iterable


class TrialStore:
    """The trials file of one output folder.

    Args:
        path: the ``trials.jsonl`` path (created with its folder if missing).
    """

    def __init__(self, path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.repaired = self._repair()
        self.done: set[str] = set()
        for record in self.records():
            self.done.add(record["trial_id"])

    def _repair(self) -> int:
        """Cut an unfinished or unreadable last line; return the bytes cut."""
        if not self.path.exists():
            self.path.touch()
            return 0
        data = self.path.read_bytes()
        keep = data.rfind(b"\n") + 1          # everything up to the last newline
        lines = data[:keep].splitlines(keepends=True)
        while lines:
            try:
                json.loads(lines[-1])
                break
            except ValueError:
                keep -= len(lines.pop())
        if keep != len(data):
            with self.path.open("r+b") as fh:
                fh.truncate(keep)
        return len(data) - keep

    def records(self) -> list[dict]:
        """Every record, in file order (the first of any duplicated id)."""
        out, seen = [], set()
        with self.path.open() as fh:
            for line in fh:
                if not line.strip():
                    continue
                record = json.loads(line)
                if record["trial_id"] not in seen:
                    seen.add(record["trial_id"])
                    out.append(record)
        return out

    def append(self, records: Iterable[dict]) -> int:
        """Append the records whose id is new (one write, flushed to disk); return how many."""
        fresh = []
        for record in records:
            tid = record["trial_id"]
            if tid in self.done:
                continue
            self.done.add(tid)
            fresh.append(json.dumps(record, sort_keys=True) + "\n")
        if fresh:
            with self.path.open("a") as fh:
                fh.write("".join(fresh))
                fh.flush()
                os.fsync(fh.fileno())
        return len(fresh)


__all__ = ["TrialStore"]
