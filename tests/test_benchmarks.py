"""The benchmarks' own arithmetic (no compilation): the training profile's trace summary."""

import gzip
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from benchmarks import train_profile  # noqa: E402


def _write_trace(root, events):
    d = os.path.join(root, "plugins", "profile", "2026_12_13_00_00_00")
    os.makedirs(d)
    with gzip.open(os.path.join(d, "host.trace.json.gz"), "wt") as f:
        json.dump({"traceEvents": events}, f)


def test_trace_summary_reads_the_busiest_gpu_stream(tmp_path):
    meta = [{"ph": "M", "pid": 1, "name": "process_name", "args": {"name": "/host:CPU"}},
            {"ph": "M", "pid": 2, "name": "process_name", "args": {"name": "/device:GPU:0"}},
            {"ph": "M", "pid": 1, "tid": 10, "name": "thread_name", "args": {"name": "python"}},
            {"ph": "M", "pid": 2, "tid": 7, "name": "thread_name", "args": {"name": "Stream #7(Compute)"}},
            {"ph": "M", "pid": 2, "tid": 8, "name": "thread_name", "args": {"name": "Stream #8(MemcpyH2D)"}}]
    kernels = [("gemm", 0, 30), ("loop_fusion", 40, 5), ("gemm", 50, 30), ("loop_fusion", 90, 10)]
    events = meta + [{"ph": "X", "pid": 2, "tid": 7, "ts": ts, "dur": dur, "name": n} for n, ts, dur in kernels]
    events += [{"ph": "X", "pid": 2, "tid": 8, "ts": 0, "dur": 1, "name": "copy"}]
    # A host thread has more events than any GPU stream: it must not be the one read.
    events += [{"ph": "M", "pid": 1, "tid": 11, "name": "thread_name", "args": {"name": "tf_XLAEigen"}}]
    events += [{"ph": "X", "pid": 1, "tid": 11, "ts": 10 * i, "dur": 5, "name": "host work"} for i in range(9)]
    events += [{"ph": "X", "pid": 1, "tid": 10, "ts": 0, "dur": 500, "name": "PjitFunction(chunk)"}]
    _write_trace(tmp_path, events)
    r = train_profile.summarize_trace(str(tmp_path), top=5)
    assert r["stream"] == "/device:GPU:0 / Stream #7(Compute)"
    assert r["kernels"] == 4 and r["busy_ms"] * 1e3 == 75 and r["span_ms"] * 1e3 == 100
    assert abs(r["idle_share"] - 0.25) < 1e-9
    assert [(k["name"], k["calls"], round(k["total_ms"] * 1e3)) for k in r["top"]] == [("gemm", 2, 60),
                                                                                        ("loop_fusion", 2, 15)]


def test_trace_summary_counts_nested_cpu_events_once(tmp_path):
    meta = [{"ph": "M", "pid": 1, "name": "process_name", "args": {"name": "/host:CPU"}},
            {"ph": "M", "pid": 1, "tid": 3, "name": "thread_name", "args": {"name": "XLAEigen"}}]
    nested = [("while", 0, 100), ("fusion.1", 10, 20), ("fusion.2", 40, 20), ("fusion.3", 120, 10)]
    _write_trace(tmp_path, meta + [{"ph": "X", "pid": 1, "tid": 3, "ts": ts, "dur": d, "name": n} for n, ts, d in nested])
    r = train_profile.summarize_trace(str(tmp_path), top=5)
    assert [k["name"] for k in r["top"]] == ["fusion.1", "fusion.2", "fusion.3"]  # the enclosing loop is dropped
    assert r["busy_ms"] * 1e3 == 50 and r["span_ms"] * 1e3 == 120
    assert train_profile._union_us([(0, 10), (5, 20), (30, 40)]) == 30


def test_trace_summary_without_a_trace(tmp_path):
    assert "no *.trace.json.gz" in train_profile.summarize_trace(str(tmp_path), top=5)["error"]
