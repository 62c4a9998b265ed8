#!/usr/bin/env bash
# Files from other people, storage shared between machines, other writers
# (issue 28): renders in separate PID namespaces racing on one frame, outputs
# that would replace a file of another kind, and every format on a full disk.
# Each case failed before its fix. Needs root for unshare(1) and mount(8); a
# non-root run skips those parts.
#   bash hostile_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin hostile_test tests/cli/hostile "$@"
expect_rc() { # expect_rc WANT MESSAGE DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1"
  grep -qF -- "$2" err.txt || fail "$3: stderr lacks [$2]: $(cat err.txt)"
}

write_tiny_scene tiny.toml

# 1. Two renders of one frame, each in a PID namespace of its own (two containers,
# or two farm nodes on one shared file system): both are PID 1, and temporaries
# named by the PID alone were shared or deleted by the other's clean-up, leaving
# an unreadable frame (2 of 3 rounds before the fix). Different sizes, so that a
# mix of the two cannot read back.
if [ "$(id -u)" = 0 ] && unshare --pid --fork --mount-proc true 2> /dev/null; then
  for round in 1 2 3; do
    rm -rf ns
    unshare --pid --fork --mount-proc "$bin" render tiny.toml --frames 1 --set render.width=320 \
      --set render.height=240 --output ns/f.####.exr > /dev/null 2> a.txt & a=$!
    unshare --pid --fork --mount-proc "$bin" render tiny.toml --frames 1 --set render.width=400 \
      --set render.height=300 --output ns/f.####.exr > /dev/null 2> b.txt & b=$!
    wait $a; rc_a=$?; wait $b; rc_b=$?
    expect_eq "$rc_a $rc_b" "0 0" "round $round: both namespaced renders succeed ($(tail -1 a.txt); $(tail -1 b.txt))"
    size=$(oiiotool --info ns/f.0001.exr 2> /dev/null | grep -o '[0-9]* x *[0-9]*' | tr -d ' ')
    [ "$size" = 320x240 ] || [ "$size" = 400x300 ] || fail "round $round: the frame is $size"
    oiiotool ns/f.0001.exr --printstats > stats.txt 2>&1 && ! grep -qi error stats.txt ||
      fail "round $round: the frame does not read back: $(grep -i error stats.txt | head -1)"
    no_temporaries ns "round $round"
  done
else
  skip "the PID-namespace race (needs root and unshare --pid)"
fi

# 2. Farm scripts: a newline in --output or --partition ran the next line as a
# command (touch pwned); it is refused, with the character escaped. A directory
# with a space and quotes is quoted for sbatch and bash: the script, run as its
# array task 0, renders into that very directory.
"$bin" farm slurm tiny.toml --output $'dir\ntouch pwned\n/f.####.exr' > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: --output '$work/dir\x0atouch pwned\x0a/f.####.exr' holds the control character 0x0a at byte" "farm --output with a newline"
"$bin" farm slurm tiny.toml --output farm/f.####.exr --partition $'render\nid>x' > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: --partition 'render\x0aid>x' holds the control character 0x0a" "farm --partition with a newline"
[ ! -e pwned ] && [ ! -e x ] && [ ! -e dir ] && [ ! -e farm ] || fail "a refused farm request wrote something"
shots="my shots/it's \"q\" #1"
"$bin" farm slurm tiny.toml --output "$shots/f.####.exr" --partition 'render x' > out.txt 2> err.txt ||
  fail "farm slurm with a quoted directory: $(cat err.txt)"
