# Polling helpers shared by cluster-test.sh and selftest.sh (sourced, not run). The caller
# defines `fail MESSAGE` and may set POLL_INTERVAL (seconds between polls, default 0.2).

# wait_until SECONDS WHAT CMD...: poll CMD until it succeeds, for at most SECONDS of wall time.
wait_until() {
    local limit=$1 what=$2
    shift 2
    local end=$((SECONDS + limit))
    until "$@"; do
        ((SECONDS < end)) || fail "timed out after ${limit} s waiting until $what"
        sleep "${POLL_INTERVAL:-0.2}"
    done
}

# The JobState of a job or array task as scontrol reports it (no accounting, so no sacct).
job_state() {
    timeout 5 scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n 1 | cut -d= -f2
}
state_is() { [[ $(job_state "$1") == "$2" ]]; }
