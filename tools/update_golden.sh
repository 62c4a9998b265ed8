#!/usr/bin/env bash
# Regenerates golden reference images (tests/golden/ref/NAME.exr) deliberately.
# Never run by the build or the tests: a reference changes only after a person has
# looked at how the new render differs and decided the change is intended.
#
# Usage: tools/update_golden.sh [--build DIR] [--force] NAME... | --all
#   NAME     a golden case (classic, classic-direct, slice-sweep-f40, turntable-f20)
#   --all    every case
#   --build  the build folder holding the hamilton binary (default: build)
#   --force  replace a reference even when the new render is identical
#
# For each case it renders the frame with the same arguments as the test
# (tests/golden/golden_lib.sh), prints `hamilton diff` of the old reference against
# the new render and writes an HTML report of it under BUILD/golden-update/NAME/,
# then replaces the reference. Afterwards: open the report, run the golden tests
# (ctest -R golden/), and commit the references saying why they changed.
set -euo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
build="$src/build"
force=0
names=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --build) build=$(cd "$2" && pwd); shift 2 ;;
        --force) force=1; shift ;;
        --all) names+=(ALL); shift ;;
        -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "update_golden: unknown option $1" >&2; exit 2 ;;
        *) names+=("$1"); shift ;;
    esac
done
# shellcheck source=../tests/golden/golden_lib.sh
source "$src/tests/golden/golden_lib.sh"
if [[ ${#names[@]} -eq 0 ]]; then
    echo "usage: tools/update_golden.sh [--build DIR] [--force] NAME... | --all" >&2
    echo "cases: $golden_cases" >&2
    exit 2
fi
[[ "${names[0]}" == ALL ]] && read -r -a names <<<"$golden_cases"

hamilton="$build/hamilton"
if [[ ! -x "$hamilton" ]]; then
    echo "update_golden: no $hamilton; build first (cmake --build $build --target hamilton)" >&2
    exit 2
fi

mkdir -p "$src/tests/golden/ref"
for name in "${names[@]}"; do
    golden_case_args "$name" >/dev/null || { echo "update_golden: unknown case '$name' (cases: $golden_cases)" >&2; exit 2; }
    work="$build/golden-update/$name"
    rm -rf "$work"
    mkdir -p "$work"
    golden_render "$hamilton" "$src" "$name" "$work/new.exr"
    ref="$src/tests/golden/ref/$name.exr"
    if [[ -f "$ref" ]]; then
        code=0
        "$hamilton" diff "$ref" "$work/new.exr" --report "$work/report" \
            --diff-image "$work/diff.png" >"$work/diff.txt" 2>/dev/null || code=$?
        echo "== $name: old reference vs new render (exit $code):"
        cat "$work/diff.txt"
        if [[ $code -eq 0 && $force -eq 0 ]]; then
            echo "== $name: unchanged; reference kept"
            continue
        fi
        echo "== $name: look at $work/report/index.html before committing"
    else
        echo "== $name: new reference"
    fi
    cp "$work/new.exr" "$ref"
    echo "== $name: wrote $ref ($(stat -c %s "$ref") bytes)"
done
echo "Now run the golden tests (ctest -R golden/) and commit tests/golden/ref/ saying why the references changed."
