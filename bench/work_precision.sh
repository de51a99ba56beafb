#!/usr/bin/env bash
# Work-precision diagrams (issue 25): error against CPU time of every integrator of hunting and
# of the Rust peers (bench/peers/rust), for the wheelset of Knudsen, Feldberg & True (1992):
#   wp-v12       V = 12 m/s, 1000 s (periodic, flange contact): max-norm error of x(100 s)
#   wp-lyap-V    V = 10.125 and 37 m/s (chaotic): error of the largest Lyapunov exponent
#                (200 s transient, 50 s alignment, 500 s in 10 segments) against DOP853 at 1e-12
#   wp-sweep     one sweep speed, V = 10.4 m/s (the figure-4 command's integration: 1000 s
#                transient, 300 maxima of x1 on x2 = 0): worst relative error of the maxima
# and the case-A measurement (step loop against the right-hand side alone).
#
#   bash bench/work_precision.sh [OUTDIR] [REPEATS]     # default docs/wp, 3 repeats
#
# Writes OUTDIR/*.csv and OUTDIR/*.png. Env: SKIP_BUILD=1, PEERS=0 (no Rust peers),
# PARTS="v12 lyap sweep casea" (a subset).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/wp}
rep=${2:-3}
parts=${PARTS:-"v12 lyap sweep casea"}
mkdir -p "$out"
if [[ "${SKIP_BUILD:-0}" != 1 ]]; then
  nice cargo build --release -p hunting-analysis --example work_precision
  nice cargo build --release -p hunting-report --example wp_plot
  if [[ "${PEERS:-1}" != 0 ]]; then
    nice cargo build --release --manifest-path bench/peers/rust/Cargo.toml --bin wheelset-rust-peers
  fi
fi
wp=target/release/examples/work_precision
plot=target/release/examples/wp_plot
peer=bench/peers/rust/target/release/wheelset-rust-peers
{ echo "# $(date -u +%FT%TZ) $(git rev-parse --short HEAD) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"; } > "$out/machine.txt"
for p in $parts; do
  case $p in
    v12)
      $wp periodic --repeats "$rep" > "$out/wp-v12.csv"
      files=("$out/wp-v12.csv")
      if [[ "${PEERS:-1}" != 0 ]]; then
        $peer --wp --repeats "$rep" > "$out/wp-v12-peers.csv"
        files+=("$out/wp-v12-peers.csv")
      fi
      $plot "$out/wp-v12.png" "V = 12 m/s, 1000 s: error of x(100 s)" "log10 max-norm error of x(100 s)" "${files[@]}"
      ;;
    lyap)
      for v in 10.125 37 12; do
        $wp lyapunov --speed $v --repeats 1 > "$out/wp-lyap-$v.csv"
        $plot "$out/wp-lyap-$v.png" "V = $v m/s: largest Lyapunov exponent (750 s runs)" "log10 |error of lambda1| [1/s]" "$out/wp-lyap-$v.csv"
      done
      ;;
    sweep)
      $wp section --speed 10.4 --repeats "$rep" > "$out/wp-sweep-10.4.csv"
      $plot "$out/wp-sweep-10.4.png" "one sweep speed, V = 10.4 m/s: 300 maxima of x1" "log10 worst relative error of the maxima" "$out/wp-sweep-10.4.csv"
      ;;
    casea)
      # Three interleaved rounds: hunting's DOP853 (the default of simulate) and Verner65 at
      # rtol 1e-10, atol 1e-13; the crate's DOP853 at rtol 1e-12, atol 1e-15 (the loosest of
      # its work-precision points at least as accurate as hunting's 9.9e-11); the RHS alone.
      : > "$out/case-a.csv"; : > "$out/rhs-only.csv"
      for round in 1 2 3; do
        for m in dop853 verner65; do $wp case-a --method $m --rtol 1e-10 --repeats 10 | tail -1; done >> "$out/case-a.csv"
        if [[ "${PEERS:-1}" != 0 ]]; then $peer --case-a 1e-12 1e-15 --repeats 3 >> "$out/case-a.csv"; fi
        $wp rhs-only --repeats 10 | tail -1 >> "$out/rhs-only.csv"
      done
      ;;
  esac
done
ls -l "$out"
