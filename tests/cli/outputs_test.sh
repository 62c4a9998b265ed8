#!/usr/bin/env bash
# End-to-end tests of the outputs people open (issue 16): frames rendered as PNG,
# JPEG and TIFF against what oiiotool makes of the same frame's EXR beauty; the
# preview (size, encoding, resume and farm status with a missing or cut preview);
# the paths render prints; `hamilton preview --sheet` and `--movie` read back with
# oiiotool and ffprobe; the messages, exactly.
#   bash outputs_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
set -uo pipefail
# shellcheck source=cli_testing.sh
source "$2/tests/cli/cli_testing.sh"
cli_begin outputs_test tests/cli/outputs "$@"
command -v oiiotool > /dev/null || { echo "outputs_test: oiiotool missing (openimageio-tools)" >&2; exit 77; }
# Largest per-channel difference of two images (oiiotool --diff prints "Max error = X").
maxerr() { oiiotool "$1" "$2" --diff 2>&1 | sed -n 's/.*Max error *= *\([0-9.e+-]*\).*/\1/p' | head -1; }
meanerr() { oiiotool "$1" "$2" --diff 2>&1 | sed -n 's/.*Mean error *= *\([0-9.e+-]*\).*/\1/p' | head -1; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && a + 0 <= b + 0) }'; }

write_tiny_scene tiny.toml

# 1. PNG, TIFF, JPEG, HDR frames against the EXR beauty (one frame, rendered twice:
# frames are deterministic, so both renders hold the same beauty).
"$bin" render tiny.toml --frames 2 --output f.####.exr 2> err.txt || fail "render exr: $(cat err.txt)"
expect_eq "$(tail -1 err.txt)" "hamilton: wrote $work/f.0002.exr" "render prints the file of a still"
# The render's time is a number (issue 27): oiiotool prints a float attribute
# unquoted (a string quoted). This frame streamed; the preview's below did not.
render_seconds() { oiiotool --info -v "$1" | sed -n 's/^ *hamilton:render_seconds: *//p'; }
[[ "$(render_seconds f.0002.exr)" =~ ^[0-9]+\.[0-9]+$ ]] ||
  fail "render_seconds of a streamed EXR is not a float: [$(render_seconds f.0002.exr)]"
for ext in png tif jpg hdr; do
  "$bin" render tiny.toml --frames 2 --output "f.####.$ext" 2> err.txt || fail "render .$ext: $(cat err.txt)"
  [ -s "f.0002.$ext" ] || fail "no f.0002.$ext"
  # The frame's identity reads back (not from HDR: OIIO's reader drops it): --resume skips it.
  want="(0 rendered, 1 skipped)"; [ "$ext" = hdr ] && want="(1 rendered, 0 skipped)"
  "$bin" render tiny.toml --frames 2 --output "f.####.$ext" --resume 2> err.txt || fail "resume .$ext"
  grep -qF "$want" err.txt || fail "resume of a .$ext frame: $(grep frames err.txt)"
done
oiiotool f.0002.exr --ch R,G,B,A --unpremult --colorconvert linear sRGB -d uint8 -o ref.png
oiiotool f.0002.exr --ch R,G,B,A --unpremult --colorconvert linear sRGB -d uint16 -o ref.tif
oiiotool f.0002.exr --ch R,G,B --colorconvert linear sRGB -d uint8 -o ref_rgb.png
oiiotool f.0002.exr --ch R,G,B --colorconvert linear sRGB -d uint8 --attrib Compression jpeg:95 \
  --attrib jpeg:subsampling 4:4:4 -o ref.jpg
e=$(maxerr f.0002.png ref.png); le "$e" 0.00393 || fail "PNG vs oiiotool: max error $e > 1/255"
e=$(maxerr f.0002.tif ref.tif); le "$e" 0.00393 || fail "TIFF vs oiiotool: max error $e > 1/255"
# JPEG is lossy: ours must be as close to the exact composite (ref_rgb.png) as
# oiiotool's JPEG of it with the same settings (quality 95, 4:4:4), within 1/255 in
# the worst pixel and in the mean.
e=$(maxerr f.0002.jpg ref_rgb.png) r=$(maxerr ref.jpg ref_rgb.png)
le "$e" "$(awk -v r="$r" 'BEGIN { print r + 0.00393 }')" || fail "JPEG: max error $e, oiiotool's JPEG $r"
e=$(meanerr f.0002.jpg ref_rgb.png) r=$(meanerr ref.jpg ref_rgb.png)
le "$e" "$(awk -v r="$r" 'BEGIN { print r + 0.00393 }')" || fail "JPEG: mean error $e, oiiotool's JPEG $r"
expect_eq "$(oiiotool --info f.0002.png | sed 's/^f.0002.png *: *//')" "64 x   48, 4 channel, uint8 png" "PNG layout"
expect_eq "$(oiiotool --info f.0002.jpg | sed 's/^f.0002.jpg *: *//')" "64 x   48, 3 channel, uint8 jpeg" "JPEG layout"
expect_eq "$(oiiotool --info f.0002.tif | sed 's/^f.0002.tif *: *//')" "64 x   48, 4 channel, uint16 tiff" "TIFF layout"
oiiotool f.0002.exr --ch R,G,B -o ref_lin.exr
e=$(maxerr f.0002.hdr ref_lin.exr); le "$e" 0.01 || fail "HDR vs the linear beauty: max error $e"

