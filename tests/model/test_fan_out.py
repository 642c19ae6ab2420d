"""``hsi_model.fan_out``: the same outcomes, in input order, serially and on a local Dask
cluster; bad data reported per item while the others finish; bugs raised, naming the item;
clear errors for a bad scheduler address or arguments."""
from __future__ import annotations

import operator
import socket
import sys
import time
from functools import partial

import numpy as np
import pytest

from hsi_acquisition.errors import require_positive
from hsi_model.fan_out import ClusterError, Outcome, fan_out
from hsi_model.forces import fourier_walking_force

T = np.arange(0.0, 4.0, 0.002)
#: A numerical item function workers can import: the thesis' Fourier walking force.
WALK = partial(fourier_walking_force, T, 700.0)


def test_serial_path_needs_no_dask():
    """n_workers=1 runs in this process; outcomes keep the input order and carry the
    errors of bad items (a negative mass here) without stopping the good ones."""
    masses = [70.0, -1.0, 85.0, 0.0, 60.0]
    outcomes = fan_out(partial(require_positive, "subject.mass_kg"), masses, n_workers=1,
                       progress=False)
    assert [o.index for o in outcomes] == list(range(5))
    assert [o.value for o in outcomes if o.ok] == [70.0, 85.0, 60.0]
    bad = [o for o in outcomes if not o.ok]
    assert [o.key for o in bad] == ["-1.0", "0.0"]
    assert all("subject.mass_kg must be > 0" in o.error for o in bad)
    assert fan_out(WALK, [], n_workers=1) == []


def test_local_cluster_gives_the_serial_outcomes_in_order(capsys):
    """Two local worker processes: every value equals the serial one exactly (the same
    function on the same inputs), in input order, with per-item errors; progress on stderr."""
    pacings = [1.6, 1.75, 1.9, "fast", 2.05, 2.2, -1.0, 2.35]
    keys = [f"p{i}" for i in range(len(pacings))]

    serial = fan_out(partial(_walk_or_bad_data, WALK), pacings, n_workers=1, keys=keys,
                     progress=False)
    start = time.perf_counter()
    parallel = fan_out(partial(_walk_or_bad_data, WALK), pacings, n_workers=2, keys=keys,
                       label="walking forces")
    print(f"\n8 items on a 2-worker local cluster: {time.perf_counter() - start:.1f} s "
          "(cluster start-up included)", file=sys.__stdout__)
    assert [o.key for o in parallel] == keys and [o.index for o in parallel] == list(range(8))
    for s, p in zip(serial, parallel):
        assert s.ok == p.ok and s.error == p.error
        if s.ok:
            assert np.array_equal(s.value, p.value)
    assert [o.key for o in parallel if not o.ok] == ["p3", "p6"]
    assert "walking forces" in capsys.readouterr().err


def test_local_workers_keep_the_adaptive_malloc_but_single_threaded_maths(monkeypatch):
    """The local cluster's workers get dask's environment (one BLAS/OpenMP thread each)
    but not its MALLOC_TRIM_THRESHOLD_, which turns glibc's adaptive mmap threshold off
    (10x the page faults of the same analysis in one process)."""
    import os
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)
    outcomes = fan_out(os.getenv, ["MALLOC_TRIM_THRESHOLD_", "OMP_NUM_THREADS"], n_workers=2,
                       progress=False)
    assert [o.value for o in outcomes] == [None, "1"]


def _walk_or_bad_data(walk, pacing):
    """Bad items as a campaign meets them: a value that is not a number, a negative one."""
    return walk(require_positive("pacing_hz", pacing, "Hz"))


def test_a_bug_is_raised_naming_the_item():
    """An exception that is not bad data (ZeroDivisionError) is raised in the caller, on
    the serial path and from a worker, with the item's key in a note."""
    with pytest.raises(ZeroDivisionError) as info:
        fan_out(partial(operator.truediv, 1.0), [2.0, 0.0], n_workers=1, progress=False)
    assert "fan_out: raised by item 0.0" in info.value.__notes__
    with pytest.raises(ZeroDivisionError) as info:
        fan_out(partial(operator.truediv, 1.0), [2.0, 0.0, 4.0], n_workers=2, retries=0,
                keys=["a", "zero", "b"], progress=False)
    assert any("item zero" in note for note in getattr(info.value, "__notes__", []))


def test_bad_arguments_and_unreachable_scheduler_are_one_clear_error():
    with pytest.raises(ClusterError, match="tcp://HOST:PORT"):
        fan_out(WALK, [1.8], scheduler="localhost:8786")
    with pytest.raises(ValueError, match="one key per item"):
        fan_out(WALK, [1.8, 1.9], keys=["only-one"])
    with pytest.raises(ValueError, match="n_workers"):
        fan_out(WALK, [1.8], n_workers=0)
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(ClusterError, match=f"127.0.0.1:{port}.*dask scheduler"):
        fan_out(WALK, [1.8], scheduler=f"tcp://127.0.0.1:{port}", progress=False)


def test_outcome_reports_ok():
    assert Outcome(0, "a", value=1).ok and not Outcome(1, "b", error="bad").ok


def test_a_cluster_without_workers_is_one_clear_error(monkeypatch):
    """A running scheduler with no worker: a ClusterError after the wait, not a hang."""
    from distributed import LocalCluster

    import hsi_model.fan_out as engine
    monkeypatch.setattr(engine, "WORKER_WAIT_S", 1.0)
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                      scheduler_port=0,
                      dashboard_address=None) as empty:
        with pytest.raises(ClusterError, match="no worker joined"):
            fan_out(WALK, [1.8, 1.9], scheduler=empty.scheduler_address, progress=False)
