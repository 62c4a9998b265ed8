#!/usr/bin/env bash
# What each command loads (issue 17): `hamilton --help`, `--version` and `check`
# load neither OpenVDB, Embree nor OpenImageIO (the front answers them); a render
# to EXR, its --resume and `farm status` load OpenVDB but never OpenImageIO (EXR
# through OpenEXR); a PNG frame and `hamilton diff` do open the OpenImageIO
# module. The dynamic loader says what it loads (LD_DEBUG=libs); exit codes and
# outputs are checked too, so a command that fails early cannot pass.
#   bash startup_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin startup_test tests/cli/startup "$@"

cat > tiny.toml <<'TOML'
[volume]
voxel_size = 0.046875
[render]
width = 48
height = 32
TOML

# loaded LOG: the shared objects the loader opened ("calling init: PATH" lines).
loaded() { sed -n 's/.*calling init: \(.*\)$/\1/p' "$1" | sort -u; }
# run NAME WANT_RC CMD...: runs CMD with the loader's log in NAME.log.
run() {
  local name=$1 want=$2
  shift 2
  mkdir -p "$work/ld"
  LD_DEBUG=libs LD_DEBUG_OUTPUT="$work/ld/$name" "$@" > "$name.out" 2> "$name.err"
  local rc=$?
  cat "$work/ld/$name".* > "$name.log" 2> /dev/null
  [ "$rc" -eq "$want" ] || fail "$name: exit $rc, expected $want: $(tail -2 "$name.err")"
}
has() { loaded "$1.log" | grep "$2" > /dev/null; }

for c in "--help" "--version" "check tiny.toml"; do
  name=front-${c%% *}
  run "$name" 0 "$bin" $c
  [ -s "$name.out" ] || fail "$c printed nothing"
  for lib in libopenvdb libembree libOpenEXR libOpenImageIO libhamilton_oiio; do
    has "$name" "$lib" && fail "hamilton $c loaded $lib"
  done
done
loaded front---help.log | grep libstdc > /dev/null || fail "the loader log is empty: LD_DEBUG did not work"

run exr 0 "$bin" render tiny.toml --output "$work/f.####.exr"
[ -s f.0001.exr ] || fail "render wrote no f.0001.exr"
has exr libopenvdb || fail "the EXR render did not load OpenVDB (is the log right?)"
has exr libOpenImageIO && fail "a render to EXR loaded OpenImageIO"
run resume 0 "$bin" render tiny.toml --output "$work/f.####.exr" --resume
grep -q "skipped" resume.err || fail "--resume did not skip the frame on disk: $(cat resume.err)"
has resume libOpenImageIO && fail "--resume of EXR frames loaded OpenImageIO"
run status 0 "$bin" farm status tiny.toml --frames 1 --output "$work/f.####.exr"
has status libOpenImageIO && fail "farm status of EXR frames loaded OpenImageIO"

run png 0 "$bin" render tiny.toml --output "$work/f.####.png"
[ -s f.0001.png ] || fail "render wrote no f.0001.png"
has png libhamilton_oiio || fail "a PNG frame did not open the OpenImageIO module"
run diff 0 "$bin" diff f.0001.exr f.0001.exr
has diff libOpenImageIO || fail "hamilton diff did not load OpenImageIO"

no_temporaries "$work" "startup"
cli_end startup_test
