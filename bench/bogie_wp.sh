#!/usr/bin/env bash
# Work-precision of the bogie sweep (issue 23; docs/benchmarks.md, "Bogie"): the 50 segments of
# the sweep 25:35 m/s x 20 s of set S, each integrated from its reference start state, CPU time
# of all segments against the largest max-norm error of a segment's end state. hunting's
# DOP853, Verner 6(5), Rodas4 and Auto (bogie_bench -- REPEATS segments FILE) against the
# differential-equations crate's DOP853 and Radau5 (bench/peers/rust/src/bin/bogie.rs --wp),
# in interleaved rounds; then the ratio at equal accuracy (bench/bogie_wp_ratio.py) and the
# figure (hunting-report's wp_plot).
#
#   bash bench/bogie_wp.sh [OUTDIR] [REPEATS] [ROUNDS]    # default docs/wp, 5 repeats, 2 rounds
#
# Writes OUTDIR/wp-bogie-sweep-hunting-R.csv, -peer-R.csv (round R), their minima over the rounds
# wp-bogie-sweep-hunting.csv and -peer.csv, the figure wp-bogie-sweep.png (of the minima), and
# prints the ratio table of every round and of the minima. Env: SKIP_BUILD=1.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/wp}
rep=${2:-5}
rounds=${3:-2}
mkdir -p "$out"
if [[ "${SKIP_BUILD:-0}" != 1 ]]; then
  nice cargo build --release -p hunting-analysis --example bogie_bench
  nice cargo build --release -p hunting-report --example wp_plot
  nice cargo build --release --manifest-path bench/peers/rust/Cargo.toml --bin bogie
fi
bench=target/release/examples/bogie_bench
peer=bench/peers/rust/target/release/bogie
segs=$(mktemp)
trap 'rm -f "$segs"' EXIT
# The peer's tolerances in half decades: its time hardly depends on them (stability-limited).
peer_rtols=$(python3 -c "print(','.join('%.4e' % 10**(-k/2) for k in range(6, 23)))")
for r in $(seq 1 "$rounds"); do
  echo "# round $r: $(date -u +%FT%TZ), load $(cut -d' ' -f1-3 /proc/loadavg)"
  nice "$bench" "$rep" segments "$segs" > "$out/wp-bogie-sweep-hunting-$r.csv"
  {
    nice "$peer" --repeats "$rep" --segments "$segs" --duration 20 --wp "$peer_rtols"
    nice "$peer" --repeats "$rep" --segments "$segs" --duration 20 --method radau5 --wp 1e-4,1e-6,1e-8,1e-10 | tail -n +2
  } > "$out/wp-bogie-sweep-peer-$r.csv"
  python3 bench/bogie_wp_ratio.py "$out/wp-bogie-sweep-hunting-$r.csv" "$out/wp-bogie-sweep-peer-$r.csv"
done
for side in hunting peer; do
  python3 bench/bogie_wp_ratio.py --min "$out/wp-bogie-sweep-$side.csv" "$out"/wp-bogie-sweep-$side-[0-9]*.csv
done
echo "# the minima over $rounds rounds"
python3 bench/bogie_wp_ratio.py "$out/wp-bogie-sweep-hunting.csv" "$out/wp-bogie-sweep-peer.csv"
target/release/examples/wp_plot "$out/wp-bogie-sweep.png" \
  "bogie set S, sweep 25:35 m/s, 50 segments x 20 s (minima of $rounds rounds)" \
  "log10 largest max-norm error of a segment end state" \
  "$out/wp-bogie-sweep-hunting.csv" "$out/wp-bogie-sweep-peer.csv"
