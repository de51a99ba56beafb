#!/usr/bin/env bash
# Regenerates every number and figure of docs/bogie.md into one folder (default
# target/bogie-report): the Hopf speeds of the sets L, M, S and the sources' runs, the Hopf
# speed against the half wheelbase b, the periodic branch from the Hopf point (folds,
# grazing, Floquet multipliers), the critical speeds, the time series at 60 and 70 mph and a
# Lyapunov scan. The bogie is a reconstruction (docs/bogie.md, crates/models/src/bogie/sets.rs).
#
# Usage: bash tools/bogie-report.sh [OUTDIR]
#   (env: HUNTING=path/to/hunting, BOGIE_HOPF=path/to/the bogie_hopf example, SETS="S L M")
# Release builds (the CLI and the example bogie_hopf).
set -euo pipefail
out=${1:-target/bogie-report}
mkdir -p "$out"
if [[ -z "${HUNTING:-}" ]]; then
  cargo build --release -q -p hunting-cli --bin hunting
  HUNTING=target/release/hunting
fi
h() { nice "$HUNTING" "$@"; }
MPH=0.44704
v60=$(python3 -c "print(60*$MPH)")
v70=$(python3 -c "print(70*$MPH)")

# 1. Hopf speeds of L, M, S (bisection to 1e-9 m/s, eigenvalue backward error), the wheelset
#    check with the same creep code, and the sources' runs from q1(0) = 0.1 m at 60 and 70 mph.
if [[ -n "${BOGIE_HOPF:-}" ]]; then
  nice "$BOGIE_HOPF" > "$out/hopf-sets.txt"
else
  nice cargo run --release -q -p hunting-analysis --example bogie_hopf > "$out/hopf-sets.txt"
fi

# 2. Hopf speed against the half wheelbase b: one-parameter scan (bisection) and the
#    continued Hopf curve with its figure.
echo "set,b,V_hopf,bracket,omega" > "$out/hopf-b.csv"
for s in ${SETS:-S L M}; do
  for b in 0.70 0.80 0.90 1.00 1.074 1.10 1.20 1.30 1.40 1.50; do
    h hopf --model bogie --set-name "$s" --set b=$b --json |
      python3 -c "import json,sys; d=json.load(sys.stdin)['result']; print('$s,$b,%.9f,%.2e,%.6f' % (d['value'], d['bracket'], d['omega']))" \
      >> "$out/hopf-b.csv"
  done
  h critical --model bogie --set-name "$s" --vary b=0.7:1.5 --samples 0 \
    --csv "$out/vary-b-$s" --plot "$out/hopf-b-$s.png" > "$out/vary-b-$s.txt"
done

# 3. The periodic branch from the Hopf point of set S (subcritical: it starts backwards),
#    its folds, grazing and symmetry-breaking points, with Newton residuals and the trivial
#    Floquet multiplier per point (follow-S/*.csv).
h follow --model bogie --set-name S --speed 24 --to 36 \
  --out "$out/follow-S.json" --csv "$out/follow-S" --plot "$out/follow-S.png" > "$out/follow-S.txt"

h follow --model bogie --set-name L --speed 50 --to 60 \
  --out "$out/follow-L.json" --csv "$out/follow-L" --plot "$out/follow-L.png" > "$out/follow-L.txt"
h follow --model bogie --set-name M --speed 42 --to 52 \
  --out "$out/follow-M.json" --csv "$out/follow-M" --plot "$out/follow-M.png" > "$out/follow-M.txt"

# 4. Critical speeds of set S: V_L, V_NL (the fold), the bistable range, attractor searches.
h critical --model bogie --set-name S --no-ramp --json > "$out/critical-S.json"

# 5. The sources' checks as time series: set S from q1(0) = 0.1 m at 60 and 70 mph, 60 s.
for mph in 60 70; do
  v=$([[ $mph == 60 ]] && echo "$v60" || echo "$v70")
  h simulate --model bogie --set-name S --speed "$v" --x0 q1=0.1 --duration 60 \
    --out "$out/sim-S-$mph.csv" --plot "$out/sim-S-$mph.png" > "$out/sim-S-$mph.txt"
done

# 6. Lyapunov scan of set S across the bistable range and above (re-orthonormalised every
#    0.02 s) from a large disturbance, q1(0) = 0.1 m.
h lyapunov --model bogie --set-name S --speed 26:36 --points 11 --x0 q1=0.1 \
  --transient 100 --align 10 --duration 100 --interval 0.02 --quiet \
  --out "$out/lyapunov-S.csv" --plot "$out/lyapunov-S.png" > "$out/lyapunov-S.txt"

echo "written to $out"
