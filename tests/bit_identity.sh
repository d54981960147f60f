#!/usr/bin/env bash
# Bit identity of two builds of slosh on every shipped study.
#
#   tests/bit_identity.sh OLD_SLOSH NEW_SLOSH [STUDY.toml ...]
#
# Runs each study (default: every file under studies/) with both binaries, draws its default
# figure and prints its summary table, then compares the results folders file by file:
# every part, summary, analysis output and figure must be byte-identical. The manifests
# differ only in their timings, the binary's path and the results folder, which are
# removed before they are compared. Exit status 0 when everything is identical, 1 otherwise.
# A restructuring of the code that must not change any result is checked with it, e.g.
#
#   git worktree add /tmp/slosh-before <commit> && (cd /tmp/slosh-before && cargo build --release)
#   cargo build --release && tests/bit_identity.sh /tmp/slosh-before/target/release/slosh target/release/slosh
set -euo pipefail

if [ $# -lt 2 ]; then
    sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
old=$(realpath "$1")
new=$(realpath "$2")
shift 2
cd "$(dirname "$0")/.."
if [ $# -gt 0 ]; then
    studies=("$@")
else
    mapfile -t studies < <(find studies -name '*.toml' | sort)
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The manifest without what legitimately differs between two runs.
normalised_manifest() {
    python3 - "$1" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items()
                if k not in ("timings", "started", "finished", "elapsed_s", "wall_s", "out", "dir", "command", "binary", "host")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(m), sort_keys=True, indent=1))
PY
}

run_one() { # binary, study, out: from inside `out`, so that both runs name the same paths
    local bin=$1 study=$2 out=$3
    (
        cd "$out"
        "$bin" run "$study" --out r --quiet --threads 2 >run.txt 2>&1 || echo "exit $?" >>run.txt
        if [ -d r ]; then
            "$bin" show r --csv >show.csv 2>&1 || true
            "$bin" plot r --out figure.png >/dev/null 2>&1 || true
        fi
    )
}

failed=0
for study in "${studies[@]}"; do
    a="$work/old/$(basename "$study" .toml)"
    b="$work/new/$(basename "$study" .toml)"
    mkdir -p "$a" "$b"
    run_one "$old" "$(realpath "$study")" "$a"
    run_one "$new" "$(realpath "$study")" "$b"
    differences=()
    while IFS= read -r -d '' f; do
        rel=${f#"$a"/}
        case "$rel" in
            run.txt) continue ;; # progress and timings
            */manifest.json)
                if ! cmp -s <(normalised_manifest "$f") <(normalised_manifest "$b/$rel"); then
                    differences+=("$rel")
                fi
                continue ;;
            */.slosh*.lock) continue ;;
        esac
        if [ ! -f "$b/$rel" ] || ! cmp -s "$f" "$b/$rel"; then
            differences+=("$rel")
        fi
    done < <(find "$a" -type f -print0)
    while IFS= read -r -d '' f; do
        rel=${f#"$b"/}
        [ -f "$a/$rel" ] || differences+=("$rel (only in the new run)")
    done < <(find "$b" -type f -print0)
    files=$(find "$a" -type f | wc -l)
    if [ ${#differences[@]} -eq 0 ]; then
        echo "identical  $study ($files files)"
    else
        failed=1
        echo "DIFFERENT  $study: ${differences[*]}"
    fi
done
exit $failed
