#!/usr/bin/env bash
# The Python side (docs/python.md): slosh.evaluate's tests, then each recipe on a small sample,
# checking that it agrees with slosh's own analysis; in fresh virtual environments installed
# from the package index, with every result in a temporary folder.
#
#   bash .ci/python-recipes.sh target/release/slosh
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# = 1 ] || { echo "usage: $0 SLOSH_BINARY" >&2; exit 2; }
bin=$(realpath "$1")
"$bin" evaluate --help >/dev/null
export SLOSH_BIN="$bin"
tmp=$(mktemp -d)
uq_install=
cleanup() {
    if [ -n "$uq_install" ]; then kill "$uq_install" 2>/dev/null || true; fi
    rm -rf "$tmp"
}
trap cleanup EXIT
export TMPDIR="$tmp" # the recipes' studies and results folders (Python's tempfile)

echo "== virtual environments (UQpy 4.2.1 pins numpy 1.26, SALib 1.6 needs numpy 2: two of them)"
python3 -m venv "$tmp/uq"
"$tmp/uq/bin/pip" install -q -r python/requirements-uqpy.txt >"$tmp/uq.log" 2>&1 &
uq_install=$!
python3 -m venv "$tmp/py"
"$tmp/py/bin/pip" install -q -r python/requirements.txt

export PYTHONDONTWRITEBYTECODE=1 # no __pycache__ in the repository

echo "== slosh.evaluate's tests"
"$tmp/py/bin/python" -m unittest discover -s python/tests

# Run a recipe, show what it prints and require its agreement line.
recipe() {
    local want=$1
    shift
    "$@" | tee "$tmp/out.txt"
    grep -q "$want" "$tmp/out.txt" || { echo "python-recipes: no line '$want'" >&2; exit 1; }
}

echo "== recipes"
recipe '^salib_sobol: agree: all 12 indices' "$tmp/py/bin/python" python/recipes/salib_sobol.py --samples 256
recipe '^openturns_subset: agree:' "$tmp/py/bin/python" python/recipes/openturns_subset.py --samples 1000
wait "$uq_install" || { cat "$tmp/uq.log"; exit 1; }
recipe '^uqpy_runmodel: identical:' "$tmp/uq/bin/python" python/recipes/uqpy_runmodel.py --samples 10
echo "python-recipes: tests and recipes pass"
