"""The GIL is released while tracing: Python threads run beside a trace, and two threads tracing
at once get what each gets alone. Ctrl-C stops a long batch with KeyboardInterrupt."""
import textwrap
import threading

import numpy as np

import geotrace
from conftest import SPOT, interrupted_after


def test_python_runs_while_a_batch_traces():
    m = geotrace.Model.load(SPOT)
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        m.trace(np.arange(0, 800, 16), length=1.0, n_directions=10, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    ticks = 0
    while not done.is_set():  # holds the GIL whenever it runs: only a released GIL lets it
        ticks += 1
    t.join()
    # Measured: about 1e7 ticks per second of tracing (3.0e7 in a 2.2 s batch). With the GIL held
    # by the trace this loop could run only in the moments before the call enters C++.
    assert ticks > 100000


def test_two_threads_trace_at_once_like_one():
    m = geotrace.Model.load(SPOT)
    seeds = [np.arange(0, 400, 9), np.arange(401, 800, 9)]
    alone = [m.trace(s, length=1.0, n_directions=10, threads=1) for s in seeds]
    together = [None, None]

    def work(i):
        together[i] = m.trace(seeds[i], length=1.0, n_directions=10, threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.offsets, b.offsets)


def test_ctrl_c_stops_a_long_batch():
    script = textwrap.dedent("""
        import sys, time, geotrace
        m = geotrace.Model.load(sys.argv[1])
        print("ready", flush=True)
        t = time.monotonic()
        try:
            m.trace(list(range(829)), length=50.0, n_directions=360, threads=1)  # minutes of work
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted %.2f" % (time.monotonic() - t), flush=True)
    """)
    # stopped within a slab (~0.2 s of work) of the signal, not after the minutes of the batch
    assert interrupted_after(script, SPOT) < 10
