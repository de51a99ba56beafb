#!/usr/bin/env python3
"""Equal-work check of the sweep peers (issue 3): the maxima of x1 at V = 10.4 and 10.65 m/s.

At both speeds the attractor reached from x0 = (1e-3, 0, 0, 0) after 1000 s is a periodic orbit
with one maximum of x1 per period, so the 300 recorded maxima are one level up to the
integration error. Each file's level (the median of its maxima at that speed) is compared with
a reference level (level error), and so is the worst of the 300 maxima (the error a sweep's
classification sees: hunting calls two maxima the same when they agree to 1e-6 relative), by
default against `hunting section --speed V --points 300 --transient 1000
--rtol 1e-11 --atol 1e-15 --parts max --out ref_V.csv`.

Usage:  python3 compare_maxima.py --ref ref_10.4.csv,ref_10.65.csv FILE [FILE ...]
FILE: a peer CSV (speed,return,x1) or a hunting section CSV (x1,...,direction,...), the latter
given as V=PATH.
"""

import argparse
import csv
import statistics


def levels(path, speed=None):
    """{speed: [x1 maxima]} of a peer CSV, or of a hunting section CSV at `speed`."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    out = {}
    if rows and "direction" in rows[0]:
        out[speed] = [float(r["x1"]) for r in rows if r["direction"] == "max"]
    else:
        for r in rows:
            out.setdefault(round(float(r["speed"]), 9), []).append(float(r["x1"]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ref", required=True, help="comma-separated hunting section CSVs, 10.4 first")
    ap.add_argument("--speeds", default="10.4,10.65")
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    speeds = [float(s) for s in args.speeds.split(",")]
    ref = {}
    for v, p in zip(speeds, args.ref.split(",")):
        ref[v] = statistics.median(levels(p, v)[v])
    print("| file | V (m/s) | maxima | level (m) | level error (m) | worst maximum's error (m) | relative |")
    print("|---|---|---|---|---|---|---|")
    for f in args.files:
        if "=" in f:
            v, p = f.split("=", 1)
            data = levels(p, float(v))
            name = p
        else:
            data = levels(f)
            name = f
        for v in speeds:
            m = data.get(v)
            if not m:
                continue
            lev = statistics.median(m)
            err = lev - ref[v]
            worst = max(abs(x - ref[v]) for x in m)
            print(
                f"| {name} | {v} | {len(m)} | {lev:.12f} | {err:.1e} | {worst:.1e} | "
                f"{worst / ref[v]:.1e} |"
            )


if __name__ == "__main__":
    main()
