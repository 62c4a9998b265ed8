#!/usr/bin/env bash
# Blender imports our meshes (issue 16): `hamilton mesh` writes one frame of the classic
# set as PLY, OBJ and STL (adaptivity 0.1, so quads and triangles); a real Blender
# (Debian's 3.4, headless) imports each with its own importer, and mesh_import.py
# checks, from Blender's bmesh: the vertex and face counts against ours (STL: two
# triangles per quad; Blender welds STL corners by position), every edge manifold and
# contiguous, no boundary edge, and the signed volume against ours (1e-3 relative).
#
# Usage: mesh_import_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR  (exit 77: skipped)
set -euo pipefail
hamilton=$1 src=$2 build=$3

if ! command -v blender > /dev/null 2>&1; then
    echo "mesh_import: skipped: blender is not installed (tools/setup.sh installs it)"
    exit 77
fi
work=$(mktemp -d "$build/mesh_import.XXXXXX")
trap 'echo "mesh_import: files kept in $work" >&2' ERR

for ext in ply obj stl; do
    "$hamilton" mesh "$src/scenes/classic.toml" --set volume.voxel_size=0.03 --adaptivity 0.1 --normals \
        --check --output "$work/classic.$ext" 2> "$work/$ext.log"
    cat "$work/$ext.log"
    # "hamilton: mesh: frame 1: watertight: P points, T triangles, Q quads, E edges (...), signed volume V"
    read -r points triangles quads volume <<< "$(sed -n 's/.*: \([0-9]*\) points, \([0-9]*\) triangles, \([0-9]*\) quads, .*signed volume \(.*\)$/\1 \2 \3 \4/p' "$work/$ext.log" | tail -1)"
    [ -n "$volume" ] || { echo "mesh_import: no --check line for .$ext" >&2; exit 1; }
    faces=$((triangles + quads))
    [ "$ext" == stl ] && faces=$((triangles + 2 * quads))
    [ "$quads" -gt 0 ] && [ "$triangles" -gt 0 ] || { echo "mesh_import: expected quads and triangles" >&2; exit 1; }
    rc=0
    blender -b --factory-startup --python-exit-code 1 --python "$src/tests/blender/mesh_import.py" -- \
        "$work/classic.$ext" "$points" "$faces" "$volume" > "$work/blender-$ext.log" 2>&1 || rc=$?
    grep -E "^mesh_import|Error" "$work/blender-$ext.log" || true
    [ "$rc" == 0 ] || { echo "mesh_import: Blender failed on .$ext (exit $rc)" >&2; exit 1; }
    sed -n "s/^mesh_import: box $ext //p" "$work/blender-$ext.log" > "$work/box-$ext"
done
# With the importers' defaults every format lands in one place: the same box in
# Blender's world (to 1e-4 world units: the files round-trip floats; OBJ is Y-up and
# its importer converts it, so ours writes it for that conversion).
for ext in obj stl; do
    paste "$work/box-ply" "$work/box-$ext" | awk -v e="$ext" '{
        for (i = 1; i <= 6; ++i) { d = $i - $(i + 6); if (d < 0) d = -d; if (d > 1e-4) bad = 1 }
        if (bad || NF != 12) { print "mesh_import: ." e " lands at " $7 " " $8 " " $9 " .. " $10 " " $11 " " $12 ", the PLY at " $1 " " $2 " " $3 " .. " $4 " " $5 " " $6 > "/dev/stderr"; exit 1 } }' ||
        exit 1
done
rm -rf "$work"
echo "mesh_import: PLY, OBJ and STL import into Blender with our counts, manifold, in one place"
