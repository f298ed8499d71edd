import io
import sys
import time

import pytest

from bendmap.errors import DataError, MissingDependencyError
from bendmap.studies.engine import (
    MAX_CHUNK,
    WORKER_MMAP_THRESHOLD_B,
    ProgressBar,
    chunks_of,
    client_for,
    map_rows,
    worker_environ,
)


def _square(i, offset):
    return i * i + offset


def test_unreachable_scheduler_fails_within_seconds():
    t0 = time.monotonic()
    with pytest.raises(DataError, match=r"cannot reach the Dask scheduler at tcp://127.0.0.1:9 "
                       r"within 2 s"):
        with client_for("tcp://127.0.0.1:9", timeout_s=2.0):
            pass
    assert time.monotonic() - t0 < 30  # a bound on a hang, not a speed claim


def test_scheduler_must_be_an_address():
    with pytest.raises(DataError, match=r"--scheduler must be an address like tcp://HOST:8786"):
        with client_for("localhost"):
            pass


def test_missing_extra_names_the_install_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'bendmap\[dask\]'"):
        with client_for(None):
            pass


def test_map_rows_on_a_local_cluster_hands_every_row_over_once():
    got = []
    out = io.StringIO()
    with client_for(None, workers=2, processes=False) as client:
        map_rows(client, _square, [3, 1, 2], 10, on_row=got.append,
                 progress=ProgressBar(3, "items", stream=out))
    assert sorted(got) == [11, 14, 19]
    assert "3/3 items" in out.getvalue()


def _squares(chunk, offset):
    return [i * i + offset for i in chunk]


def test_chunks_are_consecutive_about_two_per_worker_and_capped():
    assert chunks_of(list(range(12)), 2) == [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11]]
    assert chunks_of([5, 7], 4) == [[5], [7]]
    big = chunks_of(list(range(1000)), 2)
    assert max(map(len, big)) == MAX_CHUNK and sum(big, []) == list(range(1000))


def test_batched_map_rows_hands_every_row_of_every_chunk_over_once():
    got = []
    with client_for(None, workers=2, processes=False) as client:
        map_rows(client, _squares, [3, 1, 2, 5, 4], 10, on_row=got.append, batched=True)
    assert sorted(got) == [11, 14, 19, 26, 35]


def test_worker_environ_adds_the_mmap_threshold_and_keeps_dask_s_settings():
    dask_own = {"MALLOC_TRIM_THRESHOLD_": 65536, "OMP_NUM_THREADS": 1}
    assert worker_environ(dask_own) == {**dask_own, "MALLOC_MMAP_THRESHOLD_": WORKER_MMAP_THRESHOLD_B}
    assert worker_environ({"MALLOC_MMAP_THRESHOLD_": 1 << 20})["MALLOC_MMAP_THRESHOLD_"] == 1 << 20


def _environ(_i, names):
    import os

    return [os.environ.get(n) for n in names]


def test_local_cluster_workers_are_spawned_with_the_mmap_threshold(monkeypatch):
    import os

    import dask

    monkeypatch.delenv("MALLOC_MMAP_THRESHOLD_", raising=False)
    monkeypatch.setenv("BENDMAP_TEST_CALLER_SET", "1")  # a variable the Nanny does not own
    names = ["MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "OPENBLAS_NUM_THREADS"]
    got = []
    before = dict(os.environ)
    with client_for(None, workers=1, processes=True) as client:
        assert dict(os.environ) == before  # put back as soon as the cluster is up
        map_rows(client, _environ, [0], names, on_row=got.append)
    assert dict(os.environ) == before  # the Nanny's settings do not leak into the caller
    dask_own = dask.config.get("distributed.nanny.pre-spawn-environ")
    assert got == [[str(WORKER_MMAP_THRESHOLD_B), str(dask_own["MALLOC_TRIM_THRESHOLD_"]), "1"]]
    assert "MALLOC_MMAP_THRESHOLD_" not in dask_own  # the setting is scoped to the cluster


def _config(_i, names):
    import dask

    return [dask.config.get(n) for n in names]


def test_local_cluster_runs_without_the_profiler_and_with_slow_monitors():
    import dask

    from bendmap.studies.engine import LOCAL_CLUSTER_CONFIG

    names = list(LOCAL_CLUSTER_CONFIG)
    got = []
    with client_for(None, workers=1, processes=True) as client:
        map_rows(client, _config, [0], names, on_row=got.append)
    assert got == [[LOCAL_CLUSTER_CONFIG[n] for n in names]]  # the worker process's config
    assert dask.config.get("distributed.worker.profile.enabled") is True  # scoped to the cluster
    assert [dask.config.get(n) for n in names] != got[0]
