"""The GIL is released while a run simulates: another Python thread keeps running."""

import sys
import threading
import time

import ppctl


def test_another_thread_runs_while_a_simulation_runs(paper):
    # With a switch interval of 100 s the interpreter never takes the GIL from a thread that
    # holds it: the counter below can only advance while the main thread has given the GIL
    # up itself. It gives it up on each of the counter's `sleep(0)` calls, so the counter
    # moves when the main thread is blocked — and during `ppctl.run` only if the run releases
    # the GIL; with the GIL held for the run it could not move at all.
    count = 0
    stop = threading.Event()

    def counter():
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0)  # gives the GIL up

    old = sys.getswitchinterval()
    sys.setswitchinterval(100.0)
    worker = threading.Thread(target=counter)
    try:
        worker.start()
        before = count
        run = ppctl.run(paper, set={"simulation.duration": 60.0})
        during = count - before
    finally:
        stop.set()
        sys.setswitchinterval(old)
        worker.join()
    assert run.outcome == "kept"
    assert during >= 1000, f"the counter advanced {during} times during the run"


def test_two_threads_run_two_simulations_with_the_results_of_one(paper):
    results = {}

    def go(ts):
        results[ts] = ppctl.run(paper, set={"controller.ts": ts, "simulation.duration": 10.0})

    threads = [threading.Thread(target=go, args=(ts,)) for ts in (3.0, 15.0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for ts in (3.0, 15.0):
        alone = ppctl.run(paper, set={"controller.ts": ts, "simulation.duration": 10.0})
        assert (results[ts].e == alone.e).all()
