# Shared by the golden-image tests (tests/golden/*_test.sh) and by
# tools/update_golden.sh. Sourced, not run; it is not a test itself.
#
# A golden case renders one small frame (160x120) of a scene in scenes/ and compares
# it with the reference EXR tests/golden/ref/NAME.exr through `hamilton diff`, one
# call per group of channels with thresholds chosen for that group (each test script
# states its thresholds and why), and one more per group for its hard limit
# (golden_limit: how many pixels may be grossly wrong). A WARN verdict passes but is
# reported and keeps the output; FAIL (2) or cannot compare (3) fails the test and
# keeps, under BUILD/golden/NAME/, the render (out.exr), the difference images
# (GROUP.diff.png and .exr) and an HTML report (GROUP.report/index.html). A passing
# run removes them.
#
# References change only deliberately: tools/update_golden.sh NAME re-renders them,
# after which look at the difference (the script prints it) and say why in the commit.

# The render arguments of each case (scene path relative to the source folder, then
# options); every case is 160x120 so references stay small.
golden_case_args() {
    case "$1" in
        # The still, volume path (256^3 level set, ray-marched through Embree).
        classic) echo "scenes/classic.toml" ;;
        # The same still in direct mode (analytic distance estimate, no volume).
        classic-direct) echo "scenes/classic.toml --direct" ;;
        # An animated frame: fractal.slice from a Catmull-Rom track (frame 40 of 120:
        # w ~ -0.2); the scene's 512^3 volume is coarsened to 256^3 to keep it quick.
        slice-sweep-f40) echo "scenes/slice-sweep.toml --frames 40 --set volume.voxel_size=0.01171875" ;;
        # An animated camera: a slerped quaternion orientation track (frame 20 of 120,
        # 60 degrees round the turntable).
        turntable-f20) echo "scenes/turntable.toml --frames 20" ;;
        *) return 1 ;;
    esac
}

golden_cases="classic classic-direct slice-sweep-f40 turntable-f20"

# golden_render HAMILTON SOURCE_DIR NAME OUTPUT.exr: renders case NAME to OUTPUT.
golden_render() {
    local hamilton=$1 src=$2 name=$3 output=$4
    local args
    args=$(golden_case_args "$name") || { echo "golden: unknown case '$name'" >&2; return 2; }
    local scene=${args%% *} rest=""
    [[ "$args" == *" "* ]] && rest=${args#* }
    # shellcheck disable=SC2086  # rest holds several options
    "$hamilton" render "$src/$scene" $rest --set render.width=160 --set render.height=120 \
        --output "$output" 2>"$output.log" || {
        echo "golden $name: render failed:" >&2
        cat "$output.log" >&2
        return 2
    }
    rm -f "$output.log"
}

# golden_begin HAMILTON SOURCE_DIR BUILD_DIR NAME: renders the case into
# BUILD/golden/NAME/out.exr; fails (exit 1) when the reference is missing: a golden
# test has no prerequisite to skip on.
golden_begin() {
    golden_hamilton=$1
    golden_src=$2
    golden_name=$4
    golden_ref="$golden_src/tests/golden/ref/$golden_name.exr"
    golden_dir="$3/golden/$golden_name"
    golden_status=0
    if [[ ! -f "$golden_ref" ]]; then
        echo "golden $golden_name: FAILED: no reference $golden_ref (create it deliberately with tools/update_golden.sh $golden_name)"
        exit 1
    fi
    rm -rf "$golden_dir"
    mkdir -p "$golden_dir"
    golden_render "$golden_hamilton" "$golden_src" "$golden_name" "$golden_dir/out.exr" || exit 1
}

# golden_compare GROUP CHANNELS DIFF_OPTIONS...: compares CHANNELS ("" for the whole
# channel set, every channel) of the render with the reference.
golden_compare() {
    local group=$1 channels=$2
    shift 2
    local code=0
    local select=()
    [[ -n "$channels" ]] && select=(--channels "$channels")
    "$golden_hamilton" diff "$golden_ref" "$golden_dir/out.exr" "${select[@]}" "$@" \
        --diff-image "$golden_dir/$group.diff.png" --diff-image "$golden_dir/$group.diff.exr" \
        --report "$golden_dir/$group.report" >"$golden_dir/$group.txt" 2>"$golden_dir/$group.err" || code=$?
    local verdict
    verdict=$(tail -n 1 "$golden_dir/$group.txt" 2>/dev/null || true)
    case $code in
        0) echo "golden $golden_name $group: $verdict" ;;
        1) echo "golden $golden_name $group: $verdict (passes with a warning)"
           golden_status=$((golden_status > 1 ? golden_status : 1)) ;;
        2) echo "golden $golden_name $group: $verdict"
           cat "$golden_dir/$group.txt"
           golden_status=2 ;;
        *) echo "golden $golden_name $group: exit $code: $(grep -m1 '^hamilton: ' "$golden_dir/$group.err" || true)"
           golden_status=2 ;;
    esac
}

