#!/usr/bin/env bash
# bench_quality: the picture-quality figures (issues 15 and 30), measured through the
# `hamilton` command (the whole process: volume build, render, EXR write) on this machine.
#
#   tools/bench/bench_quality.sh [BUILD_DIR] [THREADS]      (default build-r, 2)
#   environment: SPP (default "1 4 16 64"), REPEAT (default 3), SECTIONS (default "q d c a b"; also f),
#   REF_SPP (default 512, section q's references), REF_DIR (a folder holding them from an
#   earlier run, q_ref_TAG.FRAME.exr, e.g. that run's files: the references are the
#   denoiser-off uniform renders, the same for any build that renders them alike),
#   BASE_BUILD (a second build folder that (d) times alternately in the same run, with the ratio)
#
# (q) Issue 30's table: the classic still and turntable frames 1, 30, 60, 90 at 640×360
#     as shipped, each against its own REF_SPP-sample uniform render (denoiser off), in
#     display space (bench/display_error: sRGB over black, in 1/255, over the pixels the
#     reference covers): RMS and the 99th percentile of 8×8-block RMS (each block over
#     its 64 pixels), with the whole command's time. Then the boil: turntable frames 125 and 130 hold the same state (pixels
#     that differ must be 0), and frames 30 → 31 of the moving turntable: the RMS of
#     (f31 − f30) − (ref31 − ref30) in display space, what changes beyond the motion.
#     Q_SET="key=value ...": the shots (not the references) with these --set overrides,
#     e.g. a converged recipe against the same references.
# (a) Convergence: scenes/classic.toml at 640×360 at its own settings (2 samples,
#     adaptive up to 16 at threshold 0.08) against a 256-spp uniform render of the same
#     scene: RMSE of R,G,B (oiiotool --diff) and the whole command's wall time; then
#     the same for 1, 4, 16, 64 spp uniform, and adaptive (a quarter of the samples
#     first, up to 4× them, threshold 0.01): equal-time error is the field's measure,
#     so compare rows of equal time.
# (b) Temporal stability: scenes/turntable.toml frames 1 and 2 with the same look; the
#     largest difference over pixels that are background in both (static regions) must
#     be 0 (no sample pattern that moves with the camera), and the frame-to-frame RMS of
#     the whole image is printed beside frame 1's own noise (RMS against 256 spp).
# (c) POV-Ray 3.7 on the classic scene at 640×360 and 1920×1080: area_light 5×5 jitter
#     (adaptive 1) and radiosity; its wall time, ours as shipped, and /tmp/pov_side_by_side.png
#     (POV-Ray left, Hamilton right; docs/images/classic-povray-area-radiosity.png is
#     one, from 2026-12-17).
# (f) The floor that sampling alone leaves (issue 30): each of (q)'s shots with
#     shadows and the sky's visibility off (render.shadows=false, ambient_occlusion=0:
#     nothing stochastic but where a pixel's samples fall), against its own REF_SPP-
#     sample render of the same (f_ref_TAG.FRAME.exr in REF_DIR are kept), at the
#     shipped sampling and at lower adaptive thresholds and uniform counts (FLOOR_LADDER,
#     "samples:threshold:cap" items), with each command's CPU seconds (user + system)
#     beside the shot rendered as shipped: what no treatment of the visibility (denoiser,
#     distance-estimate AO, cone-traced shadows) can go below at that sampling. Then
#     the boil of (q) (turntable 30 -> 31 beyond the real motion) at each sampling.
# (d) The shipped still: scenes/classic.toml at 1920×1080 as shipped, whole process,
#     THREADS threads, best of 3 (the issue's target: ≤ 2.5 s on 2 cores).
set -euo pipefail
BUILD=${1:-build-r}
THREADS=${2:-2}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
H=$ROOT/$BUILD/hamilton
OUT=${BENCH_OUT:-$(mktemp -d /tmp/hamilton_bench_quality.XXXXXX)}
mkdir -p "$OUT"
CLASSIC=$ROOT/scenes/classic.toml
# The look of the shipped scenes (see docs/DESIGN.md "Lights, sky, lens and sampling"),
# for the turntable of (b); scenes/classic.toml has it already.
LOOK=(--set 'light[0].radius=0.5' --set render.shadow_samples=2
      --set sky.intensity=0.3 --set 'sky.color=[0.55,0.7,1.0]' --set 'sky.ground=[0.3,0.22,0.15]'
      --set render.ambient_occlusion=2 --set render.ao_distance=0.4
      --set render.filter=blackman-harris)
