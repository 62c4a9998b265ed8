#!/usr/bin/env bash
# Nothing lost, every failure said (issue 14): full disks (a small tmpfs, as
# root), corrupt volumes on --resume and farm status, runaway and impossible
# requests, outputs that cannot be written. Each case failed before its fix:
# a writer exited 0 and left a short file under its final name, resume trusted
# any .vdb that existed, a 10^9-frame list ate memory, a 65536^2 image ended in
# std::bad_alloc, a .jpg output wrote garbage (now it writes the beauty; formats
# that cannot hold a frame are refused).
#   bash fault_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin fault_test tests/cli/fault "$@"
expect_rc() { # expect_rc WANT MESSAGE-FILE-PATTERN DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1"
  grep -q -- "$2" err.txt || fail "$3: stderr lacks [$2]: $(cat err.txt)"
}

write_tiny_scene tiny.toml

# Paths in messages are the user's, as the command line resolved them
# (--output relative to the working directory, made absolute).

# 1. Full disks. Needs root for mount(8); a non-root run skips only this part.
if [ "$(id -u)" = 0 ] && mkdir -p full && mount -t tmpfs -o size=160k tmpfs full 2> /dev/null; then
  trap 'umount "$work/full" 2> /dev/null' EXIT
  # render --vdb: the EXRs fit, the VDBs do not.
  "$bin" render tiny.toml --output full/f.####.exr --vdb full/v.####.vdb > /dev/null 2> err.txt; rc=$?
  expect_rc 2 "hamilton: cannot write '$work/full/v.0001.vdb': No space left on device" "render --vdb on a full disk"
  [ ! -e full/v.0001.vdb ] || fail "a failed VDB was left under its final name ($(stat -c %s full/v.0001.vdb) bytes)"
  [ ! -e full/v.0002.vdb ] || fail "render went on after a failed write"
  no_temporaries full "render --vdb on a full disk"
  rm -f full/*
  # hamilton volume: the message names the user's path, nothing claims success.
  "$bin" volume tiny.toml --output full/big.vdb > out.txt 2> err.txt; rc=$?
  expect_rc 2 "hamilton: cannot write 'full/big.vdb': No space left on device" "volume on a full disk"
  grep -q -- '->' err.txt out.txt && fail "volume on a full disk reported a written file"
  [ ! -e full/big.vdb ] || fail "volume left a short file"
  no_temporaries full "volume on a full disk"
  # EXR frames on a disk that is already full.
  head -c 200k /dev/zero > full/filler 2> /dev/null
  "$bin" render tiny.toml --frames 1 --output full/f.####.exr > /dev/null 2> err.txt; rc=$?
  expect_rc 2 "hamilton: cannot write '$work/full/f.0001.exr': No space left on device" "EXR on a full disk"
  [ ! -e full/f.0001.exr ] || fail "a failed EXR was left under its final name"
  no_temporaries full "EXR on a full disk"
  # diff: the heat map (PNG), the report (HTML, JSON).
  "$bin" render tiny.toml --frames 1 --output a.####.exr > /dev/null 2>&1 || fail "render a"
  "$bin" render tiny.toml --frames 1 --set fractal.slice=0.05 --output b.####.exr > /dev/null 2>&1 || fail "render b"
  "$bin" diff a.0001.exr b.0001.exr --diff-image full/heat.png > out.txt 2> err.txt; rc=$?
  expect_rc 3 "cannot write 'full/heat.png': No space left on device" "diff --diff-image on a full disk"
  grep -q "wrote" out.txt err.txt && fail "diff said it wrote the heat map"
  [ ! -e full/heat.png ] || fail "diff left a heat map on a full disk"
  "$bin" diff a.0001.exr b.0001.exr --report full/report > out.txt 2> err.txt; rc=$?
  expect_rc 3 "No space left on device" "diff --report on a full disk"
  [ ! -e full/report/index.html ] || fail "diff left a report on a full disk"
  no_temporaries full "diff on a full disk"
  umount full && trap - EXIT
else
  skip "the full-disk cases (need root and a tmpfs mount)"
fi

# 2. --resume and farm status trust only VDB files that read back.
"$bin" render tiny.toml --output seq/f.####.exr --vdb seq/v.####.vdb > /dev/null 2>&1 || fail "render seq"
: > seq/v.0001.vdb                                              # zero length
{ printf ' BDV'; head -c 5000 /dev/urandom; } > seq/v.0002.vdb  # a VDB's magic, then random
size=$(stat -c %s seq/v.0003.vdb); head -c $((size / 2)) seq/v.0003.vdb > cut && mv cut seq/v.0003.vdb # half
"$bin" farm status tiny.toml --output seq/f.####.exr --vdb seq/v.####.vdb > status.txt 2> err.txt; rc=$?
expect_eq "$rc" 1 "farm status of a sequence with broken VDBs"
grep -qx "incomplete: 3 (1-3)" status.txt || fail "farm status did not count the 3 broken VDBs as incomplete: $(cat status.txt err.txt)"
"$bin" render tiny.toml --output seq/f.####.exr --vdb seq/v.####.vdb --resume > /dev/null 2> err.txt \
  || fail "resume: $(cat err.txt)"
grep -q "skipped" err.txt && ! grep -q "(3 rendered, 0 skipped)" err.txt && fail "resume skipped a broken VDB: $(tail -1 err.txt)"
grep -q "(3 rendered, 0 skipped)" err.txt || fail "resume did not re-render the 3 frames: $(tail -1 err.txt)"
"$bin" farm status tiny.toml --output seq/f.####.exr --vdb seq/v.####.vdb > /dev/null 2>&1 \
  || fail "farm status after the resume is not complete"

# 3. Runaway and impossible requests are refused at once, before any output.
"$bin" render tiny.toml --frames 1-1000000000 --output never/f.####.exr > /dev/null 2> err.txt; rc=$?
expect_rc 2 "asks for more than 1000000 frames" "a runaway frame list"
# A preview is made from the whole frame, so this EXR is not streamed (DESIGN.md §7):
# 65536² pixels × (15 float planes × 4 B + the EXR buffer's 7 half channels × 2 B) = 2^32 × 74 B = 296 GiB.
"$bin" render tiny.toml --frames 1 --set render.width=65536 --set render.height=65536 \
  --set 'output.preview="never/p.####.png"' --output never/f.####.exr > /dev/null 2> err.txt; rc=$?
expect_rc 2 "a 65536x65536 frame needs about 296.00 GiB (74 bytes per pixel" "an image too big for memory"
grep -q "bad_alloc\|internal error" err.txt && fail "a huge image still ends as an internal error"
[ ! -e never ] || fail "a refused request created output"
# Streamed, the same frame needs one band of 64 rows: 65536 × 64 × 74 B = 296 MiB,
# refused under a 0.1 GiB limit (and accepted under the default one).
"$bin" render tiny.toml --frames 1 --set render.width=65536 --set render.height=65536 \
  --set volume.memory_limit=0.1 --output never/f.####.exr > /dev/null 2> err.txt; rc=$?
expect_rc 2 "a 65536x65536 frame, streamed 64 rows at a time, needs about 296.0 MiB (74 bytes per pixel" \
  "a streamed band too big for memory"
[ ! -e never ] || fail "a refused streamed request created output"

# 4. Outputs that cannot be written as asked are refused before rendering.
mkdir -p adir
"$bin" render tiny.toml --frames 1 --output adir > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: cannot write '$work/adir': it is a directory" "--output naming a directory"
"$bin" render tiny.toml --frames 1 --output /dev/null > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: cannot write '/dev/null': it is a character device, not a regular file" "--output /dev/null"
# Any format OpenImageIO writes works (tests/cli/outputs_test.sh); one it has no
# writer for, or none that holds a color picture, is refused with the reason.
works="write one of .exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp"
"$bin" render tiny.toml --frames 1 --output "img/f.####.txt" > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/img/f.0001.txt': '.txt' is not an image format Hamilton writes; $works" "--output .txt"
"$bin" render tiny.toml --frames 1 --output "img/f.####" > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/img/f.0001': no extension to choose the format by; $works" "--output without extension"
"$bin" render tiny.toml --frames 1 --output "img/f.####.zfile" > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/img/f.0001.zfile': '.zfile' is not an image format Hamilton writes; $works" "--output .zfile"
"$bin" render tiny.toml --frames 1 --set render.width=65536 --output "img/f.####.jpg" > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/img/f.0001.jpg': 65536x48 is larger than jpeg stores (65535 pixels a side)" "a JPEG too wide"
[ ! -e img ] || fail "a refused format wrote something"

cli_end fault_test
