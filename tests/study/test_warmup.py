"""The background compilation of a first run (wearsim.study.warmup).

Oracle: the process rules of the operating system. Only a process's parent can join it; a
worker forked from the run (``run.workers``) inherits the list of compilations under way and
must wait for them without joining (the network run of a fresh installation stopped with
"can only join a child process").
"""

from __future__ import annotations

import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import pytest

from wearsim.study import warmup

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="the warm-up forks, on Linux only")


def _slow_compile(case) -> None:
    time.sleep(0.5)


def _wait_in_worker() -> float:
    start = time.perf_counter()
    warmup.wait_for_kernels()
    return time.perf_counter() - start


def test_a_forked_worker_waits_for_the_compilation_without_joining(monkeypatch):
    monkeypatch.setattr(warmup, "kernels_cached", lambda case=None: False)
    monkeypatch.setattr(warmup, "_compile_dynamics", _slow_compile)
    monkeypatch.setattr(warmup, "_pending", [])
    assert warmup.compile_in_background(case=None)
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as pool:
        waited = pool.submit(_wait_in_worker).result(timeout=60)
    assert 0.0 <= waited < 30.0
    warmup.wait_for_kernels()  # the parent joins it
    assert warmup._pending == []
