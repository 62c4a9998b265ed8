#!/usr/bin/env bash
# SIGINT and SIGTERM during `hamilton preview --movie` (issue 28): the command stops
# ffmpeg (no orphan still writing the movie's temporary), removes the movie's PNG
# folder and temporary, says so and exits 130, as `render` does. Before the fix
# there was no handler: a signalled run left the `.frames` folder and ffmpeg ran on.
#
# ffmpeg here is a stand-in on PATH that records its pid, writes into the movie's
# temporary (its last argument) as ffmpeg does, and then waits: so the signal
# certainly arrives while the child runs, however slow the machine.
#   bash preview_signals_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin preview_signals_test tests/cli/preview_signals "$@"

mkdir -p seq fake
for f in 1 2 3; do
  oiiotool --pattern constant:color=0.2,0.4,0.6 32x24 3 -d uint8 -o "seq/f.000$f.png" || fail "make frame $f"
done
# fake/ffmpeg [ignore-term]: pid to ffmpeg.pid, a partial movie, then 10 minutes' wait.
cat > fake/ffmpeg <<'SH'
#!/usr/bin/env bash
[ "${FAKE_FFMPEG_IGNORES_TERM:-}" = 1 ] && trap '' TERM
for out; do :; done
echo partial > "$out"
echo $$ > "$FAKE_FFMPEG_PID.new" && mv "$FAKE_FFMPEG_PID.new" "$FAKE_FFMPEG_PID"
exec sleep 600
SH
chmod +x fake/ffmpeg

# wait_exit PID: waits for PID and returns its exit code; 124 (and PID killed) when
# it is still running after 60 s.
wait_exit() {
  for ((i = 0; i < 600; ++i)); do
    kill -0 "$1" 2> /dev/null || { wait "$1"; return; }
    sleep 0.1
  done
  kill -KILL "$1" 2> /dev/null; wait "$1"; return 124
}

# signal_case SIGNAL IGNORES_TERM WHAT [MOVIE SHOWN_IN_MESSAGE SHOWN_IN_COMMAND]
signal_case() {
  local what=$3 movie=${4:-out/m.mp4} shown=${5:-out/m.mp4} word=${6:-out/m.mp4}
  rm -rf out ffmpeg.pid
  FAKE_FFMPEG_PID=$PWD/ffmpeg.pid FAKE_FFMPEG_IGNORES_TERM=$2 PATH="$PWD/fake:$PATH" \
    "$bin" preview seq/f.####.png --movie "$movie" > /dev/null 2> err.txt &
  local pid=$!
  for ((i = 0; i < 600; ++i)); do # at most 60 s for the frames and the start of "ffmpeg"
    [ -e ffmpeg.pid ] && break
    kill -0 "$pid" 2> /dev/null || break
    sleep 0.1
  done
  if [ ! -e ffmpeg.pid ]; then
    kill -KILL "$pid" 2> /dev/null; wait "$pid"
    fail "$what: ffmpeg never started: $(cat err.txt)"
    return
  fi
  local child
  child=$(cat ffmpeg.pid)
  kill "-$1" "$pid"
  wait_exit "$pid"; rc=$?
  expect_eq "$rc" 130 "$what: exit code ($(cat err.txt))"
  expect_eq "$(head -1 err.txt)" \
    "hamilton: interrupted; '$shown' not written, temporary files removed. Run again with:" "$what: message"
  expect_eq "$(sed -n 2p err.txt)" "  hamilton preview 'seq/f.####.png' --movie $word" "$what: the command"
  if kill -0 "$child" 2> /dev/null; then
    fail "$what: ffmpeg (pid $child) outlived the command"
    kill -KILL "$child"
  fi
  [ ! -e "$movie" ] || fail "$what: a movie was left under its final name"
  expect_eq "$(find out -mindepth 1)" "" "$what: what is left in out/"
}

signal_case INT 0 "SIGINT while ffmpeg runs"
signal_case TERM 0 "SIGTERM while ffmpeg runs"
signal_case INT 1 "SIGINT while an ffmpeg that ignores SIGTERM runs"
# A newline in the name: the message shows it as \x0a, and the command to run again
# gives it as bash's $'...' (nothing raw reaches the terminal).
signal_case INT 0 "SIGINT, a movie name with a newline" $'out/m\n.mp4' 'out/m\x0a.mp4' "\$'out/m\\x0a.mp4'"

# A second SIGINT while the first waits for an ffmpeg that ignores SIGTERM (2 s of
# grace): the handler leaves at once, and still removes the movie's temporary and its
# PNG folder (before: the `.frames` folder and its pictures were left behind).
rm -rf out ffmpeg.pid
FAKE_FFMPEG_PID=$PWD/ffmpeg.pid FAKE_FFMPEG_IGNORES_TERM=1 PATH="$PWD/fake:$PATH" \
  "$bin" preview seq/f.####.png --movie out/m.mp4 > /dev/null 2> err.txt &
pid=$!
for ((i = 0; i < 600; ++i)); do
  [ -e ffmpeg.pid ] && break
  kill -0 "$pid" 2> /dev/null || break
  sleep 0.1
done
if [ -e ffmpeg.pid ]; then
  child=$(cat ffmpeg.pid)
  kill -INT "$pid"
  sleep 0.5
  kill -INT "$pid"
  wait_exit "$pid"; rc=$?
  expect_eq "$rc" 130 "second SIGINT: exit code ($(cat err.txt))"
  grep -q "^hamilton: interrupted again; stopped at once$" err.txt || fail "second SIGINT: message: $(cat err.txt)"
  # Killed with the command, it is reaped by init a moment later (a zombie answers kill -0).
  for ((i = 0; i < 50; ++i)); do kill -0 "$child" 2> /dev/null || break; sleep 0.1; done
  if kill -0 "$child" 2> /dev/null; then
    fail "second SIGINT: ffmpeg (pid $child) outlived the command"
    kill -KILL "$child"
  fi
  expect_eq "$(find out -mindepth 1)" "" "second SIGINT: what is left in out/"
else
  kill -KILL "$pid" 2> /dev/null; wait "$pid"
  fail "second SIGINT: ffmpeg never started: $(cat err.txt)"
fi

cli_end preview_signals_test
