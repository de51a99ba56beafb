#!/usr/bin/env python3
"""Ratio at equal accuracy of the bogie sweep's work-precision tables (bench/bogie_wp.sh).

    bogie_wp_ratio.py HUNTING.csv PEER.csv          # the ratio table (markdown) on stdout
    bogie_wp_ratio.py --min OUT.csv IN.csv [...]     # rows of several rounds merged: per
                                                     # (method, rtol) the row with the least CPU

For every row of hunting's table (`method,rtol,cpu_ms,error,...`) the ratio is the peer's
DOP853 time at the loosest peer tolerance whose error is at most hunting's error, divided by
hunting's time; `-` where no peer tolerance is that accurate.
"""
import csv
import sys

FIELDS = ["method", "rtol", "cpu_ms", "error", "rhs", "attempts", "cpu_median_ms"]


def rows(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))


def merge_min(out, paths):
    best = {}
    for path in paths:
        for r in rows(path):
            key = (r["method"], float(r["rtol"]))
            if key not in best or float(r["cpu_ms"]) < float(best[key]["cpu_ms"]):
                best[key] = r
    with open(out, "w", newline="") as f:
        f.write(f"# minimum CPU time of each row over {len(paths)} rounds\n")
        w = csv.DictWriter(f, FIELDS, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in best.values():
            w.writerow(r)


def ratio_table(hunting_path, peer_path):
    hunting, peer = rows(hunting_path), rows(peer_path)
    dop = [p for p in peer if p["method"] == "de-dop853"]
    print("| hunting method | rtol | CPU min (ms) | error | peer rtol | peer CPU min (ms) | peer error | ratio |")
    print("|---|---|---|---|---|---|---|---|")
    for h in hunting:
        err = float(h["error"])
        ok = [p for p in dop if float(p["error"]) <= err]
        if ok:
            p = max(ok, key=lambda p: float(p["rtol"]))
            ratio = float(p["cpu_ms"]) / float(h["cpu_ms"])
            tail = f"{float(p['rtol']):.3g} | {float(p['cpu_ms']):.2f} | {float(p['error']):.2e} | {ratio:.2f}x"
        else:
            tail = "- | - | - | -"
        print(f"| {h['method']} | {float(h['rtol']):.3g} | {float(h['cpu_ms']):.2f} | {err:.2e} | {tail} |")


def main():
    if sys.argv[1] == "--min":
        merge_min(sys.argv[2], sys.argv[3:])
    else:
        ratio_table(sys.argv[1], sys.argv[2])


if __name__ == "__main__":
    main()
