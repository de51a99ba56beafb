#!/usr/bin/env python3
"""Ratio at equal accuracy of the bogie sweep's work-precision tables (bench/bogie_wp.sh).

For every row of hunting's table (`method,rtol,cpu_ms,error,...`), the peer's DOP853 time at
the loosest peer tolerance whose error is at most hunting's error, and the ratio peer /
hunting; `-` where no peer tolerance is that accurate. Usage:
`bogie_wp_ratio.py HUNTING.csv PEER.csv`.
"""
import csv
import sys


def rows(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    return list(csv.DictReader(lines))


def main():
    hunting, peer = rows(sys.argv[1]), rows(sys.argv[2])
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


if __name__ == "__main__":
    main()
