#!/usr/bin/env bash
# `slosh evaluate` against `slosh run` on the same 10^4 runs, process start included: 5
# alternating rounds of each, medians of the wall times and their ratio.
#
#   bash studies/throughput/evaluate/bench.sh [BIN] [POINTS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(realpath "${1:-$here/../../../target/release/slosh}")
n=${2:-10000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here/base.toml" "$here/points.toml" "$work/"
# A deterministic lattice over radius 40-120 m, fill 0.3-0.9 and deceleration 2-5 m/s^2
# (the additive recurrence of the plastic number: well spread, no random generator needed).
awk -v n="$n" 'BEGIN {
  print "maneuver.radius,tank.fill,maneuver.deceleration"
  g = 1.32471795724474602596; a1 = 1 / g; a2 = 1 / (g * g); a3 = 1 / (g * g * g)
  for (i = 1; i <= n; i++) {
    u1 = (0.5 + a1 * i) % 1; u2 = (0.5 + a2 * i) % 1; u3 = (0.5 + a3 * i) % 1
    printf "%.6f,%.6f,%.6f\n", 40 + 80 * u1, 0.3 + 0.6 * u2, 2 + 3 * u3
  }
}' > "$work/X.csv"
cd "$work"
wall() { /usr/bin/time -f %e "$@" 2>&1 >/dev/null | tail -n 1; }
run_times=(); eval_times=()
for round in 1 2 3 4 5; do
  rm -rf out
  run_times+=("$(wall "$bin" run points.toml --out out --quiet)")
  rm -f Y.csv
  eval_times+=("$(wall "$bin" evaluate base.toml --points X.csv --out Y.csv --quiet)")
done
median() { printf '%s\n' "$@" | sort -g | sed -n 3p; }
r=$(median "${run_times[@]}"); e=$(median "${eval_times[@]}")
echo "runs: $n"
echo "slosh run      wall s: ${run_times[*]}  median $r  ($(awk -v n="$n" -v t="$r" 'BEGIN { printf "%.0f", n / t }') runs/s)"
echo "slosh evaluate wall s: ${eval_times[*]}  median $e  ($(awk -v n="$n" -v t="$e" 'BEGIN { printf "%.0f", n / t }') runs/s)"
echo "evaluate / run throughput: $(awk -v r="$r" -v e="$e" 'BEGIN { printf "%.2f", r / e }')"
