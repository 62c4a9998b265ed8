#pragma once
/// \file denoise.h
/// The denoiser (render.denoise): an edge-stopping à-trous filter of the frame's two
/// visibilities, not of its colour.
///
/// What is noisy in a Hamilton frame is what random rays estimate: the sky's (or AO's)
/// visibility and the soft lights' shadows. The shader keeps both terms of every hit
/// twice (ShadeResult): as the rays saw them (seen) and as they would be with every ray
/// open (open), from the same directions. Their ratio V = seen / open, per channel, is a
/// visibility in [0, 1] that holds no albedo, no palette and no N·L: the texture that a
/// filter of the colour would blur is not in it. The denoiser filters V of each term
/// and puts the frame back together,
///   RGB' = RGB + 2^exposure · Σ_terms open · (Ṽ − V),
/// so that a pixel's colour changes only by its visibility's noise; the background,
/// the albedo, the shading and the edges between different surfaces stay the raw
/// render's own. Where nothing is occluded (V = 1 around it) nothing changes.
///
/// The filter (Dammertz et al. 2010, "Edge-avoiding à-trous wavelet transform for
/// fast global illumination filtering"; the weights of Schied et al. 2017, SVGF):
/// kDenoiseIterations passes of a 3×3 kernel (1/4, 1/2, 1/4)² with holes, its taps
/// 2^i pixels apart in pass i (4 passes: a radius of 15 pixels). A tap q of pixel p
/// weighs
///   h(q) · max(0, n_p·n_q)^64 · exp(−|n_p·(P_q − P_p)| / f_p)
///        · exp(−|V_p − V_q| / (4 σ_p + 10⁻³)),
/// n the normal, P the world position, f_p the world size of a pixel at p's depth (taps
/// on p's tangent plane count at any distance; a tap on another fold, a few footprints
/// off that plane, weighs nothing; dividing by the tap's distance, as SVGF does with
/// depth, let taps 8 pixels away cross such folds and cost 2 % more error), σ_p the
/// standard deviation of p's visibility estimate: the
/// last factor keeps a penumbra's edge, which is real, where the differences exceed
/// the noise. σ² starts as the binomial variance of the pixel's rays,
/// V̄(1 − V̄)/K (K the rays over its samples, V̄ = (K·V + ½)/(K + 1)), and each pass
/// carries it as Σ w² σ²_q / (Σ w)². Pixels without a hit, and a term whose open
/// value is 0 (a light below the horizon), take no part.
///
/// One visibility per term, not one per channel: the correction takes the open value's
/// colour (the hidden sky is bluer or browner than the whole, by a few per cent of a
/// term that is itself the noise), and the filter moves a third of the data.
///
/// Deterministic: each pass reads the previous pass's planes whole and writes new ones,
/// rows in parallel, in plain float arithmetic built for baseline x86-64 (no FMA to
/// contract into); the same pixels for any thread count and on every x86-64.

#include "render/framebuffer.h"

#include <array>
#include <cstddef>

namespace hamilton::render {

/// A frame's two stochastic terms (the sky or AO term, the lights' terms), per pixel
/// as the renderer writes them: the pixel's mean open value (RGB), its visibility
/// V = Y(seen) / Y(open) (1 where open is 0) and the variance of V.
struct VisibilityPlanes {
    static constexpr int kTerms = 2; ///< 0: ambient (sky or AO), 1: lights
    int width = 0, height = 0;
    std::array<std::array<ScratchPlane, 3>, kTerms> open;
    std::array<ScratchPlane, kTerms> visibility, variance;

    /// Planes of width × height with unspecified values (the renderer writes every pixel).
    void reshape(int width_, int height_);
    std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }
};

/// The filter's passes (radius 2^kDenoiseIterations − 1 pixels). Four: on the shipped
/// scenes a fifth changed the display-space error by under 2 % (a radius of 31 pixels
/// reaches across folds that the guides cannot tell apart), three left grain in the
/// sky-lit hollows that the eye sees.
constexpr int kDenoiseIterations = 4;

/// Bytes per pixel the denoiser needs beside the framebuffer's other planes (its raw
/// planes, VisibilityPlanes and the filter's two sets of planes), for the memory estimate of frame_checks.h.
std::size_t denoisePixelBytes();

/// Filters `planes`' visibilities guided by `fb`'s normals (N), positions (P) and
/// depth (Z), and rewrites fb's R, G, B as the header says, after copying them to
/// the raw planes (Channel::RawR…); sets fb.denoised. `pixelSize`: the world size of
/// a pixel one unit from the camera (its angle, Camera::pixelAngle). `exposureScale`:
/// 2^render.exposure, which fb's R, G, B already carry and `planes`' open values do
/// not. Throws ValueError when the planes' size is not fb's.
void denoiseFrame(Framebuffer& fb, const VisibilityPlanes& planes, float pixelSize, float exposureScale);

} // namespace hamilton::render
