#!/usr/bin/env bash
# CI check of `slosh submit` against a real single-node Slurm (deploy/slurm/local-slurm.sh).
#
#   .ci/slurm-check.sh PATH_TO_SLOSH_BINARY
#
# 1. `slosh submit --dry-run` prints both scripts (array size, shard expression,
#    afterok dependency).
# 2. Positive case: a small study as a 4-task array plus the merge job; every task and the
#    merge must complete, and summary.parquet and every part file must be byte-identical to
#    a single-process `slosh run` of the same study.
# 3. A Saltelli study through `submit`: its merge job writes the sensitivity indices,
#    byte-identical to those of a single-process run.
# 4. Negative case: the same study through a wrapper binary whose array task 2 fails. The
#    failure detection below must report it (merge never runs: DependencyNeverSatisfied),
#    and resubmitting just that task as the guide describes must then complete the
#    results, again byte-identical.
# Exits 0 only if all of this holds. On failure it prints the job logs and the Slurm logs.
# Needs root (starts munged, slurmctld, slurmd); installs slurm-wlm + munge if missing.
set -euo pipefail

if [ $# -ne 1 ]; then
    echo "usage: $0 PATH_TO_SLOSH_BINARY" >&2
    exit 2
fi
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SLOSH=$(realpath "$1")
[ -x "$SLOSH" ] || { echo "slurm-check: $SLOSH is not executable" >&2; exit 2; }
LOCAL=$ROOT/deploy/slurm/local-slurm.sh
WAIT_TIMEOUT=${SLURM_CHECK_TIMEOUT:-300}
SHARDS=4

TMP=$(mktemp -d /tmp/slosh-slurm-check.XXXXXX)
chmod 0755 "$TMP"
export SLURM_LOCAL_DIR=$TMP/slurm-local
T0=$SECONDS

log() { echo "slurm-check [$((SECONDS - T0)) s]: $*" >&2; }

cleanup() {
    local rc=$?
    trap - EXIT INT TERM
    "$LOCAL" stop || true
    if [ "$rc" = 0 ] && [ -z "${SLURM_CHECK_KEEP:-}" ]; then
        rm -rf "$TMP"
    else
        log "kept $TMP for inspection"
    fi
    log "exit $rc"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() {
    log "FAILED: $*"
    exit 1
}

# Everything the jobs of results directory $1 logged, then the Slurm daemons' logs.
print_logs() {
    local out=$1 f
    echo "===== job logs under $out/slurm =====" >&2
    for f in "$out"/slurm/*.out; do
        [ -e "$f" ] || continue
        echo "----- $f -----" >&2
        cat "$f" >&2
    done
    for f in "$SLURM_LOCAL_DIR"/log/*.log; do
        [ -e "$f" ] || continue
        echo "----- $f (last 100 lines) -----" >&2
        tail -n 100 "$f" >&2
    done
    echo "===== end of logs =====" >&2
}

# The job ids from `slosh submit` output ("array job ID: ..." / "merge job ID: ...").
job_id() { # kind output
    sed -n "s/^$1 job \([0-9][0-9]*\):.*/\1/p" <<<"$2" | head -n1
}

# Field $2 (e.g. JobState) of every record of job $1, one per line.
job_field() {
    scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p"
}

# wait_for_jobs OUT ARRAY_ID MERGE_ID N: waits (bounded) until the array job has left
# the queue and the merge job has finished or can never run. Returns 0 if all N array
# tasks and the merge job COMPLETED with exit code 0; otherwise prints why and all logs,
# cancels the merge job if it can never run, and returns 1. Sets MERGE_NEVER_RAN=1 when
# the merge was held back by the failed dependency.
MERGE_NEVER_RAN=0
wait_for_jobs() {
    local out=$1 array=$2 merge=$3 n=$4 start=$SECONDS pending merge_q states codes
    MERGE_NEVER_RAN=0
    while :; do
        pending=$(squeue -h -j "$array" -o '%i' 2>/dev/null || true)
        merge_q=$(squeue -h -j "$merge" -o '%T %r' 2>/dev/null || true)
        if [ -z "$pending" ]; then
            [ -z "$merge_q" ] && break
            case $merge_q in
            *DependencyNeverSatisfied*)
                log "merge job $merge can never run (an array task failed): cancelling it"
                scancel "$merge" || true
                MERGE_NEVER_RAN=1
                break
                ;;
            esac
        fi
        if [ $((SECONDS - start)) -ge "$WAIT_TIMEOUT" ]; then
            log "jobs $array/$merge not finished after $WAIT_TIMEOUT s"
            squeue >&2 || true
            scancel "$array" "$merge" || true
            print_logs "$out"
            return 1
        fi
        sleep 0.5
    done
    states=$(job_field "$array" JobState | sort | uniq -c | tr -s ' ' | tr '\n' ',')
    codes=$(job_field "$array" ExitCode | sort -u | tr '\n' ' ')
    log "array job $array: states [$states] exit codes [$codes]"
    local ok=1
    [ "$(job_field "$array" JobState | grep -c '^COMPLETED$')" = "$n" ] || ok=0
    [ "$(job_field "$array" ExitCode | grep -c '^0:0$')" = "$n" ] || ok=0
    if [ "$MERGE_NEVER_RAN" = 1 ]; then
        ok=0
    else
        log "merge job $merge: $(job_field "$merge" JobState) exit $(job_field "$merge" ExitCode)"
        [ "$(job_field "$merge" JobState)" = COMPLETED ] || ok=0
        [ "$(job_field "$merge" ExitCode)" = 0:0 ] || ok=0
    fi
    if [ "$ok" = 1 ]; then
        return 0
    fi
    log "jobs of $out did not all complete"
    scontrol -o show job "$array" 2>/dev/null | tr ' ' '\n' |
        grep -E '^(ArrayTaskId|JobState|Reason|ExitCode|StdOut)=' | paste - - - - - >&2 || true
    print_logs "$out"
    return 1
}

# same_results A B: summary.parquet and every runs/part-*.parquet byte-identical.
same_results() {
    local a=$1 b=$2 f parts_a parts_b
    cmp "$a/summary.parquet" "$b/summary.parquet" || return 1
    parts_a=$(cd "$a/runs" && ls part-*.parquet)
    parts_b=$(cd "$b/runs" && ls part-*.parquet)
    if [ "$parts_a" != "$parts_b" ]; then
        echo "part files differ:" >&2
        diff <(echo "$parts_a") <(echo "$parts_b") >&2 || true
        return 1
    fi
    [ -n "$parts_a" ] || { echo "no part files in $a/runs" >&2; return 1; }
    for f in $parts_a; do
        cmp "$a/runs/$f" "$b/runs/$f" || return 1
    done
    log "$(wc -w <<<"$parts_a") part files and summary.parquet identical: $a vs $b"
}

# ---------------------------------------------------------------------------------------
cd "$TMP"
cat >study.toml <<'EOF'
name = "slurm-check"
seed = 7
replicates = 3
[maneuver]
kind = "brake-in-turn"
initial_speed_kmh = 30.0
deceleration = 3.5
radius = 50.0
duration = 8.0
[sweep]
"maneuver.radius" = [40.0, 50.0, 60.0, 80.0]
[output]
dir = "results/slurm-check"
chunk_size = 2
EOF

log "dry run"
dry=$("$SLOSH" submit study.toml --shards $SHARDS --out "$TMP/dry" --dry-run)
for needle in \
    '#SBATCH --array=0-3' \
    '--shard $((SLURM_ARRAY_TASK_ID+1))/4 --resume' \
    'sbatch --dependency=afterok:$jid merge.sh' \
    '#SBATCH --requeue' \
    'merge "$out_dir"'; do
    grep -qF -- "$needle" <<<"$dry" || fail "dry-run output lacks: $needle"$'\n'"$dry"
done
[ ! -e "$TMP/dry" ] || fail "--dry-run created $TMP/dry"

log "starting local Slurm"
"$LOCAL" start >/dev/null
eval "$("$LOCAL" env)"
log "Slurm is up"

# --- positive case -----------------------------------------------------------------------
log "submitting $SHARDS shards + merge"
sub=$("$SLOSH" submit study.toml --shards $SHARDS --out "$TMP/cluster")
echo "$sub"
A=$(job_id array "$sub")
M=$(job_id merge "$sub")
[ -n "$A" ] && [ -n "$M" ] || fail "no job ids in slosh submit output"
[ -x "$TMP/cluster/slurm/array.sbatch" ] && [ -x "$TMP/cluster/slurm/merge.sbatch" ] ||
    fail "slosh submit did not write $TMP/cluster/slurm/{array,merge}.sbatch"
wait_for_jobs "$TMP/cluster" "$A" "$M" $SHARDS || fail "cluster run did not complete"
log "cluster run complete"

log "single-process run"
rc=0
"$SLOSH" run study.toml --out "$TMP/single" --quiet || rc=$?
[ "$rc" = 0 ] || fail "single-process slosh run exited $rc"
same_results "$TMP/single" "$TMP/cluster" || fail "cluster results differ from the single-process run"

# --- a sensitivity study: the merge job ends with its indices -------------------------------
cat >saltelli.toml <<'EOF'
name = "slurm-check-saltelli"
seed = 11
[maneuver]
kind = "brake-in-turn"
initial_speed_kmh = 30.0
deceleration = 2.0
radius = 60.0
duration = 8.0
[design]
method = "saltelli"
samples = 64
[design.factors]
"maneuver.radius" = { uniform = [40.0, 120.0] }
"tank.fill" = { uniform = [0.3, 0.9] }
"maneuver.deceleration" = { uniform = [1.0, 2.5] }
[analysis]
metrics = ["lltr_max"]
resamples = 200
[output]
chunk_size = 64
EOF
log "submitting a Saltelli study in 3 shards + merge"
sub=$("$SLOSH" submit saltelli.toml --shards 3 --out "$TMP/saltelli-cluster")
echo "$sub"
A=$(job_id array "$sub")
M=$(job_id merge "$sub")
[ -n "$A" ] && [ -n "$M" ] || fail "no job ids in slosh submit output"
wait_for_jobs "$TMP/saltelli-cluster" "$A" "$M" 3 || fail "the Saltelli study did not complete"
"$SLOSH" run saltelli.toml --out "$TMP/saltelli-single" --quiet >/dev/null ||
    fail "single-process run of the Saltelli study failed"
same_results "$TMP/saltelli-single" "$TMP/saltelli-cluster" ||
    fail "the Saltelli study's cluster results differ from the single-process run"
for f in sensitivity.parquet sensitivity.png; do
    [ -s "$TMP/saltelli-cluster/$f" ] || fail "the merge job did not write $f"
done
cmp "$TMP/saltelli-single/sensitivity.parquet" "$TMP/saltelli-cluster/sensitivity.parquet" ||
    fail "the merge job's indices differ from those of the single-process run"
log "the merge job wrote the Saltelli indices, identical to the single-process run's"

# --- negative case: array task 2 fails until the marker file is removed --------------------
cat >"$TMP/failing-slosh" <<EOF
#!/bin/sh
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ -e '$TMP/fail-marker' ]; then
    echo "slurm-check: simulated failure of array task 2" >&2
    exit 3
