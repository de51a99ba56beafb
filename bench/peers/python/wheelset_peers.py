#!/usr/bin/env python3
"""Peer benchmark: the Knudsen-Feldberg-True (1992) wheelset with SciPy and numbalsoda.

The vector field is written here from the paper, eqs (1)-(14) and table 1, independently of the
Rust code:

    xi_x = x2/V - x3,  xi_y = a x4/V + lambda x1/r0                        (1), (2)
    p = xi_x/Psi,  q = xi_y/Phi,  xi_R = sqrt(p^2 + q^2)                     (3)
    u = (G pi a_e b_e / muN) xi_R                                            (6)
    F_R = muN (u - u^2/3 + u^3/27) for u < 3,  muN for u >= 3                (7)
    F_x = p F_R/xi_R,  F_y = q F_R/xi_R                                      (4), (5)
    F_T(x) = k0 (x - delta) (x > delta), 0 (|x| <= delta), k0 (x + delta) (x < -delta)   (8)
    x1' = x2,  x2' = -2 (k1/m) x1 - (2/m) F_x - (1/m) F_T(x1)                (11), (12)
    x3' = x4,  x4' = -2 (k2 d1^2/I) x3 - 2 (a/I) F_y                         (13), (14)

F_R/xi_R is evaluated as C (1 - u/3 + u^2/27) with C = G pi a_e b_e for u < 3 (its limit C at
xi_R = 0, so no 0/0 at the trivial solution) and as muN/xi_R for u >= 3.

Runs (as in issue 2 / docs/benchmarks.md):
- V = 12 m/s, x0 = (1e-3, 0, 0, 0), 1000 s, rtol 1e-10, atol 1e-13: scipy solve_ivp DOP853 and
  LSODA, scipy odeint, numbalsoda dop853 (Hairer's Fortran DOP853) and lsoda (a C++ port of
  LSODA), the last two with a numba cfunc right-hand side;
- V = 0.2 m/s, 200 s, rtol 1e-8, atol 1e-11: the LSODA variants.
Each run reports the median CPU time (time.process_time: the machine may be shared, and the CPU
time does not count the time other processes hold the CPU) and wall time of --repeats runs, the step and RHS counts the solver
exposes, and the max-norm error of x(100 s) against the reference in reference.json (made by
`cargo run --release -p hunting-analysis --example bench_table -- --write-ref
bench/peers/reference.json`). A peer whose error at the nominal rtol is above hunting's (the
`targets` in reference.json) is also rerun at tighter tolerances (rtol and atol divided by
10^(1/2) per try) until it reaches that accuracy, so that the comparison is at equal accuracy.

Usage:  python3 bench/peers/python/wheelset_peers.py [--repeats 3] [--ref bench/peers/reference.json]
"""

import argparse
import json
import math
import os
import statistics
import sys
import time

import numba
import numbalsoda
import numpy as np
import scipy
from scipy.integrate import odeint, solve_ivp

# Table 1 (SI units).
M = 1022.0
INERTIA = 678.0
A = 0.716
D1 = 0.620
G = 808e6
A_E = 6.578e-3
B_E = 3.934e-3
DELTA = 9.1e-3
K0 = 14.60e6
K1 = 1.823e4
K2 = 0.0
PSI = 0.54219
PHI = 0.60252
R0 = 0.4572
LAMBDA = 0.05
MU_N = 10e3
C = G * math.pi * A_E * B_E
XI_SAT = 3.0 * MU_N / C

X0 = [1e-3, 0.0, 0.0, 0.0]
T_ERR = 100.0
FAST = dict(speed=12.0, duration=1000.0, rtol=1e-10, atol=1e-13)
SLOW = dict(speed=0.2, duration=200.0, rtol=1e-8, atol=1e-11)


def make_rhs(v):
    """The vector field at speed v as a plain Python function f(t, x) -> list."""

    def f(t, x):
        x1, x2, x3, x4 = x[0], x[1], x[2], x[3]
        p = (x2 / v - x3) / PSI
        q = (A * x4 / v + LAMBDA * x1 / R0) / PHI
        xi = math.sqrt(p * p + q * q)
        if xi < XI_SAT:
            u = C / MU_N * xi
            g = C * (1.0 - u / 3.0 + u * u / 27.0)
        else:
            g = MU_N / xi
        if x1 > DELTA:
            ft = K0 * (x1 - DELTA)
        elif x1 < -DELTA:
            ft = K0 * (x1 + DELTA)
        else:
            ft = 0.0
        return [
            x2,
            -2.0 * K1 / M * x1 - 2.0 / M * p * g - ft / M,
            x4,
            -2.0 * K2 * D1 * D1 / INERTIA * x3 - 2.0 * A / INERTIA * q * g,
        ]

    return f


