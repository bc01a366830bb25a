"""Ctrl-C stops a long build or render (envquad-py src/run.rs).

The builds and the render here would run for minutes; the tests check that they stop, well
before that, and leave nothing behind. How fast is a figure, not an assert (the machine may be
shared): the stop comes within one step of the call (an insertion, a Lloyd iteration, a row)
plus the 25 ms poll; docs/PYTHON.md quotes measured latencies."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import envquad


@pytest.fixture(autouse=True)
def sigint_raises():
    """Ctrl-C raises KeyboardInterrupt during each test. A shell starts a background job with
    SIGINT ignored, and Python then leaves it ignored (CI may run the tests so): these tests
    send themselves SIGINT, so they install Python's default handler and restore the old one."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def big_sky():
    rng = np.random.default_rng(3)
    return envquad.EnvMap.from_array(rng.random((512, 1024, 3), dtype=np.float32))


def interrupt_after(seconds):
    """Sends SIGINT to this process after `seconds`; returns the time it was sent."""
    sent = {}

    def fire():
        sent["t"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    threading.Timer(seconds, fire).start()
    return sent


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(), reason="signals reach the main thread only")
def test_ctrl_c_stops_a_build(tmp_path):
    m = big_sky()
    out = tmp_path / "rule.json"
    sent = interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt):
        # Thousands of lights on a 1k map: tens of seconds if not stopped.
        envquad.build(m, n=20000, method="lloyd", max_iterations=1000).save(out)
    stopped = time.perf_counter()
    assert "t" in sent, "the build ended before the signal"
    assert stopped - sent["t"] < 20, f"stopped {stopped - sent['t']:.3f} s after Ctrl-C"
    assert not out.exists()


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(), reason="signals reach the main thread only")
def test_ctrl_c_stops_an_incremental_build():
    m = big_sky()
    sent = interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt):
        envquad.build(m, n=30000)
    assert time.perf_counter() - sent["t"] < 20


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(), reason="signals reach the main thread only")
def test_ctrl_c_stops_a_render(shared):
    mesh = shared("meshes/bunny.ply")
    m = envquad.EnvMap.from_array(np.ones((64, 128, 3), np.float32))
    sent = interrupt_after(0.5)
    with pytest.raises(KeyboardInterrupt):
        # About a minute if not stopped (so a failure ends on its own).
        envquad.render(m, mesh, method="reference", width=960, height=540, spp=16)
    assert time.perf_counter() - sent["t"] < 20


def test_the_interpreter_still_works_after_an_interrupt():
    m = envquad.EnvMap.from_array(np.ones((32, 64, 3), np.float32))
    assert len(envquad.build(m, n=8)) == 8
