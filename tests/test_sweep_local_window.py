"""The local sweep backend's bound on chunks held in memory.

Oracle: counting. Ten chunks on two worker threads, the first one slow: chunks finish out of order and wait in
memory until the earlier ones are written; with at most ``WINDOW × workers`` = 4 chunks submitted and not written,
no more than 4 finished chunks are ever held unwritten (all ten were when every chunk was submitted at once),
and the chunks are written in order, each exactly once.
"""

import threading
import time

import h2loop.sweep.local as local


def test_finished_chunks_waiting_in_memory_stay_within_the_window(monkeypatch):
    lock = threading.Lock()
    state = {"waiting": 0, "most": 0}
    written = []

    def run_chunk(spec, chunk, ref):
        if chunk[0] == 0:
            time.sleep(0.5)
        with lock:
            state["waiting"] += 1
            state["most"] = max(state["most"], state["waiting"])
        return [{"status": "ok", "chunk": chunk[0]}]

    def write_part(out_dir, rows, tag):
        with lock:
            state["waiting"] -= 1
        written.append(rows[0]["chunk"])

    monkeypatch.setattr(local, "run_chunk", run_chunk)
    monkeypatch.setattr(local, "write_part", write_part)
    monkeypatch.setattr(local, "prepare", lambda base: None)
    monkeypatch.setattr(local, "sweep_fingerprint", lambda spec: "tag")

    class Spec:
        base = None

    statuses = list(local.run_local(Spec(), None, [[i] for i in range(10)], workers=2))
    assert written == list(range(10)) and statuses == [["ok"]] * 10
    assert state["most"] <= 4
