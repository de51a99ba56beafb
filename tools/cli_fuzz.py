#!/usr/bin/env python3
"""Degenerate values for every option of every `hunting` command: finds panics, aborts and hangs.

Each command gets a cheap valid base invocation; each option of its `--help` is then given, one at
a time, values such as NaN, inf, 0, -1, 1e308, 1e-308, 2^32 + 1, malformed ranges and states, bad
paths and bad `--set` assignments. A run counts as bad if it exits with a status other than 0, 1
or 2 (a signal, e.g. an allocation failure's abort) or prints a panic, and as a hang if it takes
longer than the timeout. A hang is not always a defect: a transient of 1e308 s is a long run
because it was asked for; an option that makes no progress (a step below the resolution of the
time) is.

    cargo build --release -p hunting-cli
    python3 tools/cli_fuzz.py [--hunting target/release/hunting] [--timeout 20] [COMMAND ...]

About 20 minutes for all commands on two cores (`reproduce` is not included: it has no cheap
base run). Prints one line per bad run and a count at the end; exit status 1 if any run panicked
or aborted.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

VALUES = ["nan", "inf", "-inf", "0", "-1", "1e308", "1e-308", "abc", "", "1:1", "2:1",
          "nan:1", "1,2", "1,2,3,4", "nan,0,0,0", "1e300,0,0,0", "18446744073709551616",
          "4294967297"]
SETS = ["V=nan", "V=-1", "delta=0", "delta=-1", "m=0", "m=inf", "G=0", "kx=nan", "mu=1e308",
        "zz=1", "V", "=1"]
PATHS = ["/nonexistent/x.csv", "/tmp", "x.txt", "x.png", "x.svg", "x.gif", ""]
FILE_OPTIONS = {"--out", "--plot", "--csv", "--classes", "--orbits-csv", "--orbits-plot",
                "--markdown", "--overlay", "--validation"}


def bases(d):
    return {
        "simulate": ["--speed", "12", "--duration", "1", "--out", f"{d}/s.csv"],
        "eigen": ["--speed", "10"],
        "hopf": [],
        "follow": ["--from", "hopf", "--to", "10.3", "--out", f"{d}/f.json"],
        "params": [],
        "lyapunov": ["--speed", "37", "--transient", "1", "--duration", "2", "--segments", "2"],
        "symbolic": ["--up-to", "5"],
        "sweep": ["--speed", "10:10.1", "--points", "2", "--transient", "1", "--record", "2",
                  "--quiet", "--restart", "--out", f"{d}/w.csv"],
        "section": ["--speed", "37", "--points", "3", "--transient", "1", "--out", f"{d}/x.csv"],
        "return-map": ["--speed", "37", "--points", "3", "--transient", "1",
                       "--out", f"{d}/r.csv"],
    }


def options(hunting, command):
    text = subprocess.run([hunting, command, "--help"], capture_output=True, text=True).stdout
    return [m.group(2) for m in re.finditer(r"^\s+(-\w, )?(--[a-z0-9-]+) <", text, re.M)]


def without(args, option):
    if option in args:
        i = args.index(option)
        return args[:i] + args[i + 2:]
    return list(args)


def cases(base, option):
    if option == "--params":
        return [base + [option, v] for v in ["/nonexistent", "/tmp", "/dev/null", "/etc/passwd"]]
    if option == "--set":
        return [base + [option, v] for v in SETS]
    if option in FILE_OPTIONS:
        return [without(base, option) + [option, v] for v in PATHS]
    return [without(base, option) + [f"{option}={v}"] for v in VALUES]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hunting", default="target/release/hunting")
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("commands", nargs="*")
    a = ap.parse_args()
    a.hunting = os.path.abspath(a.hunting)
    crashes, hangs = 0, 0
    with tempfile.TemporaryDirectory() as d:
        base = bases(d)
        for command in a.commands or list(base):
            if command not in base:
                sys.exit(f"unknown command {command!r}; one of {', '.join(base)}")
            for option in options(a.hunting, command):
                for args in cases(base[command], option):
                    try:
                        p = subprocess.run([a.hunting, command] + args, capture_output=True,
                                           text=True, timeout=a.timeout, cwd=d)
                    except subprocess.TimeoutExpired:
                        hangs += 1
                        print(f"HANG {command} {args}", flush=True)
                        continue
                    if p.returncode not in (0, 1, 2) or "panicked" in p.stderr:
                        crashes += 1
                        tail = p.stderr.strip().splitlines()[:1]
                        print(f"CRASH ({p.returncode}) {command} {args}: {tail}", flush=True)
            print(f"done {command}", flush=True)
    print(f"{crashes} panics or aborts, {hangs} runs over {a.timeout} s")
    sys.exit(1 if crashes else 0)


if __name__ == "__main__":
    main()
