#!/usr/bin/env python3
"""Compare two report folders of `hunting reproduce` (before and after a change).

    python3 tools/compare_reports.py BEFORE AFTER

Every file of BEFORE (images and HTML aside) must exist in AFTER with the same lines, apart
from lines that record timings, versions, commits or dates, and the stage-time rows of report.md.
Prints each file whose other lines differ, with up to 12 of those lines; exits 1 if any does.
"""
import difflib
import os
import re
import sys

VOLATILE = re.compile(
    r'wall|Wall time|elapsed|"version"|"commit"|git|"date"|timestamp|created|seconds|; [\d.]+ s\.$')
STAGE_ROW = re.compile(r'^[+-]\| [\w-]+ \| [\d.]+ \| ok \|$')


def differing_lines(a, b):
    out = []
    for line in difflib.unified_diff(a, b, lineterm='', n=0):
        # A blank line that only moves inside a hunk of volatile lines carries nothing.
        blank = line in ('-', '+')
        if line.startswith(('---', '+++', '@@')) or blank or VOLATILE.search(line) or STAGE_ROW.match(line):
            continue
        out.append(line)
    return out


def main(before, after):
    failed = False
    for name in sorted(os.listdir(before)):
        if name.endswith(('.png', '.svg', '.html')):
            continue
        path = os.path.join(after, name)
        if not os.path.exists(path):
            print('MISSING', name)
            failed = True
            continue
        a = open(os.path.join(before, name), errors='replace').read().split('\n')
        b = open(path, errors='replace').read().split('\n')
        bad = differing_lines(a, b) if a != b else []
        if bad:
            print('DIFF', name)
            print('\n'.join(bad[:12]))
            failed = True
    return 1 if failed else 0


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
