#!/usr/bin/env bash
# Golden image "slice-sweep-f40": an animated frame: frame 40 of scenes/slice-sweep.toml, whose fractal.slice follows a Catmull-Rom track (volume coarsened to 256^3), rendered at 160x120
# and compared with tests/golden/ref/slice-sweep-f40.exr (see tests/golden/golden_lib.sh for
# what is kept on failure, and tools/update_golden.sh to regenerate the reference).
#
# Why these thresholds. The renderer is deterministic (every random number derives
# from the seed, pixel and sample; the denoiser is deterministic too), so on the
# machine and build that made the reference the output is bitwise identical, at any
# thread count. The thresholds absorb what another compiler, libm or CPU may change
# (FMA contraction, SIMD width, exp/log rounding): a few ulps in a hit distance, which
# moves grazing hits and can flip single silhouette pixels. As a stand-in for that
# (far larger than float rounding) the camera was moved by 1e-4 world units
# (camera.position z -3.2 -> -3.2001, 3e-5 relative); measured here:
#   color max 0.018, 0.005 % over 0.01, 0.51 % over 0.002; depth 0.016 % over 0.01; normals 0.021 % over 0.05, 0.083 % over 0.01.
#   iterations 0.04 % over 0.05, 0.24 % over 0.01; grossly off (the limits): color 0, depth 0, normals 1, iterations 0 pixels.
# A real instance of such a change: the volume builder's rewrite onto the batched
# kernel, run here as its AVX2/FMA clone (commit d588505; a CPU without AVX2 runs the
# baseline clone, with other rounding) changed this render by
#   color 0.16 % of pixels over 0.01 (1.5 % over 0.002: a warning), depth
#   0.04 % over 0.01, normals 0.06 % over 0.05.
# The failing budgets below are at least 3x those figures, while real changes fail by far:
#   frame 41 instead of 40 (the track evaluated one frame off): 20 % of color pixels, 7.7 % depth, 23 % normals.
#   iterations 26 % over 0.05 (frame 41); the limits: 187 color pixels over 0.25, 86 depth over 0.25.
#
# Usage: slice_sweep_f40_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR  (no skip: a missing reference fails)
set -euo pipefail
# shellcheck source=golden_lib.sh
source "$2/tests/golden/golden_lib.sh"
golden_begin "$1" "$2" "$3" slice-sweep-f40

# Layout: same size and the same 18 channels (R,G,B,A, Z, N, P, albedo, iterations, and
# raw: the shipped scenes are denoised),
# none NaN where the reference is finite; no value threshold (1e39 exceeds even the
# background depth, the largest float 3.4e38).
golden_compare layout "" --fail 1e39 --warn 1e39 --no-ssim

# Color (premultiplied RGBA and albedo, display range 0..1): a value fails beyond
# 0.01 (2.5/255, below what one sees), and up to 0.5 % of the pixels (96 of 19200:
# flipped silhouette pixels, grazing highlights) may; no --hardfail, since a flipped
# silhouette pixel legitimately differs by up to 1. Warn beyond 0.002 on over 1 %.
golden_compare color RGBA,albedo --fail 0.01 --failpercent 0.5 --warn 0.002 --warnpercent 1

# Geometry (Z camera distance and P position, world units; the camera is 3.2 away and
# a voxel is 0.0117): fail beyond 0.01 on over 0.5 % of the pixels (a hit moving by
# most of a voxel); a silhouette flip counts as one pixel (background Z is 3.4e38).
# Warn beyond 0.002 on over 0.5 %.
golden_compare depth Z,P --fail 0.01 --failpercent 0.5 --warn 0.002 --warnpercent 0.5

# Normals (unit vectors, from the grid gradient or the distance estimate): fail beyond
# 0.05 (about 3 degrees) on over 0.5 % of the pixels; normals are the most sensitive
# channel at grazing spots and thin features. Warn beyond 0.01 on over 1 %. Two unit
# vectors (or one and the background's 0) differ by at most 2 in a component: any
# error beyond (--hardfail 2) is a normal that is not unit length.
golden_compare normal N --fail 0.05 --failpercent 0.5 --hardfail 2 --warn 0.01 --warnpercent 1

# The iterations layer and the hard limits, the same for every scene (golden_lib.sh).
golden_iterations_and_limits

golden_end