SMALL=(--set render.width=640 --set render.height=360)

render() { # OUTFILE ARGS... → prints the wall seconds of the whole process (its CPU seconds in OUTFILE.time)
    local out=$1; shift
    local t0 t1
    t0=$(date +%s.%N)
    /usr/bin/time -f '%U %S' -o "$out.time" "$H" render --threads "$THREADS" --output "$out" "$@" 2>"$out.log"
    t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc -l
}
rmse() { oiiotool "$1" --ch R,G,B "$2" --ch R,G,B --diff 2>&1 | sed -n 's/.*RMS error = //p'; }
DE=$ROOT/$BUILD/bench/display_error

echo "bench_quality: $H, $THREADS threads, files in $OUT"
section_q() {
local QS=() kv
for kv in ${Q_SET:-}; do QS+=(--set "$kv"); done
echo "(q) display-space error at 640x360 ${Q_SET:+with $Q_SET, }as shipped otherwise, against ${REF_SPP:-512} uniform samples (1/255 of sRGB)"
local REF=(--set render.adaptive_threshold=0 --set render.samples=${REF_SPP:-512} --set render.denoise=false)
printf '  %-26s %8s %8s %8s %10s\n' "render" "wall s" "CPU s" "RMS" "p99 block"
local TURN=$ROOT/scenes/turntable.toml
for shot in "classic|$CLASSIC|1" "turntable 1|$TURN|1" "turntable 30|$TURN|30" "turntable 31|$TURN|31" \
            "turntable 60|$TURN|60" "turntable 90|$TURN|90"; do
    IFS='|' read -r name scene frame <<<"$shot"
    local tag=${name// /_}
    local ref="$OUT/q_ref_$tag.$(printf %04d "$frame").exr"
    if [ -n "${REF_DIR:-}" ] && [ -f "$REF_DIR/q_ref_$tag.$(printf %04d "$frame").exr" ]; then
        ln -sf "$REF_DIR/q_ref_$tag.$(printf %04d "$frame").exr" "$ref" # kept references (REF_DIR)
    else
        render "$OUT/q_ref_$tag.####.exr" "$scene" "${SMALL[@]}" "${REF[@]}" --frames "$frame" >/dev/null
    fi
    t=$(render "$OUT/q_$tag.####.exr" "$scene" "${SMALL[@]}" "${QS[@]}" --frames "$frame")
    c=$(awk '{ printf "%.2f", $1 + $2 }' "$OUT/q_$tag.####.exr.time")
    read -r e p _ < <("$DE" "$OUT/q_ref_$tag.$(printf %04d "$frame").exr" "$OUT/q_$tag.$(printf %04d "$frame").exr")
    printf '  %-26s %8.3f %8s %8s %10s\n' "$name" "$t" "$c" "$e" "$p"
done
render "$OUT/q_held.####.exr" "$TURN" "${SMALL[@]}" "${QS[@]}" --frames 125,130 >/dev/null
if idiff -q -fail 0 -failpercent 0 -warn 0 "$OUT/q_held.0125.exr" "$OUT/q_held.0130.exr" >/dev/null 2>&1; then
    echo "  held state, turntable 125 vs 130: every pixel of every channel equal"
else
    echo "  held state, turntable 125 vs 130: DIFFER ($(idiff -fail 0 -failpercent 0 -warn 0 "$OUT/q_held.0125.exr" \
        "$OUT/q_held.0130.exr" 2>&1 | grep -m1 -o '[0-9]* pixels ([0-9.e+-]*%) over 0'))"
fi
echo "  motion, turntable 30 -> 31: RMS of (f31 - f30) - (ref31 - ref30) = $("$DE" --motion \
    "$OUT/q_ref_turntable_30.0030.exr" "$OUT/q_ref_turntable_31.0031.exr" \
    "$OUT/q_turntable_30.0030.exr" "$OUT/q_turntable_31.0031.exr")"
}
section_a0() {
echo "(a) convergence, classic 640x360, RMSE of RGB against 256 spp"
UNIFORM=(--set render.adaptive_threshold=0)
render "$OUT/ref.####.exr" "$CLASSIC" "${SMALL[@]}" "${UNIFORM[@]}" --set render.samples=256 >/dev/null
printf '  %-28s %8s %10s\n' "samples" "wall s" "RMSE"
t=$(render "$OUT/shipped.####.exr" "$CLASSIC" "${SMALL[@]}")
printf '  %-28s %8.3f %10s\n' "as shipped (2, adaptive 16)" "$t" "$(rmse "$OUT/shipped.0001.exr" "$OUT/ref.0001.exr")"
}
section_a() {
for n in ${SPP:-1 4 16 64}; do
    t=$(render "$OUT/u$n.####.exr" "$CLASSIC" "${SMALL[@]}" "${UNIFORM[@]}" --set render.samples=$n)
    printf '  %-28s %8.3f %10s\n' "uniform $n" "$t" "$(rmse "$OUT/u$n.0001.exr" "$OUT/ref.0001.exr")"
    first=$(( n / 4 > 0 ? n / 4 : 1 ))
    t=$(render "$OUT/a$n.####.exr" "$CLASSIC" "${SMALL[@]}" --set render.samples=$first \
        --set render.max_samples=$(( 4 * n )) --set render.adaptive_threshold=0.01)
    printf '  %-28s %8.3f %10s\n' "adaptive $first..$(( 4 * n ))" "$t" "$(rmse "$OUT/a$n.0001.exr" "$OUT/ref.0001.exr")"
done
}

section_b() {
echo "(b) temporal stability, turntable frames 1 and 2, 640x360"
TURN=$ROOT/scenes/turntable.toml
render "$OUT/t.####.exr" "$TURN" "${LOOK[@]}" --set render.samples=4 --frames 1-2 >/dev/null
render "$OUT/tref.####.exr" "$TURN" "${LOOK[@]}" --set render.samples=256 --frames 1 >/dev/null
# |frame 1 − frame 2| where both are background (alpha exactly 0 in both; a partly
# covered pixel is not static): the mask 1 − clamp(10⁶ A, 0, 1) of each frame.
oiiotool "$OUT/t.0001.exr" --ch R,G,B "$OUT/t.0002.exr" --ch R,G,B --absdiff \
    "$OUT/t.0001.exr" --ch A,A,A --mulc 1e6 --clamp:min=0:max=1 --mulc -1 --addc 1 --mul \
    "$OUT/t.0002.exr" --ch A,A,A --mulc 1e6 --clamp:min=0:max=1 --mulc -1 --addc 1 --mul \
    -o "$OUT/static_diff.exr"
echo "  static regions: largest |frame 1 - frame 2| = $(oiiotool "$OUT/static_diff.exr" --printstats 2>&1 | sed -n 's/.*Max: *//p' | head -1)"
echo "  whole image: RMS frame 1 - frame 2 = $(rmse "$OUT/t.0001.exr" "$OUT/t.0002.exr"); frame 1 noise (vs 256 spp) = $(rmse "$OUT/t.0001.exr" "$OUT/tref.0001.exr")"
}

section_c() {
# POV_SIZES: the sizes it times (default "640 360 1920 1080"); the side-by-side is the first.
echo "(c) POV-Ray 3.7, area_light 5x5 jitter + radiosity, classic"
if command -v povray >/dev/null; then
    cat >"$OUT/classic_area.pov" <<'POV'
#version 3.7;
global_settings { assumed_gamma 1.0 radiosity { count 100 error_bound 0.8 recursion_limit 1 } }
// Hamilton's camera: right -x*aspect mirrors POV-Ray's left-handed one (tests/render).
camera { perspective location <0,0,-3.2> look_at <0,0,0> up y right -x*16/9 angle 67.2 }
light_source { <3,4,-5> color rgb 1 area_light <1,0,0>, <0,1,0>, 5, 5 adaptive 1 jitter circular orient }
background { color rgb 0 }
// The sky as ours: ground at -y to color at +y, linear in y over [-1, 1] (gradient y alone
// repeats over [0, 1] and put the ground color overhead).
sky_sphere { pigment { gradient y scale 2 translate -y color_map { [0 color rgb <0.3,0.22,0.15>*0.3] [1 color rgb <0.55,0.7,1.0>*0.3] } } }
julia_fractal { <-0.291,-0.399,0.339,0.437> quaternion sqr max_iteration 10 precision 200 slice <0,0,0,1>, 0
  pigment { color rgb <0.9,0.6,0.3> } finish { ambient 0 diffuse 0.8 specular 0.3 } }
POV
    set -- ${POV_SIZES:-640 360 1920 1080}
    local first=1
    while [ $# -ge 2 ]; do
        local w=$1 h=$2; shift 2
        t0=$(date +%s.%N)
        povray +I"$OUT/classic_area.pov" +O"$OUT/pov${w}.png" +W"$w" +H"$h" -A +WT"$THREADS" -D -V -GA +FN >/dev/null 2>&1
        t1=$(date +%s.%N)
        local tp t
        tp=$(echo "$t1 - $t0" | bc -l)
        t=$(render "$OUT/side${w}.####.exr" "$CLASSIC" --set render.width="$w" --set render.height="$h")
        printf '  %sx%s: POV-Ray %.2f s wall, Hamilton (as shipped) %.2f s wall: %.1fx\n' "$w" "$h" "$tp" "$t" \
            "$(echo "$tp / $t" | bc -l)"
        if [ $first = 1 ]; then
            oiiotool "$OUT/side${w}.0001.exr" --ch R,G,B -colorconvert linear sRGB -o "$OUT/side.png"
            oiiotool "$OUT/pov${w}.png" --ch R,G,B "$OUT/side.png" --mosaic 2x1 -o /tmp/pov_side_by_side.png
            echo "  wrote /tmp/pov_side_by_side.png (POV-Ray left, Hamilton right, ${w}x${h})"
            first=0
        fi
    done
else
    echo "  povray not found: skipped"
fi
}

render_cpu() { # OUTFILE ARGS... → prints the CPU seconds (user + system) of the whole process
    render "$@" >/dev/null
    awk '{ printf "%.2f", $1 + $2 }' "$1.time"
}
section_f() {
echo "(f) the floor: shadows and sky visibility off, 640x360, against ${REF_SPP:-512} uniform samples (1/255 of sRGB)"
local NOVIS=(--set render.shadows=false --set render.ambient_occlusion=0 --set render.denoise=false)
local REF=(--set render.adaptive_threshold=0 --set render.samples=${REF_SPP:-512})
local TURN=$ROOT/scenes/turntable.toml
local ladder=${FLOOR_LADDER:-"1:0.1:16 1:0.05:64 1:0.03:64 2:0.02:64 16:0:16 64:0:64"}
printf '  %-14s %-14s %8s %8s %10s\n' "shot" "sampling" "CPU s" "RMS" "p99 block"
for shot in "classic|$CLASSIC|1" "turntable 1|$TURN|1" "turntable 30|$TURN|30" "turntable 60|$TURN|60" \
            "turntable 90|$TURN|90"; do
    IFS='|' read -r name scene frame <<<"$shot"
    local tag=${name// /_} f4
    f4=$(printf %04d "$frame")
    local ref="$OUT/f_ref_$tag.$f4.exr"
    if [ -n "${REF_DIR:-}" ] && [ -f "$REF_DIR/f_ref_$tag.$f4.exr" ]; then
        ln -sf "$REF_DIR/f_ref_$tag.$f4.exr" "$ref"
    else
        render "$OUT/f_ref_$tag.####.exr" "$scene" "${SMALL[@]}" "${NOVIS[@]}" "${REF[@]}" --frames "$frame" >/dev/null
        [ -n "${REF_DIR:-}" ] && cp "$ref" "$REF_DIR/"
    fi
    local c
    c=$(render_cpu "$OUT/f_shipped_$tag.####.exr" "$scene" "${SMALL[@]}" --frames "$frame")
    printf '  %-14s %-14s %8s %8s %10s\n' "$name" "as shipped" "$c" "(with shadows and sky)" ""
    for item in $ladder; do
        IFS=':' read -r n th cap <<<"$item"
        local label="$n..$cap @ $th"
        [ "$th" = 0 ] && label="uniform $n"
        c=$(render_cpu "$OUT/f_$tag.####.exr" "$scene" "${SMALL[@]}" "${NOVIS[@]}" --frames "$frame" \
            --set render.samples="$n" --set render.adaptive_threshold="$th" --set render.max_samples="$cap")
        read -r e p _ < <("$DE" "$ref" "$OUT/f_$tag.$f4.exr")
        printf '  %-14s %-14s %8s %8s %10s\n' "$name" "$label" "$c" "$e" "$p"
    done
done
# The boil at the floor: turntable 30 -> 31 as in (q), each frame against its own reference.
local r30="$OUT/f_ref_turntable_30.0030.exr" r31="$OUT/f_ref_turntable_31.0031.exr"
if [ -n "${REF_DIR:-}" ] && [ -f "$REF_DIR/f_ref_turntable_31.0031.exr" ]; then
    ln -sf "$REF_DIR/f_ref_turntable_31.0031.exr" "$r31"
else
    render "$OUT/f_ref_turntable_31.####.exr" "$TURN" "${SMALL[@]}" "${NOVIS[@]}" "${REF[@]}" --frames 31 >/dev/null
    [ -n "${REF_DIR:-}" ] && cp "$r31" "$REF_DIR/"
fi
for item in $ladder; do
    IFS=':' read -r n th cap <<<"$item"
    local label="$n..$cap @ $th"
    [ "$th" = 0 ] && label="uniform $n"
    render "$OUT/f_motion.####.exr" "$TURN" "${SMALL[@]}" "${NOVIS[@]}" --frames 30-31 \
        --set render.samples="$n" --set render.adaptive_threshold="$th" --set render.max_samples="$cap" >/dev/null
    printf '  motion 30 -> 31, %-14s RMS beyond the real motion %s\n' "$label" \
        "$("$DE" --motion "$r30" "$r31" "$OUT/f_motion.0030.exr" "$OUT/f_motion.0031.exr")"
done
}

section_d() {
echo "(d) classic 1920x1080 as shipped, whole process, best of ${REPEAT:-3}; load: $(cut -d' ' -f1-3 /proc/loadavg)"
best=1000000000 base=1000000000
for i in $(seq "${REPEAT:-3}"); do
    t=$(render "$OUT/full.####.exr" "$CLASSIC" --set render.width=1920 --set render.height=1080)
    best=$(echo "if ($t < $best) $t else $best" | bc -l)
    if [ -n "${BASE_BUILD:-}" ]; then # a baseline build, alternating with this one in the same run
        t=$(H=$ROOT/$BASE_BUILD/hamilton render "$OUT/base.####.exr" "$CLASSIC" \
            --set render.width=1920 --set render.height=1080)
        base=$(echo "if ($t < $base) $t else $base" | bc -l)
    fi
done
printf '  best %.3f s (target 2.5 s on 2 cores)\n' "$best"
[ -n "${BASE_BUILD:-}" ] && printf '  baseline %s: best %.3f s, ratio %.2f\n' "$BASE_BUILD" "$base" "$(echo "$base / $best" | bc -l)"
return 0
}

for section in ${SECTIONS:-q d c a b}; do
    case $section in
        q) section_q ;;
        a) section_a0; section_a ;;
        b) section_b ;;
        c) section_c ;;
        d) section_d ;;
        f) section_f ;;
    esac
done
