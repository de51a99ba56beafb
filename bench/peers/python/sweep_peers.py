#!/usr/bin/env python3
"""Peer benchmark for issue 3: the figure-4 brute-force sweep with SciPy's solve_ivp and events.

The figure-4 sweep of Knudsen, Feldberg & True (1992) (`hunting sweep --speed 10.0:10.7
--points 1400 --transient 1000 --record 300 --direction up`): for each speed V, in increasing
order, start from the state the previous speed ended on (follow mode), integrate a 1000 s
transient, then record 300 maxima of x1 on the Poincare section x2 = 0 crossed from x2 > 0 to
x2 < 0. Here that is written the way a SciPy user would write it:

    transient:  solve_ivp(f, (0, 1000), x, method="DOP853", rtol, atol)
    recording:  solve_ivp(f, (0, 2000), x, method="DOP853", rtol, atol, events=section)
                with section(t, x) = x[1], section.direction = -1, section.terminal = 300
                (stop at the 300th crossing; SciPy locates each on the dense output)

DOP853 at rtol 1e-7 and atol 1e-12, hunting's sweep tolerances (RK45, the default, is a poor
choice at these tolerances; LSODA is slower here, see docs/benchmarks.md, issue 2). The vector
field is `make_rhs` of wheelset_peers.py (eqs (1)-(14), table 1), not duplicated here.

SciPy takes about a second per speed, so the sweep runs over a subset of --speeds speeds spread
evenly over 10.0-10.7 (default 15) and reports the CPU time per speed (time.process_time), to be
scaled to 1400 speeds. `--check` instead runs V = 10.4 and 10.65 from x0 = (1e-3, 0, 0, 0)
(the default x0 of `hunting section`) and writes the 300 maxima, for the equal-work check
against `hunting section --speed V --points 300 --transient 1000 --rtol 1e-7 --parts max`.

Usage:  python3 bench/peers/python/sweep_peers.py [--speeds 15] [--out sweep_scipy.csv]
        python3 bench/peers/python/sweep_peers.py --check --out check_scipy.csv
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_ivp

from wheelset_peers import make_rhs

X0 = [1e-3, 0.0, 0.0, 0.0]


def section(t, x):
    """The Poincare section x2 = 0 (maxima of x1: x2 falls through 0)."""
    return x[1]


def speed_run(v, x, transient, record, rtol, atol):
    """One speed: transient, then `record` maxima; returns (maxima x1, end state, counts)."""
    f = make_rhs(v)
    a = solve_ivp(f, (0.0, transient), x, method="DOP853", rtol=rtol, atol=atol)
    if a.status != 0:
        raise RuntimeError(f"V = {v}: transient: {a.message}")
    sec = section
    sec.direction = -1.0
    sec.terminal = record
    # 2000 s holds 300 returns of the hunting motion (period about 1.64 s) with room to spare.
    b = solve_ivp(
        f, (0.0, 2000.0), a.y[:, -1], method="DOP853", rtol=rtol, atol=atol, events=sec
    )
    if b.status < 0:
        raise RuntimeError(f"V = {v}: recording: {b.message}")
    ye = b.y_events[0]
    end = ye[-1] if len(ye) else b.y[:, -1]
    counts = dict(steps=len(a.t) - 1 + len(b.t) - 1, rhs=int(a.nfev + b.nfev))
    return ye[:, 0].copy() if len(ye) else np.zeros(0), np.array(end), counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--speeds", type=int, default=15, help="speeds of the subset (>= 2)")
    ap.add_argument("--start", type=float, default=10.0)
    ap.add_argument("--end", type=float, default=10.7)
    ap.add_argument("--transient", type=float, default=1000.0)
    ap.add_argument("--record", type=int, default=300)
    ap.add_argument("--rtol", type=float, default=1e-7)
    ap.add_argument("--atol", type=float, default=1e-12)
    ap.add_argument("--check", action="store_true", help="V = 10.4 and 10.65 from x0 instead")
    ap.add_argument("--out", default=None, help="CSV speed,return,x1 of the recorded maxima")
    ap.add_argument("--json-out", default=None, help="summary as JSON")
    args = ap.parse_args()
    if args.speeds < 2 and not args.check:
        ap.error("--speeds must be at least 2")
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}")

    if args.check:
        speeds = [10.4, 10.65]
    else:
        n = args.speeds
        speeds = [args.start + (args.end - args.start) * i / (n - 1) for i in range(n)]
        speeds[-1] = args.end
    rows = []
    cpu = []
    steps = rhs = 0
    x = np.array(X0)
    wall0 = time.perf_counter()
    for v in speeds:
        if args.check:
            x = np.array(X0)
        c0 = time.process_time()
        maxima, x, counts = speed_run(v, x, args.transient, args.record, args.rtol, args.atol)
        cpu.append(time.process_time() - c0)
        steps += counts["steps"]
        rhs += counts["rhs"]
        rows.extend((v, k, m) for k, m in enumerate(maxima))
        print(f"V = {v:.6f}: {len(maxima)} maxima, {cpu[-1]:.2f} s CPU", file=sys.stderr)
    wall = time.perf_counter() - wall0
    total = sum(cpu)
    summary = dict(
        peer="scipy solve_ivp DOP853 + events",
        speeds=len(speeds),
        rtol=args.rtol,
        atol=args.atol,
        transient=args.transient,
        record=args.record,
        cpu_s=total,
        wall_s=wall,
        cpu_per_speed_ms=1e3 * total / len(speeds),
        cpu_per_speed_median_ms=1e3 * statistics.median(cpu),
        steps=steps,
        rhs=rhs,
        scaled_1400_cpu_s=total / len(speeds) * 1400,
    )
    print(json.dumps(summary, indent=1))
    if args.out:
        with open(args.out, "w") as fh:
            fh.write("speed,return,x1\n")
            for v, k, m in rows:
                fh.write(f"{float(v)!r},{k},{float(m)!r}\n")
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump(summary, fh, indent=1)


if __name__ == "__main__":
    main()
