"""Long calls release the GIL, and Ctrl-C stops them with KeyboardInterrupt; a journalled
sweep stopped that way resumes."""

import _thread
import os
import signal
import threading
import time

import pytest

import hunting

# A sweep that takes minutes: it is always interrupted long before it ends.
LONG = dict(speeds=(10.0, 12.0), points=400, transient=1000.0, record=300, threads=1)


def test_a_second_thread_runs_during_a_sweep():
    # The second thread does pure-Python work once the sweep has started and then stops the
    # sweep with Ctrl-C: the sweep can only end early if that thread ran while it computed.
    seen, work = [], []

    def other():
        while not seen:
            time.sleep(0.01)
        for k in range(20000):
            work.append(k * k)
        _thread.interrupt_main()

    th = threading.Thread(target=other, daemon=True)
    th.start()
    with pytest.raises(KeyboardInterrupt):
        hunting.sweep(**LONG, progress=lambda d, n: seen.append(d))
    th.join()
    assert len(work) == 20000
    assert seen[-1] < LONG["points"]


def _interrupt_after_progress(send, seen):
    def go():
        while not seen:
            time.sleep(0.01)
        send()
    th = threading.Thread(target=go, daemon=True)
    th.start()
    return th


@pytest.mark.parametrize("send", [
    _thread.interrupt_main,
    lambda: signal.pthread_kill(threading.main_thread().ident, signal.SIGINT),
], ids=["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_sweep(send):
    seen = []
    th = _interrupt_after_progress(send, seen)
    with pytest.raises(KeyboardInterrupt):
        hunting.sweep(**LONG, progress=lambda d, n: seen.append((d, n, time.monotonic())))
    th.join()
    assert seen and seen[-1][0] < seen[-1][1]


def test_ctrl_c_leaves_a_journal_that_resumes(tmp_path):
    j = str(tmp_path / "long.journal")
    seen = []
    th = _interrupt_after_progress(_thread.interrupt_main, seen)
    # Long enough (seconds) that the interrupt, sent after the first progress report (the
    # ticker polls every 50 ms), arrives part way on a quiet machine too.
    args = dict(speeds=(10.0, 10.3), points=60, transient=2000.0, record=30, threads=1,
                chunk_len=0)
    with pytest.raises(KeyboardInterrupt):
        hunting.sweep(**args, journal=j, progress=lambda d, n: seen.append(d))
    th.join()
    assert os.path.exists(j)
    done = max(seen)
    resumed = hunting.sweep(**args, journal=j, progress=False)
    assert resumed.resumed >= done and resumed.computed + resumed.resumed == 60
    fresh = hunting.sweep(**args, progress=False)
    # Resuming gives the sweep computed in one go.
    assert (resumed.x == fresh.x).all()


def test_ctrl_c_stops_a_long_simulation():
    th = threading.Thread(target=lambda: (time.sleep(0.3), _thread.interrupt_main()),
                          daemon=True)
    th.start()
    with pytest.raises(KeyboardInterrupt):
        hunting.simulate(12.0, 1e6, every=1.0)
    th.join()
