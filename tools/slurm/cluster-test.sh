#!/usr/bin/env bash
# The real-Slurm test of `hunting slurm` (issue 22): starts the local single-node cluster
# (tools/slurm/local-cluster.sh, as root, no systemd), submits a sharded sweep through
# `hunting slurm --submit`, cancels one array task part way (`scancel`), resubmits it with
# `hunting slurm-status --resubmit` (which also points the merge job's afterok at the tasks
# still to finish), waits for the merge job and checks that the merged files are byte for
# byte those of a single-machine run and that the cancelled shard resumed from its part.
# Prints the overheads it measured (submit -> task start, task start -> first item, last part
# -> merge). Then, when the binary has `hunting study`, the same through Slurm for a 256-sample
# V_L study of k2, lambda and G in 8 shards (one task cancelled and resubmitted), every output
# file compared with the single run's. Stops the daemons by their pids at the end, also on
# failure (EXIT trap).
#
#   HUNTING_BIN=path/to/hunting tools/slurm/cluster-test.sh   (default: builds target/debug/hunting)
#   HUNTING_SLURM_KEEP_WORK=1 keeps the work folder; HUNTING_CLUSTER_TEST_KEEP_CLUSTER=1 the daemons.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
CLUSTER="$ROOT/tools/slurm/local-cluster.sh"
SHARDS=4
KILL=1 # the array task (shard KILL+1) that is cancelled part way
WORK=$(mktemp -d /tmp/hunting-cluster-test.XXXXXX)
POLLER=""

say() { echo "cluster-test: $*" >&2; }
fail() {
    say "FAILED: $*"
    exit 1
}
now() { date +%s.%N; }