script=$(ls "$work/$shots"/farm/*.sh 2> /dev/null | grep -v summary | head -1)
grep -qxF "#SBATCH --output=\"$work/my shots/it's \\\"q\\\" #1/logs/%A_%a.log\"" "$script" ||
  fail "the directive is not quoted: $(grep 'SBATCH --output' "$script")"
grep -qxF '#SBATCH --partition="render x"' "$script" || fail "the partition is not quoted: $(grep partition "$script")"
(cd / && SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_JOB_ID=1 bash "$script" > /dev/null 2> "$work/task.txt") ||
  fail "the array script failed: $(cat task.txt)"
for f in 1 2 3; do [ -s "$shots/f.000$f.exr" ] || fail "the array script did not write $shots/f.000$f.exr"; done

# 3. A name in a scene file or on the command line replaced any file (issue 28):
# output.vdb = "../important.txt" made it a VDB. An output's name must end in its
# kind's extension, and a file already there that is neither empty nor of that kind
# (by its magic bytes) is never replaced: exit 2, what was found and expected, and
# nothing written, before any frame's work.
printf 'precious words\n' > words.txt
keep() { # keep FILE DESCRIPTION: FILE still holds the words
  [ "$(cat "$1" 2> /dev/null)" = "precious words" ] || fail "$2: $1 was replaced"
}
refused() { # refused DESCRIPTION MESSAGE FILE [RC]: exit RC (2; diff's error is 3), the message, FILE kept, nothing written
  expect_rc "${4:-2}" "$2" "$1"
  keep "$3" "$1"
  local written
  written=$(find . -maxdepth 1 -name 'f.0001.*'; find . -name '.*.tmp-*')
  [ -z "$written" ] || fail "$1: something was written: $written"
}
mkdir -p scenes && cp tiny.toml scenes/evil.toml && cp words.txt important.txt
printf '[output]\nimage = "../f.####.exr"\nvdb = "../important.txt"\n' >> scenes/evil.toml
"$bin" render scenes/evil.toml --frames 1 > /dev/null 2> err.txt; rc=$?
refused "output.vdb naming a .txt" "hamilton: cannot write 'scenes/../important.txt': an OpenVDB volume is written here, so the name must end in .vdb; got '.txt'" important.txt
for name in victim.vdb victim.exr victim.png victim.jpg victim.ply victim.mp4 victim.json victim.html; do
  cp words.txt "$name"
done
"$bin" render tiny.toml --frames 1 --output f.####.exr --set 'output.vdb="victim.vdb"' > /dev/null 2> err.txt; rc=$?
refused "--set output.vdb over text" "hamilton: cannot write 'victim.vdb': it exists and holds text, not an OpenVDB volume; Hamilton replaces only an empty file or an OpenVDB volume (remove the file or choose another name)" victim.vdb
"$bin" render tiny.toml --frames 1 --output f.####.exr --vdb victim.vdb > /dev/null 2> err.txt; rc=$?
refused "--vdb over text" "it exists and holds text, not an OpenVDB volume" victim.vdb
"$bin" volume tiny.toml --output victim.vdb > /dev/null 2> err.txt; rc=$?
refused "volume --output over text" "hamilton: cannot write 'victim.vdb': it exists and holds text, not an OpenVDB volume" victim.vdb
"$bin" volume tiny.toml --output important.txt > /dev/null 2> err.txt; rc=$?
refused "volume --output .txt" "must end in .vdb; got '.txt'" important.txt
"$bin" render tiny.toml --frames 1 --output victim.exr > /dev/null 2> err.txt; rc=$?
refused "--output .exr over text" "hamilton: cannot write '$work/victim.exr': it exists and holds text, not an image" victim.exr
"$bin" render tiny.toml --frames 1 --output victim.jpg > /dev/null 2> err.txt; rc=$?
refused "--output .jpg over text" "it exists and holds text, not an image" victim.jpg
"$bin" render tiny.toml --frames 1 --output f.####.exr --set 'output.preview="victim.png"' > /dev/null 2> err.txt; rc=$?
refused "output.preview over text" "cannot write 'victim.png': it exists and holds text, not an image" victim.png
"$bin" mesh tiny.toml --frames 1 --output victim.ply > /dev/null 2> err.txt; rc=$?
refused "mesh --output over text" "it exists and holds text, not a mesh" victim.ply
"$bin" mesh tiny.toml --frames 1 --output important.txt > /dev/null 2> err.txt; rc=$?
refused "mesh --output .txt" "hamilton: cannot write 'important.txt': meshes are written as .ply, .obj or .stl (got '.txt')" important.txt
"$bin" render tiny.toml --frames 1-2 --output seq/f.####.exr > /dev/null 2>&1 || fail "render a sequence"
"$bin" preview seq/f.####.exr --sheet victim.png > /dev/null 2> err.txt; rc=$?
refused "preview --sheet over text" "cannot write 'victim.png': it exists and holds text, not an image" victim.png
"$bin" preview seq/f.####.exr --movie victim.mp4 > /dev/null 2> err.txt; rc=$?
refused "preview --movie over text" "cannot write 'victim.mp4': it exists and holds text, not a movie" victim.mp4
"$bin" preview seq/f.####.exr --movie important.txt > /dev/null 2> err.txt; rc=$?
refused "preview --movie .txt" "a movie is written here, so the name must end in .mp4, .mov, .mkv; got '.txt'" important.txt
"$bin" diff seq/f.0001.exr seq/f.0002.exr --diff-image victim.png > /dev/null 2> err.txt; rc=$?
refused "diff --diff-image over text" "cannot write 'victim.png': it exists and holds text, not an image" victim.png 3
"$bin" diff seq/f.0001.exr seq/f.0002.exr --json victim.json > /dev/null 2> err.txt; rc=$?
refused "diff --json over text" "cannot write 'victim.json': it exists and holds text, not a JSON file" victim.json 3
mkdir -p report && cp words.txt report/index.html
"$bin" diff seq/f.0001.exr seq/f.0002.exr --report report > /dev/null 2> err.txt; rc=$?
refused "diff --report over text" "cannot write 'report/index.html': it exists and holds text, not an HTML page" report/index.html 3
[ "$(ls report)" = index.html ] || fail "diff --report wrote beside a refused page: $(ls report)"
# A VDB name holding random bytes is not ours either, --resume or not.
head -c 5000 /dev/urandom > noise.vdb
"$bin" render tiny.toml --frames 1 --output f.####.exr --vdb noise.vdb --resume > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/noise.vdb': it exists and holds binary data of no kind Hamilton writes, not an OpenVDB volume" "--resume over random bytes"
# Our own kind, and an empty file, are replaced: a re-render works.
: > empty.png
"$bin" render tiny.toml --frames 1 --output empty.png > /dev/null 2> err.txt || fail "render over an empty file: $(cat err.txt)"
"$bin" render tiny.toml --frames 1 --output f.####.exr --vdb v.vdb --set 'output.preview="p.jpg"' > /dev/null 2>&1 &&
  "$bin" render tiny.toml --frames 1 --output f.####.exr --vdb v.vdb --set 'output.preview="p.jpg"' \
    --set render.width=32 > /dev/null 2> err.txt || fail "a re-render over our own files: $(cat err.txt)"
"$bin" render tiny.toml --frames 1 --output seq/f.0001.png > /dev/null 2>&1 &&
  "$bin" render tiny.toml --frames 1 --output seq/f.0001.tif --set render.width=32 > /dev/null 2>&1 &&
  mv seq/f.0001.tif seq/f.0001.png &&  # a TIFF under a .png name: still an image
  "$bin" render tiny.toml --frames 1 --output seq/f.0001.png > /dev/null 2> err.txt || fail "an image over an image: $(cat err.txt)"
"$bin" mesh tiny.toml --frames 1 --output m.obj > /dev/null 2>&1 && "$bin" mesh tiny.toml --frames 1 --output m.obj \
  --set render.width=32 > /dev/null 2> err.txt || fail "a mesh over our own mesh: $(cat err.txt)"

# 4. A JPEG on a full disk exited 1 from inside libjpeg ("Output file write error ---
# out of disk space?"): no message of ours, no summary, a temporary left. Pictures are
# now encoded in memory and written by us, so every format's failed write(2) is our
# error: exit 2, the system's words, nothing left. RLIMIT_FSIZE (ulimit -f, SIGXFSZ
# ignored) makes a real write(2) fail with EFBIG without root; a 64 KiB tmpfs gives
# ENOSPC where mount(8) may be used.
"$bin" render tiny.toml --frames 1-2 --set render.width=256 --set render.height=256 \
  --output big/f.####.exr > /dev/null 2>&1 || fail "render the 256x256 frames"
mkdir -p limited
limited() { # limited KIB COMMAND...: runs COMMAND with files limited to KIB KiB, stderr in err.txt
  local kib=$1
  shift
  (trap '' XFSZ && ulimit -f "$kib" && "$@") > /dev/null 2> err.txt
}
limited 4 "$bin" render tiny.toml --frames 1 --set render.width=256 --set render.height=256 --output limited/f.jpg; rc=$?
expect_rc 2 "hamilton: cannot write '$work/limited/f.jpg': File too large" "render .jpg past the file size limit"
limited 4 "$bin" preview big/f.####.exr --sheet limited/sheet.jpg; rc=$?
expect_rc 2 "hamilton: cannot write 'limited/sheet.jpg': File too large" "preview --sheet .jpg past the file size limit"
limited 4 "$bin" diff big/f.0001.exr big/f.0002.exr --diff-image limited/d.jpg; rc=$?
expect_rc 3 "hamilton: diff: cannot write 'limited/d.jpg': File too large" "diff --diff-image .jpg past the file size limit"
[ -z "$(ls -A limited)" ] || fail "a failed picture left files: $(ls -A limited)"
if [ "$(id -u)" = 0 ] && mkdir -p tiny && mount -t tmpfs -o size=64k tmpfs tiny 2> /dev/null; then
  trap 'umount "$work/tiny" 2> /dev/null' EXIT
  head -c 56k /dev/zero > tiny/filler 2> /dev/null  # about 8 KiB left
  for ext in jpg png tif; do
    "$bin" render tiny.toml --frames 1 --set render.width=512 --set render.height=512 --output tiny/f.$ext \
      > /dev/null 2> err.txt; rc=$?
    expect_rc 2 "hamilton: cannot write '$work/tiny/f.$ext': No space left on device" "render .$ext on a full tmpfs"
  done
  "$bin" render tiny.toml --frames 1 --output f.####.exr --set 'output.preview="tiny/p.jpg"' \
    --set render.width=512 --set render.height=512 > /dev/null 2> err.txt; rc=$?
  expect_rc 2 "cannot write 'tiny/p.jpg': No space left on device" "output.preview .jpg on a full tmpfs"
  "$bin" preview big/f.####.exr --sheet tiny/sheet.jpg > /dev/null 2> err.txt; rc=$?
  expect_rc 2 "hamilton: cannot write 'tiny/sheet.jpg': No space left on device" "preview --sheet on a full tmpfs"
  "$bin" diff big/f.0001.exr big/f.0002.exr --diff-image tiny/d.jpg > /dev/null 2> err.txt; rc=$?
  expect_rc 3 "hamilton: diff: cannot write 'tiny/d.jpg': No space left on device" "diff --diff-image on a full tmpfs"
  [ "$(ls -A tiny)" = filler ] || fail "a failed picture on a full tmpfs left files: $(ls -A tiny)"
  umount tiny && trap - EXIT
else
  skip "the full-tmpfs pictures (need root and mount -t tmpfs)"
fi

cli_end hostile_test
