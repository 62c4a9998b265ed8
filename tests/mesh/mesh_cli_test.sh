#!/usr/bin/env bash
# hamilton mesh end to end (issue 16): a sequence of meshes, --resume, the messages of
# bad arguments exactly, a full disk (as root), and Ctrl-C.
#   bash mesh_cli_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin mesh_cli_test tests/mesh/cli "$@"
expect_rc() { # expect_rc WANT EXACT-STDERR-LINE DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1"
  grep -qxF -- "$2" err.txt || fail "$3: stderr lacks the line [$2]: $(cat err.txt)"
}
# PLY counts from the header; the file size they imply (x y z float, faces "uchar int").
ply_counts() { sed -n '/^end_header/q;p' "$1" | awk '/^element vertex/{v=$3}/^element face/{f=$3}END{print v, f}'; }

# A small, quick scene: 48 voxels across, the slice moving over three frames.
cat > tiny.toml <<'TOML'
[fractal]
c = [-0.291, -0.399, 0.339, 0.437]
[volume]
voxel_size = 0.0625
[animation]
frames = [1, 3]
[[animation.track]]
target = "fractal.slice"
keys = [{ frame = 1, value = -0.2 }, { frame = 3, value = 0.2 }]
TOML

# 1. A sequence: one PLY per frame, whole, different frames different meshes.
"$bin" mesh tiny.toml --frames 1-3 --output seq/m.####.ply --normals --check > out.txt 2> err.txt \
  || fail "mesh a sequence: $(cat err.txt)"
[ -s out.txt ] && fail "mesh wrote to stdout: $(cat out.txt)"
for f in 1 2 3; do
  [ -s seq/m.000$f.ply ] || fail "frame $f missing"
  grep -q "frame $f: watertight" err.txt || fail "frame $f not reported watertight: $(cat err.txt)"
done
grep -qxF "hamilton: mesh: 3 frames (3 meshed, 0 skipped)" <(sed 's/ in .*//' err.txt) || fail "summary: $(tail -1 err.txt)"
cmp -s seq/m.0001.ply seq/m.0003.ply && fail "frames 1 and 3 are the same mesh"
read -r v f <<< "$(ply_counts seq/m.0002.ply)"
[ "$v" -gt 100 ] && [ "$f" -gt 100 ] || fail "frame 2 has $v vertices, $f faces"
grep -q "^property float nx" seq/m.0002.ply || fail "no normals in the PLY"
grep -q "^property float iterations" seq/m.0002.ply || fail "no iterations in the PLY"
grep -aq "^comment hamilton .* mesh [0-9a-f]\{16\} frame 2$" seq/m.0002.ply || fail "tag of frame 2: $(grep -a ^comment seq/m.0002.ply)"
no_temporaries seq "the sequence"

# 2. --resume skips complete frames, redoes a cut one, and never keeps a mesh made
#    with other settings.
before=$(stat -c %Y.%s seq/m.0001.ply)
"$bin" mesh tiny.toml --frames 1-3 --output seq/m.####.ply --normals --resume > /dev/null 2> err.txt || fail "resume"
grep -q "(0 meshed, 3 skipped)" err.txt || fail "resume of a complete sequence: $(cat err.txt)"
size=$(stat -c %s seq/m.0002.ply); head -c $((size - 1)) seq/m.0002.ply > cut && mv cut seq/m.0002.ply
"$bin" mesh tiny.toml --frames 1-3 --output seq/m.####.ply --normals --resume > /dev/null 2> err.txt || fail "resume"
grep -q "(1 meshed, 2 skipped)" err.txt || fail "resume after cutting frame 2: $(cat err.txt)"
[ "$(stat -c %s seq/m.0002.ply)" == "$size" ] || fail "frame 2 not restored"
[ "$(stat -c %Y.%s seq/m.0001.ply)" == "$before" ] || fail "resume rewrote frame 1"
"$bin" mesh tiny.toml --frames 1-3 --output seq/m.####.ply --resume > /dev/null 2> err.txt || fail "resume"
grep -q "(3 meshed, 0 skipped)" err.txt || fail "resume without --normals kept meshes with normals: $(cat err.txt)"
"$bin" mesh tiny.toml --frames 1-3 --output seq/m.####.ply --resume --set fractal.max_iterations=9 > /dev/null 2> err.txt
grep -q "(3 meshed, 0 skipped)" err.txt || fail "resume with another scene kept the old meshes: $(cat err.txt)"
for ext in obj stl; do
  "$bin" mesh tiny.toml --frame 2 --output "one.$ext" > /dev/null 2> err.txt || fail "mesh .$ext: $(cat err.txt)"
  "$bin" mesh tiny.toml --frame 2 --output "one.$ext" --resume > /dev/null 2> err.txt || fail "resume .$ext"
  grep -q "(0 meshed, 1 skipped)" err.txt || fail "resume of a complete .$ext: $(cat err.txt)"
