#!/usr/bin/env bash
# The sweep benchmarks of docs/benchmarks.md, "Brute-force sweeps (issue 3)", from the
# repository root:
#   bash bench/peers/sweep_bench.sh [OUTDIR]
# Environment: HUNTING (default target/release/hunting), PEER (default the `sweep` binary of
# bench/peers/rust, built here), PY_SPEEDS (SciPy subset, default 15), DE_SPEEDS (default 1400),
# SKIP_BUILD=1 to use the binaries as they are, ROUNDS (default 3), PARTS (default "hunting
# ceiling check peers scipy") to run only some of the five parts.
# Writes OUTDIR/sweep_*.txt (default OUTDIR: target/bench-peers): the figure-4 sweep with 1 and
# 2 threads, alternately, ROUNDS times (default 3; /usr/bin/time -v: wall, user, system), its
# CSVs compared byte for byte, the same
# sweep strictly sequential (one chunk, one thread) and on differential-equations (DOP853 and
# Verner 6(5), single thread, at hunting's default rtol 1e-8 and 1e-7 and at the loosest rtol
# whose maxima pass the equal-work check), a SciPy subset, hunting on that subset, and the
# equal-work check at V = 10.4 and 10.65 m/s; and the host's own parallel ceiling (part
# `ceiling`): a 140-speed sequential sweep alone, then two of them at once as independent
# processes, three times, with the efficiency that two such workers sharing work dynamically
# would reach. `uptime` before and after each. Last, the targets of issue 3 from the medians
# of the runs (OUTDIR/sweep_targets.txt): the exit status is 1 if one of those measured is
# missed.
set -euo pipefail
OUT="${1:-target/bench-peers}"
cd "$(dirname "$0")/../.."
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
HUNTING="${HUNTING:-target/release/hunting}"
PY_SPEEDS="${PY_SPEEDS:-15}"
ROUNDS="${ROUNDS:-3}"
PARTS="${PARTS:-hunting ceiling check peers scipy}"
has() { [[ " $PARTS " == *" $1 "* ]]; }
DE_SPEEDS="${DE_SPEEDS:-1400}"
if [ "${SKIP_BUILD:-0}" != 1 ]; then
  cargo build --release -p hunting-cli
  cargo build --release --manifest-path bench/peers/rust/Cargo.toml --bin sweep