@numba.cfunc(numbalsoda.lsoda_sig)
def rhs_cfunc(t, x, dx, data):
    """The same vector field for numbalsoda; data[0] = V, data[1] counts evaluations."""
    v = data[0]
    data[1] += 1.0
    x1 = x[0]
    x2 = x[1]
    x3 = x[2]
    x4 = x[3]
    p = (x2 / v - x3) / PSI
    q = (A * x4 / v + LAMBDA * x1 / R0) / PHI
    xi = math.sqrt(p * p + q * q)
    if xi < XI_SAT:
        u = C / MU_N * xi
        g = C * (1.0 - u / 3.0 + u * u / 27.0)
    else:
        g = MU_N / xi
    if x1 > DELTA:
        ft = K0 * (x1 - DELTA)
    elif x1 < -DELTA:
        ft = K0 * (x1 + DELTA)
    else:
        ft = 0.0
    dx[0] = x2
    dx[1] = -2.0 * K1 / M * x1 - 2.0 / M * p * g - ft / M
    dx[2] = x4
    dx[3] = -2.0 * K2 * D1 * D1 / INERTIA * x3 - 2.0 * A / INERTIA * q * g


RHS_PTR = rhs_cfunc.address


# Each runner integrates [0, duration] and returns (x(100 s), counts dict); counts that the
# solver does not expose are None.


def run_solve_ivp(method, case, rtol, atol, count):
    f = make_rhs(case["speed"])
    if count:
        # Counting run: every accepted step is kept (no t_eval), which solve_ivp exposes.
        sol = solve_ivp(f, (0.0, case["duration"]), X0, method=method, rtol=rtol, atol=atol)
        accepted = len(sol.t) - 1
        counts = dict(accepted=accepted, rhs=int(sol.nfev), jac=int(sol.njev))
        if method == "DOP853":
            # scipy's DOP853: 2 evaluations to start, 12 per attempted step (FSAL).
            counts["rejected"] = (sol.nfev - 2) // 12 - accepted
        return None, counts
    sol = solve_ivp(
        f,
        (0.0, case["duration"]),
        X0,
        method=method,
        rtol=rtol,
        atol=atol,
        t_eval=[T_ERR, case["duration"]],
    )
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol.y[:, 0].copy(), dict(rhs=int(sol.nfev), jac=int(sol.njev))


def run_odeint(case, rtol, atol, count):
    f = make_rhs(case["speed"])
    y, info = odeint(
        f,
        X0,
        [0.0, T_ERR, case["duration"]],
        rtol=rtol,
        atol=atol,
        mxstep=100_000_000,
        full_output=True,
        tfirst=True,
    )
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"odeint: {info['message']}")
    counts = dict(accepted=int(info["nst"][-1]), rhs=int(info["nfe"][-1]), jac=int(info["nje"][-1]))
    return y[1].copy(), counts


def run_numbalsoda(which, case, rtol, atol, count):
    data = np.array([case["speed"], 0.0])
    u0 = np.array(X0)
    t_eval = np.array([0.0, T_ERR, case["duration"]])
    solver = numbalsoda.dop853 if which == "dop853" else numbalsoda.lsoda
    usol, ok = solver(RHS_PTR, u0, t_eval, data=data, rtol=rtol, atol=atol, mxstep=100_000_000)
    if not ok:
        raise RuntimeError(f"numbalsoda {which} failed")
    return usol[1].copy(), dict(rhs=int(data[1]))


PEERS_FAST = [
    ("scipy solve_ivp DOP853", lambda c, r, a, n: run_solve_ivp("DOP853", c, r, a, n)),
    ("scipy solve_ivp LSODA", lambda c, r, a, n: run_solve_ivp("LSODA", c, r, a, n)),
    ("scipy odeint (LSODA)", run_odeint),
    ("numbalsoda dop853", lambda c, r, a, n: run_numbalsoda("dop853", c, r, a, n)),
    ("numbalsoda lsoda", lambda c, r, a, n: run_numbalsoda("lsoda", c, r, a, n)),
]
PEERS_SLOW = [
    ("scipy solve_ivp LSODA", PEERS_FAST[1][1]),
    ("scipy odeint (LSODA)", run_odeint),
    ("numbalsoda lsoda", PEERS_FAST[4][1]),
]


def max_err(x, xref):
    return max(abs(a - b) for a, b in zip(x, xref))


def measure(name, runner, case, rtol, atol, xref, repeats):
    """Times `repeats` runs; returns a result row (dict)."""
    times = []
    cpu_times = []
    x = None
    counts = {}
    n = repeats
    i = 0
    while i < n:
        i += 1
        c0 = time.process_time()
        t0 = time.perf_counter()
        x, counts = runner(case, rtol, atol, False)
        times.append(time.perf_counter() - t0)
        cpu_times.append(time.process_time() - c0)
        if i == 1 and times[0] < 0.010:
            n = repeats * 20  # short runs (< 10 ms) are repeated 20 times as often
    repeats = n
    if name.startswith("scipy solve_ivp"):
        # Steps only from a separate, untimed run that keeps every step.
        _, steps = runner(case, rtol, atol, True)
        counts.update({k: v for k, v in steps.items() if k in ("accepted", "rejected")})
    return dict(
        name=name,
        speed=case["speed"],
        duration=case["duration"],
        rtol=rtol,
        atol=atol,
        median_ms=1e3 * statistics.median(times),
        cpu_median_ms=1e3 * statistics.median(cpu_times),
        accepted=counts.get("accepted"),
        rejected=counts.get("rejected"),
        rhs=counts.get("rhs"),
        jac=counts.get("jac"),
        error=max_err(x, xref),
        repeats=repeats,
    )


