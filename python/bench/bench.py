"""Speed of the Python package against the command line on the same work, and the same sweep
through SciPy's solve_ivp (docs/benchmarks.md, section "Python").

    target/py-venv/bin/python python/bench/bench.py --cli target/release/hunting

Needs the package installed (tools/python-test.sh) and, for the SciPy part,
python/requirements-bench.txt. Prints a Markdown table; every time is the best of
``--repeat`` runs (wall clock, seconds), on the threads given.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np

import hunting


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def overhead(n=200_000):
    """Per-call cost [us] of a call that does nothing, natively and through the package."""
    native = min(timeit.repeat(hunting._native.noop, number=n, repeat=5)) / n * 1e6
    params = min(timeit.repeat(hunting._native.params, number=n // 20, repeat=5)) / (n // 20) * 1e6
    eigen = min(timeit.repeat(lambda: hunting.eigen(12.0), number=n // 100, repeat=5)) / (n // 100) * 1e6
    return native, params, eigen


def cli_sweep(cli, args, threads, repeat):
    """The sweep's own wall time as the CLI reports it, and the whole process."""
    out = os.path.join(tempfile.mkdtemp(), "sweep.csv")
    cmd = [cli, "sweep", *args, "--threads", str(threads), "--quiet", "--no-fsync",
           "--restart", "--out", out]
    walls, procs = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        procs.append(time.perf_counter() - t0)
        walls.append(float(re.search(r"in ([0-9.]+) s on", text).group(1)))
    return min(walls), min(procs)


def cli_simulate(cli, speed, duration, every, repeat):
    cmd = [cli, "simulate", "--speed", str(speed), "--duration", str(duration), "--every",
           str(every), "--json"]
    walls, procs = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        procs.append(time.perf_counter() - t0)
        walls.append(json.loads(text)["result"]["wall_time_s"])
    return min(walls), min(procs)


def scipy_sweep(speeds, transient, record, rtol, atol):
    """The sweep in fresh mode through solve_ivp (DOP853) with the library's vector field:
    at each speed, the transient, then the maxima of x1 at x2 = 0 (events, falling x2)."""
    from scipy.integrate import solve_ivp

    out = []
    for v in speeds:
        f = hunting.vector_field(v)
        rhs = lambda t, x: f.rhs(t, x)  # noqa: E731
        x0 = np.array([0.001, 0.0, 0.0, 0.0])
        r = solve_ivp(rhs, (0, transient), x0, method="DOP853", rtol=rtol, atol=atol)
        x = r.y[:, -1]
        ev = lambda t, x: x[1]  # noqa: E731
        ev.direction = -1
        maxima = []
        t, t_end = transient, transient + 10.0
        while len(maxima) < record:
            r = solve_ivp(rhs, (t, t_end), x, method="DOP853", rtol=rtol, atol=atol,
                          events=ev)
            maxima.extend(r.y_events[0][:, 0].tolist())
            t, x, t_end = r.t[-1], r.y[:, -1], r.t[-1] + 10.0
        out.append(maxima[:record])
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default="target/release/hunting")
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--transient", type=float, default=1000.0)
    ap.add_argument("--record", type=int, default=300)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scipy-speeds", type=int, default=2)
    a = ap.parse_args()

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}, hunting {hunting.__version__}")
    print(f"command: {' '.join(sys.argv)}\n")
    print("| what | Python [s] | CLI [s] | ratio |")
    print("|---|---|---|---|")

    sw = ["--speed", "10.0:10.7", "--points", str(a.points), "--transient", str(a.transient),
          "--record", str(a.record), "--direction", "both"]
    py = best(lambda: hunting.sweep((10.0, 10.7), a.points, transient=a.transient,
                                    record=a.record, direction="both", threads=a.threads,
                                    progress=False), a.repeat)
    wall, proc = cli_sweep(a.cli, sw, a.threads, a.repeat)
    print(f"| sweep 10.0:10.7, {a.points} points x 2 directions, transient {a.transient:g} s, "
          f"{a.record} maxima, {a.threads} threads (CLI: its reported sweep wall / whole process) "
          f"| {py:.3f} | {wall:.3f} / {proc:.3f} | {py / wall:.3f} |")

    dur = 2000.0
    py = best(lambda: hunting.simulate(12.0, dur, every=0.01), a.repeat)
    wall, proc = cli_simulate(a.cli, 12.0, dur, 0.01, a.repeat)
    print(f"| simulate V = 12 m/s, {dur:g} s, samples every 0.01 s (Python: the whole call with "
          f"the arrays; CLI: its integration wall / whole process without --out) "
          f"| {py:.3f} | {wall:.3f} / {proc:.3f} | {py / wall:.3f} |")

    native, params, eigen = overhead()
    print(f"\ncall overhead: hunting._native.noop() {native:.3f} us, "
          f"hunting._native.params() {params:.2f} us, hunting.eigen(12.0) {eigen:.2f} us")

    try:
        import scipy
    except ImportError:
        print("\nscipy not installed: pip install -r python/requirements-bench.txt")
        return
    speeds = np.linspace(10.0, 10.7, a.points)[: a.scipy_speeds]
    t0 = time.perf_counter()
    scipy_sweep(speeds, a.transient, a.record, 1e-8, 1e-12)
    sp = (time.perf_counter() - t0) / len(speeds)
    # A grid has at least two speeds: the per-speed time divides by those computed.
    grid = speeds if len(speeds) > 1 else np.array([speeds[0], speeds[0] + 1e-3])
    t0 = time.perf_counter()
    hunting.sweep(grid, mode="fresh", transient=a.transient, record=a.record, threads=1,
                  progress=False)
    hs = (time.perf_counter() - t0) / len(grid)
    print(f"\nscipy {scipy.__version__} solve_ivp DOP853 (rtol 1e-8, atol 1e-12, the library's "
          f"vector field as a Python callable, no kink location), fresh mode, one thread: "
          f"{sp:.2f} s per speed; hunting.sweep mode='fresh', threads=1: {hs:.4f} s per speed "
          f"(x{sp / hs:.0f})")


if __name__ == "__main__":
    main()