# golden_limit GROUP CHANNELS ERROR PERCENT: the hard limit of a group: it fails when
# more than PERCENT % of the pixels are off by more than ERROR in CHANNELS. A group's
# own budget (golden_compare's --failpercent) lets its failing pixels be off by any
# amount; the limit caps how many of them may be grossly wrong (silhouette flips),
# so that a small patch of wrong pixels fails. Kept, on failure, as GROUP-limit.*.
golden_limit() {
    local group=$1 channels=$2 error=$3 percent=$4
    golden_compare "$group-limit" "$channels" --fail "$error" --failpercent "$percent" \
        --warn "$error" --warnpercent "$percent" --no-ssim
}

# golden_end: the test's exit status; keeps the output on a warning or failure.
# The checks every golden scene shares after its color, depth and normal groups.
golden_iterations_and_limits() {
    # Iterations (iterations.Y, the smooth escape count that the palette color mode
    # colors by: 0 on the background, in [0, N + 1] = [0, 11] on hits): fail beyond 0.05
    # on over 4 % of the pixels, or any error beyond 11 (a value out of its range). The
    # budget is wide because the count jumps by about 1 across the boundary of K_N (a
    # point escaping at the last step counts about N + 1, one that never escapes N), and
    # surface hits lie on it: up to 1.3 % of the pixels jump under the perturbation above.
    # Warn beyond 0.01 on over 3 %.
    golden_compare iterations iterations.Y --fail 0.05 --failpercent 4 --hardfail 11 --warn 0.01 --warnpercent 3 \
        --no-ssim

    # Hard limits. The budgets above let up to 0.5 % of the pixels (96) fail by any
    # amount, so a wholly wrong patch of 96 pixels would pass them. At most 0.05 % (9
    # pixels: silhouette flips) may be grossly wrong: off by more than 0.25 in color,
    # 0.25 world units in depth, 0.75 in a normal component (about 45 degrees) or 1.5 in
    # the iteration count (beyond the jump of about 1 at the boundary of K_N).
    golden_limit color RGBA,albedo 0.25 0.05
    golden_limit depth Z,P 0.25 0.05
    golden_limit normal N 0.75 0.05
    golden_limit iterations iterations.Y 1.5 0.05
}

golden_end() {
    if [[ $golden_status -eq 0 ]]; then
        rm -rf "$golden_dir"
        return 0
    fi
    echo "golden $golden_name: output kept in $golden_dir: out.exr (the render), GROUP.diff.png/.exr" \
         "(difference heat maps), GROUP.report/index.html (side by side), GROUP.txt (metrics)"
    if [[ $golden_status -ge 2 ]]; then
        echo "golden $golden_name: FAILED against $golden_ref. If the change is intended, look at the" \
             "report, then run tools/update_golden.sh $golden_name and say why in the commit."
        return 1
    fi
    return 0
}
