#include "image/sheet.h"

#include "image/encode.h"
#include "util/atomic_file.h"
#include "util/error.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

namespace hamilton::image {

SheetLayout sheetLayout(int count, int frameWidth, int frameHeight, int columns, int tileWidth)
{
    if (count < 1) throw ValueError("a contact sheet needs at least one frame");
    if (columns < 0) throw ValueError("--columns must be 1 or more, got " + std::to_string(columns));
    if (tileWidth < 16) throw ValueError("--width must be at least 16 pixels, got " + std::to_string(tileWidth));
    if (frameWidth < 1 || frameHeight < 1) throw ValueError("a contact sheet needs frames of at least 1x1 pixels");
    SheetLayout l;
    l.count = count;
    l.columns = columns > 0 ? std::min(columns, count) : int(std::ceil(std::sqrt(double(count)) - 1e-9));
    l.rows = (count + l.columns - 1) / l.columns;
    l.tileWidth = tileWidth;
    l.tileHeight = std::max(1, int(std::lround(double(tileWidth) * frameHeight / frameWidth)));
    l.width = kSheetGap + l.columns * (l.tileWidth + kSheetGap);
    l.height = kSheetGap + l.rows * (l.tileHeight + kSheetLabelHeight + kSheetGap);
    return l;
}

std::string labelFont()
{
    static const char* const kCandidates[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                              "/usr/share/fonts/dejavu/DejaVuSans.ttf"};
    std::error_code ec;
    for (const char* path : kCandidates)
        if (std::filesystem::is_regular_file(path, ec)) return path;
    throw IoError(std::string("no font for the frame labels: ") + kCandidates[0] +
                  " is missing (install the Debian package fonts-dejavu-core)");
}

FloatImage displayFrame(const std::string& path, int width, int height)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw IoError("cannot read '" + path + "': no such file");
    OIIO::ImageBuf in(path);
    if (!in.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        std::string reason = in.geterror();
        throw IoError("cannot read '" + path + "': " + (reason.empty() ? "not an image" : reason));
    }
    const OIIO::ImageSpec& spec = in.spec();
    const int rgb = spec.channelindex("R") >= 0 && spec.channelindex("G") >= 0 && spec.channelindex("B") >= 0;
    const int order[3] = {rgb ? spec.channelindex("R") : 0, rgb ? spec.channelindex("G") : 0,
                          rgb ? spec.channelindex("B") : 0};
    OIIO::ImageBuf colour = OIIO::ImageBufAlgo::channels(in, 3, order);
    OIIO::ImageBuf scaled;
    if (!OIIO::ImageBufAlgo::resize(scaled, colour, "lanczos3", 0.0f, OIIO::ROI(0, width, 0, height, 0, 1, 0, 3)))
        throw IoError("cannot read '" + path + "': resize failed: " + scaled.geterror());
    FloatImage out(width, height, {"R", "G", "B"});
    scaled.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, out.pixels.data());
    const bool linear = in.nativespec().format.is_floating_point();
    for (float& v : out.pixels) v = linear ? displayValue(v, View::Standard) : std::clamp(v, 0.0f, 1.0f);
    return out;
}

SheetLayout writeContactSheet(const std::map<int, std::string>& frames, const std::string& path, int columns,
                              int tileWidth)
{
    if (frames.empty()) throw ValueError("a contact sheet needs at least one frame");
    checkOutputPath(path);
    const std::string font = labelFont();
    // The first frame's size sets the tiles' aspect.
    std::unique_ptr<OIIO::ImageInput> first = OIIO::ImageInput::open(frames.begin()->second);
    if (!first) throw IoError("cannot read '" + frames.begin()->second + "': " + OIIO::geterror());
    const SheetLayout layout =
        sheetLayout(int(frames.size()), first->spec().width, first->spec().height, columns, tileWidth);
    first.reset();

    OIIO::ImageBuf sheet(OIIO::ImageSpec(layout.width, layout.height, 3, OIIO::TypeDesc::FLOAT));
    const float grey[3] = {kSheetGrey, kSheetGrey, kSheetGrey};
    OIIO::ImageBufAlgo::fill(sheet, grey);
    const float white[3] = {1, 1, 1};
    int k = 0;
    for (const auto& [frame, file] : frames) {
        const FloatImage tile = displayFrame(file, layout.tileWidth, layout.tileHeight);
        const int x0 = layout.tileX(k), y0 = layout.tileY(k);
        sheet.set_pixels(OIIO::ROI(x0, x0 + layout.tileWidth, y0, y0 + layout.tileHeight, 0, 1, 0, 3),
                         OIIO::TypeDesc::FLOAT, tile.pixels.data());
        const OIIO::ROI strip(x0, x0 + layout.tileWidth, layout.labelY(k), layout.labelY(k) + kSheetLabelHeight, 0,
                              1, 0, 3);
        if (!OIIO::ImageBufAlgo::render_text(sheet, x0 + 4, layout.labelY(k) + kSheetLabelHeight - 5,
                                             std::to_string(frame), kSheetFontSize, font, white,
                                             OIIO::ImageBufAlgo::TextAlignX::Left,
                                             OIIO::ImageBufAlgo::TextAlignY::Baseline, 0, strip))
            throw IoError("cannot label frame " + std::to_string(frame) + ": " + sheet.geterror());
        ++k;
    }

    AtomicOutput out(path);
    std::unique_ptr<OIIO::ImageOutput> writer = OIIO::ImageOutput::create(out.temporaryPath());
    if (!writer) out.fail(OIIO::geterror());
    OIIO::ImageSpec spec(layout.width, layout.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    spec.attribute("Software", "hamilton preview");
    std::vector<float> pixels(std::size_t(layout.width) * std::size_t(layout.height) * 3);
    sheet.get_pixels(OIIO::ROI(0, layout.width, 0, layout.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, pixels.data());
    if (!writer->open(out.temporaryPath(), spec)) out.fail(writer->geterror());
    if (!writer->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) out.fail(writer->geterror());
    if (!writer->close()) out.fail(writer->geterror());
    writer.reset();
    std::unique_ptr<OIIO::ImageInput> back = OIIO::ImageInput::open(out.temporaryPath());
    if (!back || back->spec().width != layout.width ||
        !back->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data()))
        out.fail("the written sheet does not read back");
    back->close();
    out.commit();
    return layout;
}

} // namespace hamilton::image
