#!/usr/bin/env bash
# Blender round trip (issue 7): Hamilton renders a three-frame sequence whose 4D slice
# moves and writes one .vdb per frame; a real Blender (Debian's 3.4, headless) imports
# the files as one volume sequence with tools/blender/import_hamilton.py, meshes the
# `surface` level set, and renders two of the frames with the scene's camera. Blender's
# alpha silhouette must match ours (the A channel of our EXR) for each frame, and the
# two frames must differ, in ours and in Blender's.
#
# Also checked, from what Blender itself reports: the grid names, the voxel size, the
# sequence length and frame offset, and which file each scene frame shows.
#
# Thresholds (a pixel is inside where alpha > 0.5; 128x96 images, a voxel is ~0.5 px;
# figures measured here with Debian's Blender 3.4.1):
# - Surface (Volume to Mesh of `surface` at 0): IoU(ours, Blender) >= 0.98 per frame,
#   stricter than the issue's 0.95 so that the half-voxel correction is tested. Both
#   sides show the zero crossing of the same trilinear field (our marcher bisects it,
#   Blender's marching cubes interpolates along voxel edges) and differ only by
#   sub-voxel placement and pixel filtering: measured 0.996 (frame 2) and 0.995
#   (frame 4); without the -voxel/2 move 0.958 and 0.954, a mirrored or rotated camera
#   far less.
# - Fog (Principled Volume on `density`, 200 per world unit): IoU >= 0.97. The fog's
#   half-opacity outline lies within a fraction of a voxel of the zero crossing:
#   measured 0.988 and 0.983; without the -voxel/2 move 0.954 and 0.951.
# - IoU(frame 2, frame 4) <= 0.90 in ours and in Blender's: the slice moves by 0.6
#   between them, which changes the outline far more than the renderers disagree;
#   measured 0.596 in both.
# - Blender's frame 2 must match our frame 2 better than our frame 4 (the frame
#   mapping is right, not merely some frame of the sequence); measured 0.996 vs 0.595.
#
# Usage: blender_roundtrip_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR  (exit 77: skipped)
set -euo pipefail

hamilton=$1
src=$2
build=$3

if ! command -v blender >/dev/null 2>&1; then
    echo "blender_roundtrip: skipped: blender is not installed (tools/setup.sh installs it)"
    exit 77
fi
for tool in oiiotool python3; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "blender_roundtrip: $tool is missing (tools/setup.sh installs it)" >&2
        exit 1
    fi
done

work=$(mktemp -d "$build/blender_roundtrip.XXXXXX")
keep() { echo "blender_roundtrip: files kept in $work" >&2; }
trap keep ERR

width=128
height=96
# An oblique camera, so that a mirrored, transposed or +z-up camera cannot pass.
campos=(1.4 1.1 -2.6)
lookat=(0 0 0)
up=(0 1 0)
fov=45
toml() { local IFS=,; echo "[$*]"; }
camera=(--camera-position "${campos[@]}" --look-at "${lookat[@]}" --up "${up[@]}" --fov "$fov")

cat > "$work/scene.toml" <<EOF
# Blender round trip: the classic constant, the slice sweeping from -0.3 to 0.3 over
# frames 2-4, a coarse volume (0.03 world units per voxel) so the test stays quick.
[fractal]
c = [-0.291, -0.399, 0.339, 0.437]
slice = 0.0
max_iterations = 10

[volume]
bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]
voxel_size = 0.03
band = 3

[camera]
position = $(toml "${campos[@]}")
look_at = $(toml "${lookat[@]}")
up = $(toml "${up[@]}")
fov = $fov

[render]
width = $width
height = $height
samples = 1
shadows = false

[output]
image = "ours/frame.####.exr"

[animation]
frames = [2, 4]
fps = 24
[[animation.track]]
target = "fractal.slice"
interpolation = "linear"
keys = [{ frame = 2, value = -0.3 }, { frame = 4, value = 0.3 }]
EOF

mkdir -p "$work/ours" "$work/vdb" "$work/blender"
if ! "$hamilton" render "$work/scene.toml" --frames 2-4 --vdb "$work/vdb/julia_####.vdb" \
        --output "$work/ours/frame.####.exr" > "$work/render.out" 2> "$work/render.log"; then
    cat "$work/render.log" >&2
    keep
    exit 1
fi
for f in 2 3 4; do
    for file in "$work/vdb/julia_000$f.vdb" "$work/ours/frame.000$f.exr"; do
        [ -s "$file" ] || { echo "blender_roundtrip: hamilton render wrote no $file" >&2; exit 1; }
    done
done

