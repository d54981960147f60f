#!/usr/bin/env bash
# The repository holds sources, studies and small results only: no tracked file over 1 MB
# outside the two figure folders (results/paper/, docs/figures/), and no package or archive
# (.whl, .tar.gz, .tgz, .zip, .egg) at all. Exit 1 naming every offender.
set -euo pipefail
cd "$(dirname "$0")/.."
bad=0
while IFS= read -r -d '' f; do
    [ -f "$f" ] || continue
    case "$f" in
        results/paper/* | docs/figures/*) ;;
        *)
            size=$(stat -c %s "$f")
            if [ "$size" -gt 1048576 ]; then
                echo "tree-check: $f is $size bytes (over 1 MB outside results/paper/ and docs/figures/)" >&2
                bad=1
            fi
            ;;
    esac
    case "$f" in
        *.whl | *.tar.gz | *.tgz | *.zip | *.egg)
            echo "tree-check: $f is a package or archive; install it from its index instead" >&2
            bad=1
            ;;
    esac
done < <(git ls-files -z)
[ "$bad" = 0 ] && echo "tree-check: no stray files"
exit "$bad"