# 2. Refusals, before any rendering, with the reason.
"$bin" render tiny.toml --frames 1 --output never/f.####.txt > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of .txt"
expect_eq "$(cat err.txt)" "hamilton: cannot write '$work/never/f.0001.txt': '.txt' is not an image format Hamilton writes; write one of .exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp" ".txt message"
"$bin" render tiny.toml --frames 1 --set 'output.preview="never/p.####.gif"' > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of a .gif preview"
# (output.* paths are relative to the scene file, here in the working directory.)
expect_eq "$(cat err.txt)" "hamilton: cannot write 'never/p.0001.gif': '.gif' is not an image format Hamilton writes; write one of .exr (every layer), .png, .jpg, .tif, .hdr, .tga, .webp, .bmp" ".gif preview message"
[ ! -e never ] || fail "a refused format wrote something"

# 3. The preview: beside every frame, downscaled, same encoding; the summary line.
cat > prev.toml <<'TOML'
# Outputs test scene with a preview.
[volume]
voxel_size = 0.046875
[render]
width = 64
height = 48
[output]
image = "seq/f.####.exr"
preview = "seq/preview/p.####.png"
preview_width = 32
[animation]
frames = [1, 3]
[[animation.track]]
target = "fractal.slice"
keys = [{ frame = 1, value = -0.1 }, { frame = 3, value = 0.1 }]
TOML
"$bin" render prev.toml 2> err.txt || fail "render with preview: $(cat err.txt)"
expect_eq "$(tail -1 err.txt)" "hamilton: wrote 3 frames (1-3): $work/seq/f.####.exr, previews $work/seq/preview/p.####.png" "render prints the patterns of a batch"
for f in 1 2 3; do
  expect_eq "$(oiiotool --info seq/preview/p.000$f.png | sed 's/^.*: *//')" "32 x   24, 4 channel, uint8 png" "preview $f size"
done
[[ "$(render_seconds seq/f.0002.exr)" =~ ^[0-9]+\.[0-9]+$ ]] ||
  fail "render_seconds of an EXR with a preview is not a float: [$(render_seconds seq/f.0002.exr)]"