# Blender: import all three files as one sequence, render frames 2 and 4, as a meshed
# surface and as fog.
blender -b --factory-startup --python-exit-code 1 \
    --python "$src/tools/blender/import_hamilton.py" -- \
    --vdb-dir "$work/vdb" --mode surface \
    "${camera[@]}" \
    --width $width --height $height --samples 8 --threads 2 \
    --frame 2 4 --output "$work/blender/frame.####.png" \
    --report "$work/report.json" --save-blend "$work/roundtrip.blend" \
    > "$work/blender.log" 2>&1 || { tail -40 "$work/blender.log" >&2; exit 1; }

blender -b --factory-startup --python-exit-code 1 \
    --python "$src/tools/blender/import_hamilton.py" -- \
    --vdb-dir "$work/vdb" --mode fog --density-scale 200 \
    "${camera[@]}" \
    --width $width --height $height --samples 8 --threads 2 \
    --frame 2 4 --output "$work/blender/fog.####.png" \
    > "$work/blender_fog.log" 2>&1 || { tail -40 "$work/blender_fog.log" >&2; exit 1; }

# Our EXR has N.X, P.X ... channels, which Blender reads as render layers, not as a
# plain image; copy its A channel into an RGBA image first.
for f in 2 4; do
    oiiotool "$work/ours/frame.000$f.exr" --ch "R=A,G=A,B=A,A=A" -d float -o "$work/ours/alpha.000$f.exr"
done

blender -b --factory-startup --python-exit-code 1 \
    --python "$src/tests/blender/silhouette_iou.py" -- --threshold 0.5 \
    --pair frame2 "$work/ours/alpha.0002.exr" "$work/blender/frame.0002.png" \
    --pair frame4 "$work/ours/alpha.0004.exr" "$work/blender/frame.0004.png" \
    --pair fog2 "$work/ours/alpha.0002.exr" "$work/blender/fog.0002.png" \
    --pair fog4 "$work/ours/alpha.0004.exr" "$work/blender/fog.0004.png" \
    --pair ours_2_vs_4 "$work/ours/alpha.0002.exr" "$work/ours/alpha.0004.exr" \
    --pair blender_2_vs_4 "$work/blender/frame.0002.png" "$work/blender/frame.0004.png" \
    --pair ours4_vs_blender2 "$work/ours/alpha.0004.exr" "$work/blender/frame.0002.png" \
    --json "$work/iou.json" > "$work/iou.log" 2>&1 || { cat "$work/iou.log" >&2; exit 1; }
grep '^iou ' "$work/iou.log"

python3 - "$work/report.json" "$work/iou.json" <<'EOF'
import json, sys
report = json.load(open(sys.argv[1]))
iou = {k: v["iou"] for k, v in json.load(open(sys.argv[2])).items()}
failures = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)

check(report["grids"] == ["density", "iterations", "surface"],
      "Blender reads grids density, iterations, surface: %s" % report["grids"])
check(all(abs(h - 0.03) < 1e-6 for h in report["voxel_size"]),
      "voxel size 0.03 on each axis: %s" % report["voxel_size"])
check(report["is_sequence"] and report["frame_duration"] == 3,
      "one sequence of 3 frames: is_sequence %s, frame_duration %d"
      % (report["is_sequence"], report["frame_duration"]))
check(report["imported_frame_start"] == 1 and report["frame_offset"] == 1,
      "Blender's importer: start 1, offset 1 (first file julia_0002): start %d, offset %d"
      % (report["imported_frame_start"], report["frame_offset"]))
check(report["frame_start"] == 2, "the script sets start 2: %d" % report["frame_start"])
shown = {e["frame"]: e["file"] for e in report["frames"]}
check(shown == {2: "julia_0002.vdb", 4: "julia_0004.vdb"},
      "scene frame N shows julia_000N.vdb: %s" % shown)
check(all(abs(c + 0.015) < 1e-6 for c in report["volume_location"]),
      "volume moved by -voxel/2: %s" % report["volume_location"])
for f in ("frame2", "frame4"):
    check(iou[f] >= 0.98, "%s: IoU(ours, Blender surface) = %.4f >= 0.98" % (f, iou[f]))
for f in ("fog2", "fog4"):
    check(iou[f] >= 0.97, "%s: IoU(ours, Blender fog) = %.4f >= 0.97" % (f, iou[f]))
for k in ("ours_2_vs_4", "blender_2_vs_4"):
    check(iou[k] <= 0.90, "%s: IoU = %.4f <= 0.90 (the slice moved)" % (k, iou[k]))
check(iou["frame2"] > iou["ours4_vs_blender2"] + 0.05,
      "Blender's frame 2 matches our frame 2 (%.4f) better than our frame 4 (%.4f)"
      % (iou["frame2"], iou["ours4_vs_blender2"]))
sys.exit(1 if failures else 0)
EOF

trap - ERR
rm -rf "$work"
echo "blender_roundtrip: passed"