def matched(name, runner, case, xref, target, repeats, max_tries=8):
    """Tightens rtol and atol by 10^(1/2) per try until the error of x(100 s) <= target."""
    rtol, atol = case["rtol"], case["atol"]
    for _ in range(max_tries):
        rtol /= math.sqrt(10.0)
        atol /= math.sqrt(10.0)
        try:
            x, _ = runner(case, rtol, atol, False)
        except RuntimeError as e:
            print(f"  {name}: rtol {rtol:.1e} failed: {e}", file=sys.stderr)
            return None
        err = max_err(x, xref)
        print(f"  {name}: rtol {rtol:.2e} atol {atol:.2e} -> error {err:.2e}", file=sys.stderr)
        if err <= target:
            return measure(name, runner, case, rtol, atol, xref, repeats)
    return None


def fmt(v):
    return "n/a" if v is None else str(v)


def print_rows(rows):
    print("| peer | V (m/s) | T (s) | rtol | atol | CPU (ms, median) | wall (ms, median) | accepted | rejected | RHS evals | Jacobians | error of x(100 s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['name']} | {r['speed']:g} | {r['duration']:g} | {r['rtol']:.2g} | {r['atol']:.2g} | "
            f"{r['cpu_median_ms']:.2f} | {r['median_ms']:.2f} | {fmt(r['accepted'])} | {fmt(r['rejected'])} | "
            f"{fmt(r['rhs'])} | {fmt(r['jac'])} | {r['error']:.2e} |"
        )


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ref", default=os.path.join(here, "..", "reference.json"))
    ap.add_argument("--json-out", default=None, help="also write the rows as JSON here")
    ap.add_argument("--no-match", action="store_true", help="skip the equal-accuracy reruns")
    args = ap.parse_args()
    with open(args.ref) as fh:
        ref = json.load(fh)
    xref_fast = ref["v12"]["x"]
    xref_slow = ref["v02"]["x"]
    target_fast = ref["targets"]["v12_error"]
    target_slow = ref["targets"]["v02_error"]
    print(
        f"python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"numba {numba.__version__}, numbalsoda {getattr(numbalsoda, '__version__', 'unknown')}"
    )

    # JIT warm-up of the numbalsoda wrappers (compiles on first call) and a check of the
    # equations: Hairer's DOP853 at rtol 1e-14 against the hunting reference.
    x_chk, _ = run_numbalsoda("dop853", dict(FAST, duration=T_ERR), 1e-14, 1e-17, False)
    run_numbalsoda("lsoda", dict(SLOW, duration=T_ERR), 1e-8, 1e-11, False)
    print(
        f"equation check: numbalsoda dop853 at rtol 1e-14, V = 12: |x(100) - hunting reference| = "
        f"{max_err(x_chk, xref_fast):.2e} (reference bound {ref['v12']['bound']:.1e})"
    )

    rows = []
    for name, runner in PEERS_FAST:
        r = measure(name, runner, FAST, FAST["rtol"], FAST["atol"], xref_fast, args.repeats)
        print(f"{name}: {r['cpu_median_ms']:.1f} ms CPU, error {r['error']:.2e}", file=sys.stderr)
        rows.append(r)
        if not args.no_match and r["error"] > target_fast:
            m = matched(name, runner, FAST, xref_fast, target_fast, args.repeats)
            if m is not None:
                m["name"] += " (matched accuracy)"
                rows.append(m)
    for name, runner in PEERS_SLOW:
        r = measure(name, runner, SLOW, SLOW["rtol"], SLOW["atol"], xref_slow, args.repeats)
        print(f"{name} V=0.2: {r['cpu_median_ms']:.2f} ms CPU, error {r['error']:.2e}", file=sys.stderr)
        rows.append(r)
        if not args.no_match and r["error"] > target_slow:
            m = matched(name, runner, SLOW, xref_slow, target_slow, args.repeats)
            if m is not None:
                m["name"] += " (matched accuracy)"
                rows.append(m)
    print()
    print(f"targets (hunting's error of x(100 s)): V = 12: {target_fast:.2e}, V = 0.2: {target_slow:.2e}")
    print_rows(rows)
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump(rows, fh, indent=1, default=int)


if __name__ == "__main__":
    main()