# A PNG keeps it as text, unpadded.
[[ "$(render_seconds seq/preview/p.0002.png)" =~ ^\"[0-9]+\.[0-9]{3}\"$ ]] ||
  fail "render_seconds of a PNG preview: [$(render_seconds seq/preview/p.0002.png)]"
oiiotool seq/f.0002.exr --ch R,G,B,A --resize:filter=lanczos3 32x24 --unpremult --colorconvert linear sRGB -d uint8 -o ref_prev.png
e=$(maxerr seq/preview/p.0002.png ref_prev.png); le "$e" 0.00393 || fail "preview vs oiiotool --resize: max error $e > 1/255"

# Resume: a missing preview, then a cut-short one, re-render that frame only.
rm seq/preview/p.0002.png
"$bin" render prev.toml --resume 2> err.txt || fail "resume: $(cat err.txt)"
grep -q "(1 rendered, 2 skipped)" err.txt || fail "resume with a missing preview: $(grep frames err.txt)"
[ -s seq/preview/p.0002.png ] || fail "resume did not write the missing preview"
"$bin" farm status prev.toml --output seq/f.####.exr > status.txt 2>&1 || fail "farm status of a complete sequence: $(cat status.txt)"
size=$(stat -c %s seq/preview/p.0003.png); head -c $((size / 2)) seq/preview/p.0003.png > cut && mv cut seq/preview/p.0003.png
"$bin" farm status prev.toml --output seq/f.####.exr > status.txt 2>&1; rc=$?
expect_eq "$rc" 1 "farm status with a cut preview"
grep -qx "incomplete: 1 (3)" status.txt || fail "farm status did not count the cut preview: $(cat status.txt)"
"$bin" render prev.toml --resume 2> err.txt || fail "resume 2: $(cat err.txt)"
grep -q "(1 rendered, 2 skipped)" err.txt || fail "resume with a cut preview: $(grep frames err.txt)"
expect_eq "$(tail -1 err.txt)" "hamilton: wrote $work/seq/f.0003.exr, $work/seq/preview/p.0003.png" "resume prints the one frame it wrote"

# --output redirects the render: the scene's preview (and VDB) are not written, so
# the sequence's own preview stays as it was and --resume still sees it complete.
before=$(md5sum seq/preview/p.0001.png)
"$bin" render prev.toml --frames 1 --output wide.####.png 2> err.txt || fail "render --output: $(cat err.txt)"
expect_eq "$(md5sum seq/preview/p.0001.png)" "$before" "render --output rewrote the scene's preview"
expect_eq "$(tail -1 err.txt)" "hamilton: wrote $work/wide.0001.png" "render --output names only its own file"
sed 's|^preview_width = 32$|preview_width = 32\nvdb = "seq/v.####.vdb"|' prev.toml > prevvdb.toml
"$bin" render prevvdb.toml --frames 1 --output alone.####.exr 2> err.txt || fail "render --output with a scene vdb: $(cat err.txt)"
[ -e seq/v.0001.vdb ] && fail "render --output wrote the scene's VDB"
# What the command line itself names is written: a --set preview beside --output.
"$bin" render prev.toml --frames 1 --set 'output.preview="asked/p.####.png"' --output asked.####.exr 2> err.txt || fail "render --output with a --set preview: $(cat err.txt)"
[ -s asked/p.0001.png ] || fail "render --output dropped the preview --set asked for"

# filmic view: brighter midtones are compressed, so the picture differs from standard.
"$bin" render tiny.toml --frames 2 --set 'output.view="filmic"' --output filmic.####.png 2> /dev/null || fail "filmic"
e=$(maxerr filmic.0002.png f.0002.png); le 0.02 "$e" || fail "filmic equals standard (max difference $e)"

# 4. hamilton preview: the contact sheet of the EXR sequence.
"$bin" preview seq/f.####.exr --sheet sheet.png --columns 2 --width 40 2> err.txt || fail "sheet: $(cat err.txt)"
expect_eq "$(cat err.txt)" "hamilton: wrote sheet.png (3 frames, 2x2 tiles of 40x30, 104x128 pixels)" "sheet message"
expect_eq "$(oiiotool --info sheet.png | sed 's/^.*: *//')" "104 x  128, 3 channel, uint8 png" "sheet size"
"$bin" preview seq/preview/p.####.png --sheet psheet.jpg 2> err.txt || fail "sheet of PNGs: $(cat err.txt)"
[ -s psheet.jpg ] || fail "no sheet of the PNG previews"

# The movie, at the scene's frame rate (default 24) or --fps.
if command -v ffmpeg > /dev/null && command -v ffprobe > /dev/null; then
  "$bin" preview seq/f.####.exr --movie m.mp4 --scene prev.toml 2> err.txt || fail "movie: $(cat err.txt)"
  expect_eq "$(cat err.txt)" "hamilton: wrote m.mp4 (3 frames at 24 fps, H.264 crf 18)" "movie message"
  probe=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=codec_name,r_frame_rate,nb_read_frames -of csv=p=0 m.mp4)
  expect_eq "$probe" "h264,24/1,3" "ffprobe of the movie"
  "$bin" preview seq/f.####.exr --movie m12.mp4 --fps 12 --width 32 2> /dev/null || fail "movie --fps 12"
  probe=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames -of csv=p=0 m12.mp4)
  expect_eq "$probe" "h264,32,24,12/1,3" "ffprobe of the 12 fps movie"
else
  echo "outputs_test: ffmpeg missing: skipping the movie cases" >&2
fi
PATH=/nonexistent "$bin" preview seq/f.####.exr --movie never.mp4 > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code without ffmpeg"
expect_eq "$(cat err.txt)" "hamilton: cannot write 'never.mp4': ffmpeg is not installed (no ffmpeg on PATH; install the Debian package ffmpeg)" "no ffmpeg message"
"$bin" preview seq/f.####.exr > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of preview without an output"
expect_eq "$(cat err.txt)" "hamilton: preview: nothing to write; give --sheet FILE.png and/or --movie FILE.mp4" "no output message"
"$bin" preview nothing/f.####.exr --sheet never.png > /dev/null 2> err.txt; rc=$?
expect_eq "$rc" 2 "exit code of an empty pattern"
[ ! -e never.png ] && [ ! -e never.mp4 ] || fail "a refused preview wrote something"
[ -z "$(find . -name '.*.tmp-*')" ] || fail "temporaries left: $(find . -name '.*.tmp-*')"

cli_end outputs_test
