#!/usr/bin/env bash
# The scale table of docs/performance.md: `slosh run` of grid-1e5, grid-1e6 and grid-1e7 on
# this machine (wall time and peak memory from /usr/bin/time -v, disk from du), then, with
# --slurm, grid-1e7 as 4 array tasks and a merge job on the single-node Slurm of
# deploy/slurm/local-slurm.sh (needs root; wall time from submission to the merge's end, each
# task's peak memory through a wrapper that runs slosh under /usr/bin/time).
#
#   bash studies/throughput/scale/measure.sh [BIN] [--slurm]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
bin=$(realpath "${1:-$root/target/release/slosh}")
slurm=${2:-}
work=$(mktemp -d /tmp/slosh-scale.XXXXXX)
chmod 0755 "$work"
trap 'rm -rf "$work"' EXIT
printf '%-10s %9s %10s %12s %10s %10s\n' study runs "wall (s)" "peak (MiB)" "parts" "summary"
for n in 1e5 1e6 1e7; do
  out="$work/$n"
  /usr/bin/time -v "$bin" run "$here/grid-$n.toml" --out "$out" --quiet 2>"$work/time.$n" >/dev/null
  runs=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['runs'])" "$out/manifest.json")
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/time.$n" |
    awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time.$n")
  printf '%-10s %9s %10.1f %12.0f %10s %10s\n' "grid-$n" "$runs" "$wall" "$((rss / 1024))" \
    "$(du -sh "$out/runs" | cut -f1)" "$(du -sh "$out/summary.parquet" | cut -f1)"
  rm -rf "$out"
done
[ "$slurm" = --slurm ] || exit 0

local_slurm=$root/deploy/slurm/local-slurm.sh
export SLURM_LOCAL_DIR=$work/slurm-local
"$local_slurm" start >/dev/null
trap '"$local_slurm" stop >/dev/null || true; rm -rf "$work"' EXIT
eval "$("$local_slurm" env)"
cat >"$work/timed-slosh" <<WRAP
#!/bin/sh
exec /usr/bin/time -f %M -o "$work/rss.\${SLURM_ARRAY_TASK_ID:-merge}" "$bin" "\$@"
WRAP
chmod +x "$work/timed-slosh"
start=$(date +%s.%N)
sub=$(SLOSH_EXE="$work/timed-slosh" "$bin" submit "$here/grid-1e7.toml" --shards 4 --out "$work/cluster" 2>/dev/null)
merge=$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$sub")
while squeue -h -j "$merge" 2>/dev/null | grep -q .; do sleep 1; done
end=$(date +%s.%N)
[ -s "$work/cluster/summary.parquet" ] || { echo "the Slurm run did not complete" >&2; exit 1; }
peak=$(cat "$work"/rss.[0-9]* | sort -n | tail -1)
printf '%-10s %9s %10.1f %12.0f %10s %10s  (4 array tasks + merge on local Slurm; peak of a task; merge %s MiB)\n' \
  "grid-1e7" 10000000 "$(awk -v a="$start" -v b="$end" 'BEGIN { print b - a }')" "$((peak / 1024))" \
  "$(du -sh "$work/cluster/runs" | cut -f1)" "$(du -sh "$work/cluster/summary.parquet" | cut -f1)" \
  "$(( $(cat "$work/rss.merge") / 1024 ))"
