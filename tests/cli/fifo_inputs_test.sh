#!/usr/bin/env bash
# Inputs that are not regular files (issue 28): opening a FIFO for reading blocks
# until a writer comes, so `diff` of a FIFO, a FIFO frame in a compared folder and a
# FIFO where a VDB should be under `farm status` or `render --resume` hung. Each is
# refused at once, saying what it is. Every command runs under timeout(1): a hang
# fails the case (exit 124) instead of blocking the suite.
#   bash fifo_inputs_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin fifo_inputs_test tests/cli/fifo_inputs "$@"
expect_rc() { # expect_rc WANT MESSAGE DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1 (124: it hung)"
  grep -qF -- "$2" err.txt || fail "$3: stderr lacks [$2]: $(cat err.txt)"
}
fifo="is a FIFO (named pipe), not a regular file"

write_tiny_scene tiny.toml
"$bin" render tiny.toml --frames 1-2 --output r/f.####.exr --vdb r/v.####.vdb > /dev/null 2> err.txt ||
  fail "the first render: $(cat err.txt)"

# diff of a FIFO, either side.
mkfifo pipe.exr
timeout 10 "$bin" diff pipe.exr r/f.0001.exr > /dev/null 2> err.txt; rc=$?
expect_rc 3 "cannot read 'pipe.exr': $fifo" "diff FIFO FILE"
timeout 10 "$bin" diff r/f.0001.exr pipe.exr > /dev/null 2> err.txt; rc=$?
expect_rc 3 "cannot read 'pipe.exr': $fifo" "diff FILE FIFO"

# A FIFO frame inside a compared folder.
mkdir a b && cp r/f.0001.exr r/f.0002.exr b/ && cp r/f.0001.exr a/ && mkfifo a/f.0002.exr
timeout 10 "$bin" diff a b > out.txt 2> err.txt; rc=$?
[ "$rc" != 124 ] || fail "diff of folders with a FIFO frame hung"
grep -qF "$fifo" out.txt err.txt || fail "diff of folders does not say the frame is a FIFO: $(cat out.txt err.txt)"

# A FIFO where a frame's VDB should be: farm status counts the frame incomplete;
# render --resume refuses to write onto it.
rm r/v.0002.vdb && mkfifo r/v.0002.vdb
timeout 10 "$bin" farm status tiny.toml --frames 1-2 --output r/f.####.exr --vdb r/v.####.vdb > out.txt 2> err.txt
rc=$?
[ "$rc" != 124 ] || fail "farm status with a FIFO VDB hung"
grep -qxF "incomplete: 1 (2)" out.txt || fail "farm status does not count frame 2 incomplete: $(cat out.txt err.txt)"
timeout 10 "$bin" render tiny.toml --frames 1-2 --resume --output r/f.####.exr --vdb r/v.####.vdb \
  > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot write '$work/r/v.0002.vdb': it $fifo" "render --resume with a FIFO VDB"
[ -p r/v.0002.vdb ] || fail "render --resume replaced the FIFO"

# A FIFO in a preview sequence was reported as "no such file".
rm -f r/f.0002.exr && mkfifo r/f.0002.exr
timeout 10 "$bin" preview r/f.####.exr --sheet sheet.png > /dev/null 2> err.txt; rc=$?
expect_rc 2 "cannot read 'r/f.0002.exr': $fifo" "preview --sheet with a FIFO frame"
[ ! -e sheet.png ] || fail "preview --sheet with a FIFO frame wrote the sheet"
no_temporaries . "the refused commands"

cli_end fifo_inputs_test
