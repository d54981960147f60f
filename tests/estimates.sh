#!/usr/bin/env bash
# `slosh check`'s time estimate against the measured time of `slosh run`, study by study:
#
#   bash tests/estimates.sh [BIN] [STUDY.toml ...]     (default: every shipped grid, random
#                                                      and sensitivity study, and bench-small)
#
# Prints a row per study: the estimate, the run's elapsed time (manifest.json) and their
# ratio. Subset studies are left out: their estimate is an upper bound (every level run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$(realpath "${1:-$root/target/release/slosh}")
shift || true
studies=("$@")
if [ ${#studies[@]} -eq 0 ]; then
  for s in "$root"/studies/*.toml "$root"/studies/throughput/*.toml; do
    grep -q 'method = "subset"' "$s" || studies+=("$s")
  done
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seconds() { # "12 s" | "3.4 min" | "1.2 h" -> seconds
  awk '{ v = $1; u = $2; if (u == "min") v *= 60; else if (u == "h") v *= 3600; print v }'
}
printf '%-34s %10s %10s %7s\n' study estimate measured ratio
for s in "${studies[@]}"; do
  est=$("$bin" check "$s" | sed -n 's/^  estimated run time: \([0-9.e+-]* [a-z]*\) .*/\1/p' | seconds)
  "$bin" run "$s" --out "$work/out" --quiet 2>/dev/null
  got=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['timings']['elapsed_s'])" "$work/out/manifest.json")
  rm -rf "$work/out"
  printf '%-34s %10.3g %10.3g %7.2f\n' "${s#"$root"/}" "$est" "$got" "$(awk -v a="$est" -v b="$got" 'BEGIN { print a / b }')"
done
