#!/usr/bin/env bash
# Runs every benchmark of docs/benchmarks.md back to back, from the repository root:
#   bash bench/peers/run_all.sh [REPEATS] [OUTDIR]
# (PY_REPEATS, default 3, for the Python peers, whose SciPy runs take seconds each.)
# Needs: cargo; python3 with bench/peers/python/requirements.txt installed (numbalsoda builds
# from source and needs gfortran and cmake: apt-get install gfortran).
# Writes OUTDIR/{machine,hunting,rust_peers,python_peers,criterion}.txt (default OUTDIR:
# target/bench-peers) and refreshes bench/peers/reference.json; then the sweep benchmarks of
# issue 3 (bench/peers/sweep_bench.sh: OUTDIR/sweep_*.txt, about 15 minutes on two cores).
set -euo pipefail
REPEATS="${1:-5}"
PY_REPEATS="${PY_REPEATS:-3}"
OUT="${2:-target/bench-peers}"
mkdir -p "$OUT"
cd "$(dirname "$0")/../.."

# Build first, so that compilation does not overlap the timed runs.
cargo build --release -p hunting-analysis --example bench_table
cargo build --release --manifest-path bench/peers/rust/Cargo.toml
cargo build --release -p hunting-cli
cargo bench -p hunting-analysis --bench integrators --no-run

{
  date -u +"%Y-%m-%d %H:%M:%S UTC"
  lscpu | grep -E "^(Model name|CPU\(s\)|Thread|Core|Socket)"
  rustc --version
  python3 --version
  echo "load before: $(uptime)"
} | tee "$OUT/machine.txt"

load() { echo "load: $(uptime)"; }

{ load; cargo run --release -q -p hunting-analysis --example bench_table -- \
    --repeats "$REPEATS" --write-ref bench/peers/reference.json; load; } 2>&1 | tee "$OUT/hunting.txt"
{ load; cargo run --release -q --manifest-path bench/peers/rust/Cargo.toml \
    --bin wheelset-rust-peers -- \
    --repeats "$REPEATS" --ref bench/peers/reference.json; load; } 2>&1 | tee "$OUT/rust_peers.txt"
{ load; python3 bench/peers/python/wheelset_peers.py --repeats "$PY_REPEATS" \
    --ref bench/peers/reference.json --json-out "$OUT/python_peers.json"; load; } 2>&1 | tee "$OUT/python_peers.txt"
{ load; cargo bench -p hunting-analysis --bench integrators; load; } 2>&1 | tee "$OUT/criterion.txt"
echo "load after: $(uptime)" | tee -a "$OUT/machine.txt"
SKIP_BUILD=1 HUNTING=target/release/hunting PEER=bench/peers/rust/target/release/sweep \
  bash bench/peers/sweep_bench.sh "$OUT"
