#pragma once
/// \file sheet.h
/// A contact sheet of a sequence (`hamilton preview --sheet`): every frame scaled
/// to one tile, tiles in rows of `columns`, each with its frame number printed in a
/// strip below it.
///
/// Layout, all in pixels: a gap of kSheetGap around and between cells; a cell is
/// the tile (tileWidth × tileHeight, tileHeight = round(tileWidth · h / w) of the
/// first frame) above a label strip of kSheetLabelHeight. Cell k (in frame order)
/// sits in column k mod columns, row k div columns. The sheet is dark grey (display
/// value kSheetGrey), labels white, in DejaVu Sans at kSheetFontSize.

#include "image/image_io.h"

#include <map>
#include <string>

namespace hamilton {
class Interrupter;
}

namespace hamilton::image {

constexpr int kSheetGap = 8;
constexpr int kSheetLabelHeight = 22;
constexpr int kSheetFontSize = 16;
constexpr float kSheetGrey = 0.15f;

/// Where the cells of a sheet lie.
struct SheetLayout {
    int count = 0, columns = 0, rows = 0;
    int tileWidth = 0, tileHeight = 0;
    int width = 0, height = 0;  ///< the whole sheet
    int tileX(int k) const { return kSheetGap + (k % columns) * (tileWidth + kSheetGap); }
    int tileY(int k) const { return kSheetGap + (k / columns) * (tileHeight + kSheetLabelHeight + kSheetGap); }
    /// Top of cell k's label strip (it spans the tile's width).
    int labelY(int k) const { return tileY(k) + tileHeight; }
};

/// The layout of `count` frames of frameWidth × frameHeight at `columns` per row
/// (0: ⌈√count⌉) and tiles `tileWidth` wide. Throws ValueError for count < 1,
/// a negative column count or a tile width < 16.
SheetLayout sheetLayout(int count, int frameWidth, int frameHeight, int columns, int tileWidth);

/// Throws ResourceError, before any pixel is read, when making a width × height
/// display picture from a sourceWidth × sourceHeight frame (`what`: the picture's
/// name and kind, e.g. "a 65536x36864 movie picture") would need more than half the
/// physical memory: the source frame read as float RGBA, the picture as float RGB
/// and its 8-bit encoding. `hint` says how to ask for less.
void checkPictureMemory(const std::string& what, int width, int height, int sourceWidth, int sourceHeight,
                        const std::string& hint);

/// One frame file as a display picture (channels R, G, B, values in [0, 1]) of
/// width × height: float files (EXR, HDR) are scaled in linear light (Lanczos-3)
/// and then clamped and sRGB-encoded, their R,G,B being the composite over
/// render.background; 8/16-bit files (PNG, ...) are already display-encoded and
/// are composited over black (OIIO reads their alpha as premultiplied) and scaled.
/// Throws IoError "cannot read 'PATH': REASON".
FloatImage displayFrame(const std::string& path, int width, int height);

/// The font file the labels use: DejaVu Sans from the Debian package
/// fonts-dejavu-core. Throws IoError naming the package when it is not installed.
std::string labelFont();

/// Writes the contact sheet of `frames` (frame number → file) to `path` (8-bit,
/// format by extension) through AtomicOutput, read back before the rename.
/// Throws IoError, ValueError (as sheetLayout). `interrupter` (may be null:
/// never) is asked before each frame: a stop throws Interrupted, nothing written.
SheetLayout writeContactSheet(const std::map<int, std::string>& frames, const std::string& path, int columns,
                              int tileWidth, const Interrupter* interrupter = nullptr);

} // namespace hamilton::image