done
# STL: 84 + 50 bytes per triangle, the tag in the header; --size-mm scales the extent.
"$bin" mesh tiny.toml --output print.stl --size-mm 80 > /dev/null 2> err.txt || fail "--size-mm: $(cat err.txt)"
grep -q "mm per world unit" err.txt || fail "--size-mm does not say the scale: $(cat err.txt)"
head -c 80 print.stl | grep -q "^hamilton .* frame 1 mm *$" || fail "STL header: $(head -c 80 print.stl)"
python3 - print.stl <<'PY' || fail "STL extent is not 80 mm"
import struct, sys
b = open(sys.argv[1], 'rb').read()
n = struct.unpack_from('<I', b, 80)[0]
assert len(b) == 84 + 50 * n, (len(b), n)
pts = [struct.unpack_from('<3f', b, 84 + 50 * i + 12 + 12 * k) for i in range(n) for k in range(3)]
ext = max(max(p[a] for p in pts) - min(p[a] for p in pts) for a in range(3))
assert abs(ext - 80) < 1e-3, ext
PY

# 3. Bad arguments: refused before any work, with these exact messages.
"$bin" mesh tiny.toml --output out/m.fbx > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: cannot write 'out/m.fbx': meshes are written as .ply, .obj or .stl (got '.fbx')" "bad extension"
"$bin" mesh tiny.toml --output out/m.ply --adaptivity 1.5 > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: mesh: --adaptivity: expected a value in [0, 1], got 1.5 (see 'hamilton mesh --help')" "adaptivity 1.5"
"$bin" mesh tiny.toml --output out/m.ply --adaptivity -0.1 > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: mesh: --adaptivity: expected a value in [0, 1], got -0.1 (see 'hamilton mesh --help')" "adaptivity -0.1"
"$bin" mesh tiny.toml --output out/m.ply --frames 1-3 > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: 'out/m.ply' has no frame placeholder (# or %04d) but 3 frames are meshed" "no placeholder"
"$bin" mesh tiny.toml --output out/m.ply --scale 0 > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: mesh: --scale: expected a finite value > 0, got 0 (see 'hamilton mesh --help')" "scale 0"
"$bin" mesh tiny.toml --output out/m.ply --scale 2 --size-mm 80 > /dev/null 2> err.txt; rc=$?
[ "$rc" == 2 ] && grep -q "excludes" err.txt || fail "--scale with --size-mm: $rc $(cat err.txt)"
mkdir -p adir
"$bin" mesh tiny.toml --output adir > /dev/null 2> err.txt; rc=$?
[ "$rc" == 2 ] || fail "--output naming a directory: exit $rc"
[ ! -e out ] || fail "a refused request created output"

# 4. A full disk (needs root for mount(8)): the system's words, nothing left behind.
if [ "$(id -u)" = 0 ] && mkdir -p full && mount -t tmpfs -o size=64k tmpfs full 2> /dev/null; then
  trap 'umount "$work/full" 2> /dev/null' EXIT
  for ext in ply obj stl; do
    "$bin" mesh tiny.toml --output "full/m.$ext" > /dev/null 2> err.txt; rc=$?
    expect_rc 2 "hamilton: cannot write 'full/m.$ext': No space left on device" "mesh .$ext on a full disk"
    [ ! -e "full/m.$ext" ] || fail "a failed .$ext was left under its final name"
    no_temporaries full "mesh .$ext on a full disk"
  done
  umount full && trap - EXIT
else
  skip "the full-disk cases (need root and a tmpfs mount)"
fi

# 5. Ctrl-C: a long sequence stops within a frame, exits 130, leaves no temporaries and
#    says how to resume.
#    The signal goes once frame 1 is on disk: then the run is certainly past start-up
#    (its handler is installed before the first frame) and inside the sequence, however
#    slow the machine; frame 200 is minutes away at this voxel size.
"$bin" mesh tiny.toml --frames 1-200 --set volume.voxel_size=0.01 --output int/m.####.stl > /dev/null 2> err.txt &
pid=$!
for ((i = 0; i < 1200; ++i)); do # at most 120 s
  [ -e int/m.0001.stl ] && break
  kill -0 "$pid" 2> /dev/null || break
  sleep 0.1
done
if [ -e int/m.0001.stl ]; then
  kill -INT "$pid"
  wait "$pid"; rc=$?
  [ "$rc" == 130 ] || fail "SIGINT: exit $rc, expected 130: $(cat err.txt)"
  grep -q -- "--resume$" err.txt || fail "SIGINT: no resume command: $(cat err.txt)"
  [ ! -e int/m.0200.stl ] || fail "SIGINT: the sequence ran to its end"
  no_temporaries int "SIGINT"
else
  kill -KILL "$pid" 2> /dev/null; wait "$pid"; rc=$?
  fail "SIGINT: frame 1 never appeared (mesh exit $rc): $(cat err.txt)"
fi

cli_end mesh_cli_test
