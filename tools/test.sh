#!/usr/bin/env bash
# The whole test suite, as the README's test command: the Rust workspace, the Python package
# (built into a virtual environment under target/), and the local Slurm cluster test (needs
# root; it installs and starts Debian's Slurm and munge itself, and stops them at the end).
# `HUNTING_SKIP_SLURM=1` or `HUNTING_SKIP_PYTHON=1` leaves a part out, saying so.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== Rust: cargo test --workspace"
cargo test --workspace
if [ "${HUNTING_SKIP_PYTHON:-0}" = 1 ]; then
  echo "== Python: skipped (HUNTING_SKIP_PYTHON=1)"
else
  echo "== Python: tools/python-test.sh"
  bash tools/python-test.sh
fi
if [ "${HUNTING_SKIP_SLURM:-0}" = 1 ]; then
  echo "== Slurm: skipped (HUNTING_SKIP_SLURM=1)"
else
  echo "== Slurm: tools/slurm/cluster-test.sh"
  # The binary `cargo test` just built (the script would otherwise build it again).
  HUNTING_BIN="${HUNTING_BIN:-target/debug/hunting}" bash tools/slurm/cluster-test.sh
fi
