#!/usr/bin/env bash
# Names and headers from other people (issue 28): a valid file name too long for
# its temporary, a writer's error that named the temporary, control characters in
# a printed name, a small file declaring a huge image of another size, and a PNG
# cut short inside a chunk. Each case failed before its fix.
#   bash hostile_names_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin hostile_names_test tests/cli/hostile_names "$@"
expect_rc() { # expect_rc WANT MESSAGE DESCRIPTION
  [ "$rc" == "$1" ] || fail "$3: exit code $rc, expected $1 ($(cat err.txt))"
  expect_eq "$(cat err.txt)" "$2" "$3: stderr"
}

mkdir -p seq
for f in 1 2; do
  oiiotool --pattern constant:color=0.2,0.4,0.6 32x24 3 -d uint8 -o "seq/f.000$f.png" || fail "make frame $f"
done

# 1. A valid name of 244 bytes (NAME_MAX is 255): its temporary
#    ".NAME.tmp-HOST-BOOT-PIDNS-PID-RANDOM.png" was longer than 255, and the sheet
#    failed with "File name too long", naming the temporary.
long=$(printf 'n%.0s' {1..240}).png
"$bin" preview seq/f.####.png --sheet "$long" > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 0 "a sheet of a 244-byte name ($(cat err.txt))"
[ -s "$long" ] || fail "a sheet of a 244-byte name: not written"
no_temporaries . "a sheet of a 244-byte name"

# 2. ffmpeg's own words name the file it writes, the temporary: the message names
#    the movie asked for (before: "/etc/.passwd.tmp-…").
mkdir -p fake
cat > fake/ffmpeg <<'SH'
#!/usr/bin/env bash
for out; do :; done
echo "$out: Invalid argument" >&2
exit 1
SH
chmod +x fake/ffmpeg
PATH="$PWD/fake:$PATH" "$bin" preview seq/f.####.png --movie out/m.mp4 > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: cannot write 'out/m.mp4': ffmpeg exited with status 1: out/m.mp4: Invalid argument" \
  "a failing ffmpeg"
expect_eq "$(find out -mindepth 1 2> /dev/null)" "" "a failing ffmpeg: what is left in out/"

# 3. Control characters in a name are shown escaped, never sent to the terminal.
"$bin" diff $'a\nb\e[2J.png' seq/f.0001.png > /dev/null 2> err.txt; rc=$?
expect_rc 3 "hamilton: cannot compare: cannot read 'a\\x0ab\\x1b[2J.png': no such file" "a name with control characters"
"$bin" preview $'dir\r/f.####.png' --sheet s.png > /dev/null 2> err.txt; rc=$?
expect_rc 2 "hamilton: cannot compare: no files match dir\\x0d/f.####.png" "a pattern with a carriage return"

# 4. A PNG of 382 bytes declaring 20000x20000 compared with a 32x24 frame: its
#    pixels (6.4 GB as float) were read before the sizes were compared. Under a
#    3 GB address-space limit that read failed ("std::bad_alloc"); the sizes are now
#    compared from the headers, before any pixel.
# 5. A PNG cut short inside its IDAT chunk, with an IEND chunk appended: OpenImageIO's
#    reader hit the end of the file inside libpng (and leaked 31 bytes under
#    LeakSanitizer); its chunks are now checked first. huge.png and cut.png are
#    made from seq/f.0001.png; the script prints cut.png's IDAT offset, length and
#    file size.
read -r at length size < <(python3 - <<'PY'
import struct, zlib
d = open("seq/f.0001.png", "rb").read()
i = d.index(b"IHDR")
ihdr = struct.pack(">II", 20000, 20000) + d[i + 12:i + 17]
crc = struct.pack(">I", zlib.crc32(b"IHDR" + ihdr) & 0xffffffff)
open("huge.png", "wb").write(d[:i + 4] + ihdr + crc + d[i + 21:])
j = d.index(b"IDAT")
n = struct.unpack(">I", d[j - 4:j])[0]
cut = d[:j + 4 + n // 2] + d[-12:]
open("cut.png", "wb").write(cut)
print(j - 4, n, len(cut))
PY
)
(ulimit -v 3000000; "$bin" diff huge.png seq/f.0001.png > /dev/null 2> err.txt); rc=$?
expect_rc 3 "hamilton: cannot compare: huge.png is 20000x20000, seq/f.0001.png is 32x24" \
  "a small file declaring 20000x20000"
"$bin" diff cut.png seq/f.0001.png > /dev/null 2> err.txt; rc=$?
expect_rc 3 "hamilton: cannot compare: cannot read 'cut.png': it is not a whole PNG: chunk IDAT at byte $at declares $length bytes, but the file ends at byte $size (cut short?)" \
  "a PNG cut short inside IDAT"

cli_end hostile_names_test
