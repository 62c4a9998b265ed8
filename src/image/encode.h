#pragma once
/// \file encode.h
/// Frames and previews in the formats people open. The renderer's beauty (linear
/// RGB with the background already averaged in, and A the fraction of samples that
/// hit) is written to the image formats of OutputKind::Image (util/output_kind.h), by extension:
///
/// | Extension | Encoding | Channels | Values |
/// |---|---|---|---|
/// | .exr | every layer (render/exr_output.cpp; a preview gets R,G,B,A half) | all | linear |
/// | .png .tga .webp .tif .tiff | display, 8 bits (.tif: 16) | R,G,B,A straight alpha | view, clamped, sRGB |
/// | .jpg .jpeg .bmp .ppm .pnm, ... | display, 8 bits | R,G,B over render.background | view, clamped, sRGB |
/// | .hdr | linear | R,G,B over render.background | linear, unclamped |
///
/// The display encoding of a pixel with color C (the EXR's R,G,B) and alpha A:
/// straight color S = (C − (1 − A)·background) / A where the format has alpha
/// (S = C where A = 0), else the composite C itself; then the view (standard:
/// S itself; filmic: filmicTone), clamped to [0, 1], sRGB transfer function
/// (IEC 61966-2-1), quantised to 8 or 16 bits. With the default black background
/// this is exactly `oiiotool FRAME.exr --ch R,G,B,A --unpremult --colorconvert
/// linear sRGB -o FRAME.png` (tests/image/encode_test.cpp compares them).
///
/// Every OIIO call of frame output lives in src/image (this file, frame_file.h),
/// so a later change can write EXR through OpenEXR alone.

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace hamilton::image {

/// The view transform of display encodings (output.view).
enum class View { Standard, Filmic };

/// How a file receives a frame.
enum class Encoding {
    Layers,   ///< OpenEXR: every layer of the frame
    Display,  ///< 8 or 16 bits, view transform, sRGB
    Linear,   ///< float, linear RGB (Radiance HDR)
};

/// What a file of a given extension holds.
struct FrameFormat {
    std::string format;  ///< OIIO's format name: "openexr", "png", "jpeg", ...
    Encoding encoding = Encoding::Layers;
    int bits = 0;        ///< bits per channel: 8 or 16 (display), 32 (linear), 16/32 (layers)
    bool alpha = false;  ///< the file holds A (straight alpha for display encodings)
};

/// The format of `path` by its extension, for an image of width × height pixels.
/// Throws IoError "cannot write 'PATH': REASON" when no format fits: no extension,
/// one OpenImageIO has no writer for (naming the formats that work), a format
/// that cannot hold a color picture (zfile, null, term), or a size the format
/// cannot store (JPEG and WebP: 65,535 × 65,535 at most; GIF, ICO: refused).
FrameFormat frameFormat(const std::string& path, int width, int height);

/// The beauty of a frame: four planes of width × height floats, rows from the top:
/// linear R, G, B (the background averaged in over the misses) and A.
struct Beauty {
    int width = 0;
    int height = 0;
    std::array<const float*, 4> planes{};  ///< R, G, B, A
};

/// How writeBeauty encodes.
struct BeautySettings {
    std::array<float, 3> background{0, 0, 0};  ///< render.background, linear RGB
    View view = View::Standard;
    int width = 0;  ///< downscale to this width (height by aspect, rounded); 0 or ≥ the width: full size
    /// Header strings ("hamilton:scene_hash", ...). Formats that keep only a
    /// description (JPEG, TIFF) get them in ImageDescription as `key=value` words.
    std::vector<std::pair<std::string, std::string>> attributes;
};

/// Writes `beauty` to `path` (format by frameFormat; Layers means a linear R,G,B,A
/// half EXR, the preview form) through AtomicOutput, reads the file back before
/// renaming it (OIIO's PNG writer misses short writes). Downscaling filters the
/// linear, premultiplied values (OIIO's resize, Lanczos-3), before the straight
/// color is taken (dividing by the filtered alpha, as oiiotool --resize --unpremult).
/// Throws IoError.
void writeBeauty(const std::string& path, const Beauty& beauty, const BeautySettings& settings);

/// The filmic view: Narkowicz's fit of the ACES reference rendering transform
/// (K. Narkowicz, "ACES Filmic Tone Mapping Curve", 2016):
/// f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), applied per channel to
/// linear values (x ≥ 0; negative values give 0). f(0) = 0, f(0.18) = 0.267,
/// f(1) = 0.804, f → 1.033 as x → ∞ (clamped to 1 afterwards).
float filmicTone(float linear);

/// The sRGB-encoded display value in [0, 1] of one linear value (view, clamp, sRGB).
float displayValue(float linear, View view);

} // namespace hamilton::image
