#!/usr/bin/env bash
# Proves the local Slurm (tools/slurm/local-cluster.sh) does what `hunting slurm` will rely on:
# a job array with --requeue and per-task logs (%A_%a), a merge job with --dependency=afterok on
# the array, one array task killed part way with `scancel <array>_<k>` and brought back with
# `scontrol requeue`, and the merged result checked against the expected one. Prints the measured
# overheads. Starts the cluster itself and stops it at the end, also on failure.
# Exit status 0 only when every check passed. Runs as root; about 30 s.
set -euo pipefail

HERE="$(cd "$(dirname "$0")" && pwd)"
CLUSTER="$HERE/local-cluster.sh"
TASKS=4
KILL=1 # the array index that is cancelled part way
SLEEP_S=3
WORK=$(mktemp -d /tmp/hunting-slurm-selftest.XXXXXX)

say() { echo "selftest: $*"; }
fail() {
    echo "selftest: FAIL: $*" >&2
    exit 1
}

cleanup() {
    local rc=$?
    if ((rc != 0)); then
        echo "---- squeue / logs at failure" >&2
        timeout 5 squeue -a 2>&1 | head -n 20 >&2 || true
        tail -n 3 "$WORK"/log/* 2>/dev/null | head -n 60 >&2 || true
    fi
    "$CLUSTER" stop || true
    if [[ ${HUNTING_SLURM_KEEP_WORK:-0} == 1 ]]; then
        echo "selftest: work folder kept: $WORK" >&2
    else
        rm -rf "$WORK"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap "exit 143" TERM
trap "exit 130" INT

POLL_INTERVAL=0.1
# shellcheck source=tools/slurm/poll.sh
source "$(dirname "${BASH_SOURCE[0]}")/poll.sh"
now() { date +%s.%N; }

write_payloads() {
    mkdir -p "$WORK/log" "$WORK/parts" "$WORK/stamps"
    # One array task: stamp its start (first line of payload), work a while, write its part
    # atomically (a killed task leaves no part), stamp its end.
    cat >"$WORK/task.sh" <<EOF
#!/bin/bash
set -euo pipefail
k=\$SLURM_ARRAY_TASK_ID
date +%s.%N >>"$WORK/stamps/start_\$k"
echo "task \$k of job \$SLURM_ARRAY_JOB_ID restart \${SLURM_RESTART_COUNT:-0} on \$(hostname)"
sleep $SLEEP_S
echo "part \$k" >"$WORK/parts/part_\$k.tmp"
mv "$WORK/parts/part_\$k.tmp" "$WORK/parts/part_\$k.txt"
date +%s.%N >>"$WORK/stamps/end_\$k"
EOF
    cat >"$WORK/merge.sh" <<EOF
#!/bin/bash
set -euo pipefail
date +%s.%N >"$WORK/stamps/merge_start"
for k in \$(seq 0 $((TASKS - 1))); do cat "$WORK/parts/part_\$k.txt"; done >"$WORK/result.txt"
EOF
    chmod +x "$WORK/task.sh" "$WORK/merge.sh"
    for k in $(seq 0 $((TASKS - 1))); do echo "part $k"; done >"$WORK/expected.txt"
}

submit() {
    T_SUBMIT=$(now)
    ARRAY=$(sbatch --parsable --job-name=selftest --array=0-$((TASKS - 1)) --requeue \
        --ntasks=1 --cpus-per-task=1 --time=2 --output="$WORK/log/%A_%a.out" "$WORK/task.sh")
    MERGE=$(sbatch --parsable --job-name=selftest-merge --dependency=afterok:"$ARRAY" \
        --ntasks=1 --time=2 --output="$WORK/log/merge_%j.out" "$WORK/merge.sh")
    [[ $ARRAY =~ ^[0-9]+$ && $MERGE =~ ^[0-9]+$ ]] || fail "sbatch gave '$ARRAY' / '$MERGE'"
    say "array job $ARRAY ($TASKS tasks), merge job $MERGE (afterok:$ARRAY)"
}

kill_and_requeue() {
    wait_until 30 "task ${ARRAY}_$KILL starts" test -s "$WORK/stamps/start_$KILL"
    sleep 1
    timeout 10 scancel "${ARRAY}_$KILL"
    wait_until 20 "task ${ARRAY}_$KILL is CANCELLED" state_is "${ARRAY}_$KILL" CANCELLED
    [[ ! -e $WORK/parts/part_$KILL.txt ]] || fail "the cancelled task wrote its part"
    say "cancelled ${ARRAY}_$KILL part way; merge job is $(job_state "$MERGE") ($(merge_reason))"
    T_REQUEUE=$(now)
    timeout 10 scontrol requeue "${ARRAY}_$KILL"
    say "requeued ${ARRAY}_$KILL: $(job_state "${ARRAY}_$KILL")"
    # afterok on a whole array remembers a failed task even after its requeue succeeds (the merge
    # job ends in DependencyNeverSatisfied), so name the tasks one by one instead.
    local deps k
    deps=afterok
    for k in $(seq 0 $((TASKS - 1))); do deps+=":${ARRAY}_$k"; done
    timeout 10 scontrol update jobid="$MERGE" dependency="$deps"
    say "merge job's dependency set to $deps: $(merge_reason)"
}

merge_reason() { timeout 5 scontrol -o show job "$MERGE" | grep -o 'Reason=[^ ]*' | cut -d= -f2; }

wait_done() {
    wait_until 60 "merge job $MERGE completes" state_is "$MERGE" COMPLETED
    local k
    for k in $(seq 0 $((TASKS - 1))); do
        state_is "${ARRAY}_$k" COMPLETED || fail "task ${ARRAY}_$k is $(job_state "${ARRAY}_$k")"
    done
    cmp -s "$WORK/result.txt" "$WORK/expected.txt" || fail "merged result differs from the expected one"
    [[ $(wc -l <"$WORK/stamps/start_$KILL") -eq 2 ]] || fail "task $KILL did not run twice"
    ls "$WORK/log/${ARRAY}_"{0..3}.out >/dev/null || fail "per-task logs missing"
    grep -q "restart 1" "$WORK/log/${ARRAY}_$KILL.out" || fail "requeued task's log lacks restart 1"
    say "merged result equals the expected one; all $TASKS tasks COMPLETED, task $KILL ran twice"
}

# Overheads from the stamps, in seconds.
report() {
    python3 - "$WORK/stamps" "$T_SUBMIT" "$T_REQUEUE" "$TASKS" "$KILL" "$SLEEP_S" <<'EOF'
import sys, os
d, t_submit, t_requeue, n, kill, sleep_s = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), float(sys.argv[6])
rd = lambda f: [float(x) for x in open(os.path.join(d, f)).read().split()]
starts = {k: rd(f"start_{k}") for k in range(n)}
ends = {k: rd(f"end_{k}") for k in range(n)}
merge = rd("merge_start")[0]
first = [starts[k][0] - t_submit for k in range(n)]
print(f"selftest: submit -> first payload line, per task (s): " + " ".join(f"{x:.2f}" for x in first))
# With 2 cores the tasks run two at a time: a later task starts when an earlier one ends.
# First runs only: the requeued run waits for cred_expire, reported separately below.
evts = sorted(starts[k][0] for k in range(n))
endsall = sorted(e for k in range(n) for e in ends[k])
gaps = []
for s in evts:
    prev = [e for e in endsall if e <= s]
    if prev:
        gaps.append(s - max(prev))
print("selftest: end of a task -> start of a task waiting for its core (s): " + (" ".join(f"{g:.2f}" for g in gaps) or "none"))
print(f"selftest: scontrol requeue -> requeued task's first line (s): {starts[kill][1] - t_requeue:.2f}")
print(f"selftest: last part written -> merge job's first line (s): {merge - max(endsall):.2f}")
print(f"selftest: payload {sleep_s:.0f} s per task; wall from submit to merge start: {merge - t_submit:.2f} s")
EOF
}

main() {
    local t0=$SECONDS
    "$CLUSTER" start
    eval "$("$CLUSTER" env)"
    write_payloads
    submit
    kill_and_requeue
    wait_done
    report
    say "PASS in $((SECONDS - t0)) s"
}

main "$@"