fi
exec '$SLOSH' "\$@"
EOF
chmod +x "$TMP/failing-slosh"
touch "$TMP/fail-marker"
log "submitting with a failing array task"
sub=$(SLOSH_EXE="$TMP/failing-slosh" "$SLOSH" submit study.toml --shards $SHARDS --out "$TMP/failing")
echo "$sub"
A=$(job_id array "$sub")
M=$(job_id merge "$sub")
[ -n "$A" ] && [ -n "$M" ] || fail "no job ids in slosh submit output"
grep -qF "failing-slosh" "$TMP/failing/slurm/array.sbatch" || fail "SLOSH_EXE not used in array.sbatch"
if wait_for_jobs "$TMP/failing" "$A" "$M" $SHARDS 2>"$TMP/negative.log"; then
    cat "$TMP/negative.log" >&2
    fail "a failed array task was not detected"
fi
grep -q 'simulated failure of array task 2' "$TMP/negative.log" ||
    { cat "$TMP/negative.log" >&2; fail "failure detected, but the failed task's log was not printed"; }
[ "$MERGE_NEVER_RAN" = 1 ] || fail "merge job was not held back by the failed dependency"
[ ! -e "$TMP/failing/summary.parquet" ] || fail "merge ran although a shard failed"
[ "$(job_field "$A" JobState | grep -c '^FAILED$')" = 1 ] || fail "expected exactly one FAILED array task"
log "failed task detected and merge held back, as expected ($(wc -l <"$TMP/negative.log") lines of logs in $TMP/negative.log)"

# Recover as the guide says: resubmit only the failed task, then the merge.
rm -f "$TMP/fail-marker"
A2=$(sbatch --parsable --array=2 "$TMP/failing/slurm/array.sbatch")
A2=${A2%%;*}
M2=$(sbatch --parsable --dependency=afterok:"$A2" "$TMP/failing/slurm/merge.sbatch")
M2=${M2%%;*}
log "resubmitted task 2 as job $A2, merge as job $M2"
wait_for_jobs "$TMP/failing" "$A2" "$M2" 1 || fail "resubmitted task did not complete"
same_results "$TMP/single" "$TMP/failing" || fail "results after resubmission differ from the single-process run"

log "PASSED"