fi
PEER="${PEER:-bench/peers/rust/target/release/sweep}"
PY=bench/peers/python
load() { echo "load: $(uptime)"; }
timed() { # name, command...: /usr/bin/time -v into OUT/sweep_NAME.txt
  local name=$1; shift
  { load; /usr/bin/time -v "$@" || echo "FAILED: $name"; load; } > "$OUT/sweep_$name.txt" 2>&1
  grep -E "Elapsed|User time|System time|Percent of CPU" "$OUT/sweep_$name.txt" | sed "s/^/$name: /"
}
wall() { # seconds from time -v's h:mm:ss or m:ss
  grep "Elapsed" "$OUT/sweep_$1.txt" | awk '{ n = split($NF, p, ":"); s = 0; for (i = 1; i <= n; i++) s = 60 * s + p[i]; print s }'
}
user() { grep "User time" "$OUT/sweep_$1.txt" | awk '{print $NF}'; }
median() { sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
{
  date -u +"%Y-%m-%d %H:%M:%S UTC"
  lscpu | grep -E "^(Model name|CPU\(s\)|Thread|Core|Socket)"
  echo "commit: $(git rev-parse --short HEAD) $(git status --porcelain --untracked-files=no | wc -l) files modified"
  "$HUNTING" --version || true
} | tee "$OUT/sweep_machine.txt"

if has hunting; then
FIG4=(sweep --speed 10.0:10.7 --points 1400 --transient 1000 --record 300 --direction up
      --quiet --restart)
for k in $(seq 1 "$ROUNDS"); do
  for t in 1 2; do
    timed "hunting_t${t}_$k" "$HUNTING" "${FIG4[@]}" --no-fsync --threads "$t" --out "$OUT/fig4_t${t}_$k.csv"
  done
done
for k in $(seq 1 "$ROUNDS"); do
  for t in 1 2; do
    cmp "$OUT/fig4_t1_1.csv" "$OUT/fig4_t${t}_$k.csv"
    cmp "$OUT/fig4_t1_1.classes.csv" "$OUT/fig4_t${t}_$k.classes.csv"
  done
done
echo "fig4 CSVs byte-identical in all $ROUNDS rounds of 1 and 2 threads" | tee -a "$OUT/sweep_machine.txt"
# The default (journal fsynced after every speed) for comparison.
timed hunting_t2_fsync "$HUNTING" "${FIG4[@]}" --threads 2 --out "$OUT/fig4_fsync.csv"
# Per speed: one strictly sequential pass, as the peers run.
timed hunting_seq "$HUNTING" "${FIG4[@]}" --no-fsync --chunk-len 0 --threads 1 --out "$OUT/fig4_seq.csv"
fi

# The host's parallel ceiling: two processes that share nothing, against one alone. With
# user times a and b for the pair and s alone, two workers sharing work dynamically reach
# (1/a + 1/b) / (2/s) of perfect speed-up: what a 2-thread run can reach on this host.
if has ceiling; then
SUB=(sweep --speed 10.0:10.7 --points 140 --transient 1000 --record 300 --direction up
     --quiet --restart --no-fsync --chunk-len 0 --threads 1)
for k in 1 2 3; do
  timed "ceiling_solo_$k" "$HUNTING" "${SUB[@]}" --out "$OUT/ceiling_solo.csv" > /dev/null
  timed "ceiling_a_$k" "$HUNTING" "${SUB[@]}" --out "$OUT/ceiling_a.csv" > /dev/null &
  timed "ceiling_b_$k" "$HUNTING" "${SUB[@]}" --out "$OUT/ceiling_b.csv" > /dev/null
  wait
  awk -v s="$(user ceiling_solo_$k)" -v a="$(user ceiling_a_$k)" -v b="$(user ceiling_b_$k)" \
    'BEGIN { printf "ceiling %d: alone %.2f s, together %.2f s and %.2f s user: %.0f%%\n", '"$k"', s, a, b, 100 * (1 / a + 1 / b) / (2 / s) }' \
    | tee -a "$OUT/sweep_machine.txt"
done
fi

# Equal-work check: maxima at 10.4 and 10.65 from x0 against a tight hunting reference.
if has check; then
for v in 10.4 10.65; do
  "$HUNTING" section --speed $v --points 300 --transient 1000 --rtol 1e-11 --atol 1e-15 --parts max --out "$OUT/ref_$v.csv"
  # The sweep's default method and tolerance.
  "$HUNTING" section --speed $v --points 300 --transient 1000 --method dop853 --rtol 1e-8 --parts max --out "$OUT/hunting_$v.csv"
done
CHECK=()
for m in dop853 rkv656e; do
  for r in 1e-7 1e-8 1e-9 1e-10; do
    "$PEER" --check --method $m --rtol $r --out "$OUT/check_de_${m}_$r.csv" > /dev/null
    CHECK+=("$OUT/check_de_${m}_$r.csv")
  done
done
for r in 1e-7 1e-9; do
  python3 $PY/sweep_peers.py --check --rtol $r --out "$OUT/check_scipy_$r.csv" > /dev/null 2>&1
  CHECK+=("$OUT/check_scipy_$r.csv")
done
python3 $PY/compare_maxima.py --ref "$OUT/ref_10.4.csv,$OUT/ref_10.65.csv" \
  "10.4=$OUT/hunting_10.4.csv" "10.65=$OUT/hunting_10.65.csv" "${CHECK[@]}" | tee "$OUT/sweep_check.txt"
fi

if has peers; then
# The sweep on differential-equations, single thread: at hunting's rtol 1e-8, at 1e-7 and at
# the matched rtol.
for mr in dop853:1e-8 dop853:1e-7 rkv656e:1e-7 dop853:1e-9 rkv656e:1e-8; do
  m=${mr%%:*}; r=${mr##*:}
  timed "de_${m}_$r" "$PEER" --speeds "$DE_SPEEDS" --method $m --rtol $r --out "$OUT/de_${m}_$r.csv"
done
fi

if has scipy; then
# SciPy on a subset, and hunting on the same subset (one chunk: a strictly sequential sweep).
for r in 1e-7 1e-8 1e-9; do
  timed "scipy_$r" python3 $PY/sweep_peers.py --speeds "$PY_SPEEDS" --rtol $r --out "$OUT/scipy_$r.csv"
done
timed hunting_subset "$HUNTING" sweep --speed 10.0:10.7 --points "$PY_SPEEDS" --transient 1000 \
  --record 300 --direction up --chunk-len 0 --threads 1 --quiet --restart --no-fsync --out "$OUT/hunting_subset.csv"
grep -h '^{' "$OUT"/sweep_de_*.txt "$OUT"/sweep_scipy_*.txt 2>/dev/null || true
fi

# The targets of issue 3, from the runs above.
check() { # what, measured, < or >, bound, unit
  echo "$1: $2 $5 (target $3 $4): $(awk -v m="$2" -v b="$4" -v op="$3" \
    'BEGIN { print (op == "<" ? m < b : m > b) ? "met" : "MISSED" }')"
}
{
if has hunting; then
  for k in $(seq 1 "$ROUNDS"); do
    awk -v a="$(wall "hunting_t1_$k")" -v b="$(wall "hunting_t2_$k")" -v k="$k" \
      'BEGIN { printf "round %d: 1 thread %.2f s, 2 threads %.2f s: efficiency %.1f%%\n", k, a, b, 100 * a / (2 * b) }'
  done
  t1=$(for k in $(seq 1 "$ROUNDS"); do wall "hunting_t1_$k"; done | median)
  t2=$(for k in $(seq 1 "$ROUNDS"); do wall "hunting_t2_$k"; done | median)
  check "figure-4 sweep on 2 threads (median of $ROUNDS)" "$t2" "<" 20 s
  check "parallel efficiency 1 -> 2 threads (from the medians)" \
    "$(awk -v a="$t1" -v b="$t2" 'BEGIN { printf "%.1f", 100 * a / (2 * b) }')" ">" 95 "%"
fi
if has hunting && has peers; then
  # CPU time per speed, both strictly sequential, DOP853 at rtol 1e-8.
  check "per speed against differential-equations DOP853 at rtol 1e-8" \
    "$(awk -v d="$(user de_dop853_1e-8)" -v h="$(user hunting_seq)" -v n="$DE_SPEEDS" \
      'BEGIN { printf "%.2f", (d / n) / (h / 1400) }')" ">" 3 "x faster"
fi
if has scipy; then
  awk -v s="$(user scipy_1e-8)" -v h="$(user hunting_subset)" -v n="$PY_SPEEDS" \
    'BEGIN { printf "SciPy solve_ivp DOP853 at rtol 1e-8, %d speeds: %.0fx the CPU time of hunting (ratio only)\n", n, s / h }'
fi
} | tee "$OUT/sweep_targets.txt"
missed=$(grep -c "MISSED" "$OUT/sweep_targets.txt" || true)
echo "done: $(uptime)" | tee -a "$OUT/sweep_machine.txt"
[ "$missed" = 0 ] || { echo "$missed target(s) missed" >&2; exit 1; }
