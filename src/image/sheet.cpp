#include "image/sheet.h"

#include "image/encode.h"
#include "image/oiio_door.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/format.h"
#include "util/input_file.h"
#include "util/interrupt.h"
#include "util/memory.h"
#include "util/printable.h"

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
    requireRegularFile(path);  // before anything opens it: a FIFO would block
    const oiio::Door& door = oiio::door();
    FloatImage in;
    oiio::Header header;
    if (const std::string failure = oiio::readPixelsWithin(path, in, header); !failure.empty())
        throw IoError("cannot read " + quotedName(path) + ": " + failure);
    const int r = in.channelIndex("R"), g = in.channelIndex("G"), b = in.channelIndex("B");
    const bool rgb = r >= 0 && g >= 0 && b >= 0;
    const int order[3] = {rgb ? r : 0, rgb ? g : 0, rgb ? b : 0};
    FloatImage color;
    color.width = in.width;
    color.height = in.height;
    color.channels = {"R", "G", "B"};
    color.pixels.resize(in.pixelCount() * 3);
    for (std::size_t i = 0, n = in.pixelCount(); i < n; ++i)
        for (int c = 0; c < 3; ++c)
            color.pixels[3 * i + std::size_t(c)] = in.pixels[i * std::size_t(in.channelCount()) + std::size_t(order[c])];
    FloatImage out;
    if (const std::string failure = door.resize(color, width, height, "lanczos3", out); !failure.empty())
        throw IoError("cannot read " + quotedName(path) + ": " + failure);
    for (float& v : out.pixels) v = header.floating ? displayValue(v, View::Standard) : std::clamp(v, 0.0f, 1.0f);
    return out;
}

void checkPictureMemory(const std::string& what, int width, int height, int sourceWidth, int sourceHeight,
                        const std::string& hint)
{
    const double picture = double(width) * double(height) * (3 * sizeof(float) + 3);
    const double source = double(sourceWidth) * double(sourceHeight) * 4 * sizeof(float);
    const double bytes = picture + source;
    const double limit = double(defaultMemoryLimitBytes());
    if (bytes <= limit) return;
    throw ResourceError(what + " needs about " + formatBytes(bytes) + " (the " + std::to_string(sourceWidth) + "x" +
                        std::to_string(sourceHeight) + " frame read as float, the picture as float and as 8 bits), "
                        "above the limit of " + formatBytes(limit) + " (half the physical memory); " + hint);
}

SheetLayout writeContactSheet(const std::map<int, std::string>& frames, const std::string& path, int columns,
                              int tileWidth, const Interrupter* interrupter)
{
    if (frames.empty()) throw ValueError("a contact sheet needs at least one frame");
    checkOutputTarget(path, OutputKind::Image);
    const std::string font = labelFont();
    // The first frame's size sets the tiles' aspect.
    const oiio::Door& door = oiio::door();
    oiio::Header first;
    requireRegularFile(frames.begin()->second);
    if (const std::string failure = door.readHeader(frames.begin()->second, first); !failure.empty())
        throw IoError("cannot read " + quotedName(frames.begin()->second) + ": " + failure);
    const SheetLayout layout = sheetLayout(int(frames.size()), first.width, first.height, columns, tileWidth);
    checkPictureMemory("a " + std::to_string(layout.width) + "x" + std::to_string(layout.height) + " contact sheet",
                       layout.width, layout.height, first.width, first.height,
                       "ask for smaller tiles (--width) or fewer --columns");

    FloatImage sheet(layout.width, layout.height, {"R", "G", "B"}, kSheetGrey);
    const float white[3] = {1, 1, 1};
    // Copies a w × h block between the sheet at (x0, y0) and `block` (either way).
    const auto copyBlock = [&](FloatImage& block, int x0, int y0, bool intoSheet) {
        for (int y = 0; y < block.height; ++y)
            for (int x = 0; x < block.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    float& s = sheet.at(x0 + x, y0 + y, c);
                    float& t = block.at(x, y, c);
                    if (intoSheet) s = t;
                    else t = s;
                }
    };
    int k = 0;
    for (const auto& [frame, file] : frames) {
        checkInterrupt(interrupter);
        FloatImage tile = displayFrame(file, layout.tileWidth, layout.tileHeight);
        const int x0 = layout.tileX(k), y0 = layout.tileY(k);
        copyBlock(tile, x0, y0, true);
        // The label is drawn into its strip alone (the module copies what it draws on).
        FloatImage strip(layout.tileWidth, kSheetLabelHeight, {"R", "G", "B"});
        copyBlock(strip, x0, layout.labelY(k), false);
        if (const std::string failure = door.drawText(strip, 4, kSheetLabelHeight - 5, std::to_string(frame),
                                                      kSheetFontSize, font, white);
            !failure.empty())
            throw IoError("cannot label frame " + std::to_string(frame) + ": " + failure);
        copyBlock(strip, x0, layout.labelY(k), true);
        ++k;
    }

    AtomicOutput out(path, OutputKind::Image);
    oiio::WriteSpec spec;
    spec.width = layout.width;
    spec.height = layout.height;
    spec.channels = {"R", "G", "B"};
    spec.type = oiio::PixelType::UInt8;
    spec.strings = {{"oiio:ColorSpace", "sRGB"}, {"Software", "hamilton preview"}};
    oiio::writeChecked(out, spec, sheet.pixels.data());
    return layout;
}

} // namespace hamilton::image