cleanup() {
    local rc=$?
    if [[ -n $POLLER ]]; then kill "$POLLER" 2>/dev/null || true; fi
    if ((rc != 0)); then
        say "---- at failure: squeue, status, logs"
        timeout 5 squeue -a 2>&1 | head -n 20 >&2 || true
        if [[ -x ${HUNTING:-} && -d $WORK/job ]]; then
            (cd "$WORK" && timeout 10 "$HUNTING" slurm-status job >&2) || true
        fi
        tail -n 5 "$WORK"/job/logs/*.out >&2 2>/dev/null || true
    fi
    if [[ ${HUNTING_CLUSTER_TEST_KEEP_CLUSTER:-0} != 1 ]]; then
        bash "$CLUSTER" stop >/dev/null 2>&1 || say "stopping the cluster failed"
    fi
    if [[ ${HUNTING_SLURM_KEEP_WORK:-0} == 1 ]]; then say "work folder kept: $WORK"; else rm -rf "$WORK"; fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# shellcheck source=tools/slurm/poll.sh
source "$(dirname "${BASH_SOURCE[0]}")/poll.sh"
cancelled_or_gone() { [[ $(job_state "$1") == CANCELLED || -z $(job_state "$1") ]]; }
# Rows in shard k's part (lines after the two header lines, comments apart).
rows() {
    local f=$WORK/sweep.csv.part-$1-of-$SHARDS
    [[ -f $f ]] || { echo 0; return; }
    tail -n +3 "$f" | grep -vc '^#' || true
}
has_rows() { (($(rows "$1") >= $2)); }
merged() { grep -q 'hunting-slurm: merge end .* exit 0$' "$WORK/job/logs/merge.out" 2>/dev/null; }

build() {
    if [[ -n ${HUNTING_BIN:-} ]]; then
        HUNTING=$HUNTING_BIN
    else
        say "building hunting (cargo build -p hunting-cli --bin hunting)"
        (cd "$ROOT" && nice cargo build -q -p hunting-cli --bin hunting)
        HUNTING=$ROOT/target/debug/hunting
    fi
    [[ -x $HUNTING ]] || fail "no hunting binary at $HUNTING"
    HUNTING=$(realpath "$HUNTING")
}

# The workload: a fresh-mode sweep of 16 speeds (4 per shard), each a few seconds.
ARGS=(sweep --speed 10:10.7 --points 16 --mode fresh --transient 30000 --record 40)

# Records, for every shard, when its part first holds a row (the first item done).
start_poller() {
    (
        declare -A seen
        while :; do
            for k in $(seq 1 $SHARDS); do
                if [[ -z ${seen[$k]:-} ]] && has_rows "$k" 1; then
                    seen[$k]=1
                    echo "$k $(now)" >>"$WORK/first_items"
                fi
            done
            sleep 0.05
        done
    ) &
    POLLER=$!
}

# The study of the study phase: 256 Sobol samples of V_L over k2, lambda, G (cheap: V_L is a
# bisection on the eigenvalues).
write_study_spec() {
    cat >"$WORK/vl.toml" <<'EOF'
quantities = ["V_L"]

[model]
name = "wheelset"

[design]
kind = "sobol"
samples = 256
seed = 2014

[critical]
from = 1.0
to = 200.0
max_step = 0.25
rtol = 1e-11

[statistics]
bootstrap = 200
confidence = 0.95
quantiles = [0.05, 0.25, 0.5, 0.75, 0.95]

[[parameter]]
name = "k2"
distribution = "uniform"
low = 0.0
high = 1.0e5

[[parameter]]
name = "lambda"
distribution = "normal"
mean = 0.05
sd = 0.005
low = 0.04
high = 0.06

[[parameter]]
name = "G"
distribution = "log-uniform"
low = 6.5e8
high = 1.0e9
EOF
}

# A 256-sample V_L study through Slurm in 8 shards: task 5 cancelled (pending or running:
# the shards take milliseconds, so this checks the resubmission, not a resume), resubmitted,
# merged, and every output file compared with a single run's.
study_phase() {
    if ! "$HUNTING" study --help >/dev/null 2>&1; then
        say "this hunting has no study command: study phase skipped"
        return 0
    fi
    cd "$WORK"
    write_study_spec
    "$HUNTING" study vl.toml --out study-single --threads 2 --quiet >/dev/null
    local t0 array merge
    t0=$(now)
    "$HUNTING" slurm --shards 8 --out sjob --time 5 --submit -- vl.toml --out study
    array=$(grep -o '"array": "[0-9]*"' sjob/job.json | grep -o '[0-9]*')
    merge=$(grep -o '"merge": "[0-9]*"' sjob/job.json | grep -o '[0-9]*')
    timeout 10 scancel "${array}_5"
    # A pending task cancelled leaves no record at all ("not found"), a running one CANCELLED.
    wait_until 30 "task ${array}_5 is CANCELLED or gone" cancelled_or_gone "${array}_5"
    "$HUNTING" slurm-status sjob --resubmit | tee study_resubmit.txt >&2
    grep -q "resubmitted shard 6/8" study_resubmit.txt || fail "study: shard 6/8 was not resubmitted"
    wait_until 120 "the study's merge job $merge has merged" \
        grep -q 'hunting-slurm: merge end .* exit 0$' sjob/logs/merge.out
    "$HUNTING" slurm-status sjob | tee study_status.txt >&2
    grep -q "8 of 8 shards done; merge: done" study_status.txt || fail "study: final status is not all done"
    local f n=0
    for f in study-single/*; do
        cmp "$f" "study/$(basename "$f")" || fail "study: merged $(basename "$f") differs from the single run"
        n=$((n + 1))
    done
    [[ $(find study -type f | wc -l) -eq $n ]] || fail "study: the merge wrote other files than the single run"
    say "study: $n merged files equal the single run's ($(python3 -c "print(f'{$(now) - $t0:.2f}')") s from submit to checked, task 5 cancelled and resubmitted)"
}

main() {
    build
    bash "$CLUSTER" start
    eval "$(bash "$CLUSTER" env)"
    cd "$WORK"
    say "single-machine run"
    local t0 t1
    t0=$(now)
    "$HUNTING" "${ARGS[@]}" --out single.csv --threads 2 --quiet >single.out
    t1=$(now)
    say "single run: $(python3 -c "print(f'{$t1 - $t0:.2f}')") s on 2 threads"

    start_poller
    T_SUBMIT=$(now)
    "$HUNTING" slurm --shards "$SHARDS" --out job --time 5 --submit -- "${ARGS[@]}" --out sweep.csv
    ARRAY=$(grep -o '"array": "[0-9]*"' job/job.json | grep -o '[0-9]*')
    MERGE=$(grep -o '"merge": "[0-9]*"' job/job.json | grep -o '[0-9]*')
    [[ -n $ARRAY && -n $MERGE ]] || fail "job.json lacks the job ids"
    say "array job $ARRAY ($SHARDS tasks), merge job $MERGE"

    # Cancel task KILL part way: once its part holds a row, before it is done.
    wait_until 60 "task ${ARRAY}_$KILL has written a row" has_rows $((KILL + 1)) 1
    grep -q '^# part done' "$WORK/sweep.csv.part-$((KILL + 1))-of-$SHARDS" &&
        fail "shard $((KILL + 1)) finished before it could be cancelled (make the workload dearer)"
    timeout 10 scancel "${ARRAY}_$KILL"
    wait_until 30 "task ${ARRAY}_$KILL is CANCELLED" state_is "${ARRAY}_$KILL" CANCELLED
    local before
    before=$(rows $((KILL + 1)))
    say "cancelled ${ARRAY}_$KILL with $before rows in its part"
    "$HUNTING" slurm-status job | tee status_after_kill.txt >&2
    grep -q "shard $((KILL + 1))/$SHARDS: failed" status_after_kill.txt || fail "status does not say the cancelled shard failed"

    "$HUNTING" slurm-status job --resubmit | tee resubmit.txt >&2
    grep -q "resubmitted shard $((KILL + 1))/$SHARDS" resubmit.txt || fail "the cancelled shard was not resubmitted"

    wait_until 120 "the merge job has merged" merged
    T_MERGED=$(now)
    "$HUNTING" slurm-status job | tee status_end.txt >&2
    grep -q "$SHARDS of $SHARDS shards done; merge: done" status_end.txt || fail "final status is not all done"

    cmp sweep.csv single.csv || fail "merged sweep.csv differs from the single run"
    cmp sweep.classes.csv single.classes.csv || fail "merged classes differ from the single run"
    local log=job/logs/shard-$KILL.out
    [[ $(grep -c 'hunting-slurm: shard .* start' "$log") -eq 2 ]] || fail "shard $((KILL + 1)) did not run twice ($log)"
    grep -E -q "\([0-9]+ computed, [1-9][0-9]* resumed\)" "$log" ||
        fail "the resubmitted shard did not resume from its part: $(grep 'shard .*speeds' "$log")"
    say "merged files equal the single run's; shard $((KILL + 1)) was cancelled with $before rows and resumed"
    report
    study_phase
}

# The overheads, from the task logs' stamps and the poller's first-item times.
report() {
    python3 - "$WORK" "$T_SUBMIT" "$T_MERGED" "$SHARDS" "$KILL" <<'EOF'
import sys, os, re
work, t_submit, t_merged, n, kill = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
starts, ends = {}, {}
for k in range(n):
    for line in open(os.path.join(work, "job", "logs", f"shard-{k}.out")):
        m = re.match(r"hunting-slurm: shard \d+/\d+ (start|end) ([0-9.]+)", line)
        if m:
            (starts if m.group(1) == "start" else ends).setdefault(k, []).append(float(m.group(2)))
first = {}
for line in open(os.path.join(work, "first_items")):
    k, t = line.split()
    first[int(k) - 1] = float(t)
merge_start = [float(m.group(1)) for m in re.finditer(r"merge start ([0-9.]+)", open(os.path.join(work, "job", "logs", "merge.out")).read())][0]
merge_end = [float(m.group(1)) for m in re.finditer(r"merge end ([0-9.]+)", open(os.path.join(work, "job", "logs", "merge.out")).read())][0]
print("cluster-test: submit -> task start (s): " + " ".join(f"{starts[k][0] - t_submit:.2f}" for k in range(n)))
print("cluster-test: task start -> first item in its part (s): " + " ".join(f"{first[k] - starts[k][0]:.2f}" for k in range(n) if k in first))
inner = {}
for k in range(n):
    for m in re.finditer(r"shard \d+/\d+: (\d+) of \d+ .*?(\d+) computed.* in ([0-9.]+) s; wrote", open(os.path.join(work, "job", "logs", f"shard-{k}.out")).read()):
        inner[k] = (int(m.group(2)), float(m.group(3)))
print("cluster-test: task durations (s): " + " ".join(f"{ends[k][-1] - starts[k][-1]:.2f}" for k in range(n)))
print("cluster-test: hunting's own wall time per task (s): " + " ".join(f"{inner[k][1]:.2f}" for k in range(n)))
print("cluster-test: task duration - hunting's own wall (start-up, model, part, exit) (s): " + " ".join(f"{ends[k][-1] - starts[k][-1] - inner[k][1]:.2f}" for k in range(n)))
print("cluster-test: first item - task start - mean item cost (s): " + " ".join(f"{first[k] - starts[k][0] - inner[k][1] / max(inner[k][0], 1):.2f}" for k in range(n) if k in first and k != kill))
last_end = max(ends[k][-1] for k in range(n))
print(f"cluster-test: last shard end -> merge start (s): {merge_start - last_end:.2f}; merge job: {merge_end - merge_start:.2f}")
print(f"cluster-test: submit -> merged (s): {t_merged - t_submit:.2f}")
EOF
}

main
say "PASSED"
