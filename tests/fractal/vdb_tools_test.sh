#!/usr/bin/env bash
# hamilton volume writes a .vdb that OpenVDB's own tools read: vdb_print shows the
# three grids with their classes and our metadata, vdb_render ray-traces `surface`
# as a level set and sees the fractal (lit pixels in the middle of the image).
# Arguments: HAMILTON_BIN SOURCE_DIR BUILD_DIR. No skip: tools/setup.sh installs the
# tools with the build dependencies (libopenvdb-tools), so their absence fails.
set -euo pipefail
hamilton=$1 source=$2
command -v vdb_print >/dev/null || { echo "FAIL: vdb_print not installed (tools/setup.sh installs libopenvdb-tools)"; exit 1; }
command -v vdb_render >/dev/null || { echo "FAIL: vdb_render not installed (tools/setup.sh installs libopenvdb-tools)"; exit 1; }
# No dot in the directory name: vdb_render takes the extension after the first dot.
work=$(mktemp -d "${TMPDIR:-/tmp}/hamilton_vdb_XXXXXX")
trap 'rm -rf "$work"' EXIT

"$hamilton" volume "$source/scenes/classic.toml" --output "$work/julia.vdb" --frame 1 \
    --set volume.voxel_size=0.0234375 --set fractal.slice=0.1 --half 2>"$work/stderr"
grep -q "active voxels" "$work/stderr"
[ -s "$work/julia.vdb" ]
# The size it reports is the file's (to the 0.1 MiB it prints), not the grids' memory.
reported=$(sed -n 's/.* \([0-9.]*\) MiB file (.*/\1/p' "$work/stderr")
actual=$(awk -v b="$(stat -c %s "$work/julia.vdb")" 'BEGIN { printf "%.1f", b / 1048576 }')
[ -n "$reported" ] && [ "$reported" = "$actual" ] || { echo "reported '$reported' MiB, the file has $actual MiB: $(cat "$work/stderr")"; exit 1; }
ls -a "$work" | grep -q '\.tmp' && { echo "temporary file left behind"; exit 1; }

vdb_print -l "$work/julia.vdb" >"$work/print"
# The class of grid NAME: the "class:" line of its block in vdb_print -l.
grid_class() { awk -v n="Name: $1" '$0 == n {on = 1; next} /^Name: / {on = 0} on && /^ *class: / {sub(/^ *class: /, ""); print}' "$work/print"; }
[ "$(grid_class surface)" = "level set" ]
[ "$(grid_class density)" = "fog volume" ]
[ "$(grid_class iterations)" = "unknown" ]
grep -q '^Name: iterations' "$work/print"
grep -q '^creator: hamilton ' "$work/print"
grep -q '^slice: 0.1' "$work/print"
grep -q '^frame: 1' "$work/print"
grep -q '^max_iterations: 10' "$work/print"
[ "$(grep -c '^Name: ' "$work/print")" -eq 3 ]

vdb_render "$work/julia.vdb" "$work/out.ppm" -name surface -res 64x48 -translate 0,0,4 -lookat 0,0,0 -cpus 1
# P6 header (3 lines), then RGB bytes: count lit pixels overall and at the centre.
python3 - "$work/out.ppm" <<'PY'
import sys
data = open(sys.argv[1], 'rb').read()
magic, size, maxval, pixels = data.split(b'\n', 3)
w, h = map(int, size.split())
assert magic == b'P6' and len(pixels) == 3 * w * h
lit = [any(pixels[3 * i:3 * i + 3]) for i in range(w * h)]
centre = sum(lit[(y * w + x)] for y in range(h // 3, 2 * h // 3) for x in range(w // 3, 2 * w // 3))
print(f"{sum(lit)} of {w * h} pixels lit, {centre} in the middle ninth")
assert sum(lit) > 0.1 * w * h, "the level set should cover part of the image"
assert sum(lit) < 0.9 * w * h, "the background should show around the fractal"
assert centre > 0.5 * (w // 3) * (h // 3), "the fractal should fill the middle of the image"
PY

# output.grids: only the grids asked, as vdb_print sees them (surface always first
# in the file); density's values are stored as half floats, surface's as float.
"$hamilton" volume "$source/scenes/classic.toml" --output "$work/fog.vdb" \
    --set volume.voxel_size=0.0234375 --set 'output.grids=["density","surface"]' 2>"$work/stderr_fog"
vdb_print -l "$work/fog.vdb" >"$work/print_fog"
[ "$(grep '^Name: ' "$work/print_fog" | sort | tr '\n' ' ')" = "Name: density Name: surface " ] ||
    { echo "expected grids density and surface: $(grep '^Name: ' "$work/print_fog")"; exit 1; }
grep -q '^ *is_saved_as_half_float: true' "$work/print_fog"
[ "$(grep -c '^ *is_saved_as_half_float: true' "$work/print_fog")" -eq 1 ] ||
    { echo "expected density alone saved as half: $(grep half "$work/print_fog")"; exit 1; }
