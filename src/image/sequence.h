#pragma once
/// \file sequence.h
/// The inputs of `hamilton diff`: one image, a frame pattern ("seq/img.####.exr",
/// "seq/img.%04d.exr") or a directory, and the frames a sequence holds. Two
/// sequences are compared frame by frame, matched by frame number: the number a
/// pattern reads, or in a directory the last run of digits in a file's name
/// ("beauty_0012.exr" is frame 12).

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hamilton::image {

/// What an input names.
enum class InputKind { File, Pattern, Directory };

/// Pattern when `input` holds a frame placeholder, Directory when it names one,
/// else File (which may not exist: reading it says so).
InputKind kindOf(const std::string& input);

/// True when the extension of `path` (any case) is an image format OIIO reads:
/// .exr, .png, .tif, .jpg, .hdr, ... (what a directory listing compares).
bool isImageFile(const std::string& path);

/// The files in a pattern's directory that match it, by frame number.
std::map<int, std::string> listPattern(const std::string& pattern);

/// The image files of directory `dir` (hidden files and files of other types
/// ignored) by the last run of digits in their name without extension; files with
/// no digits, or more than 9, are skipped. Throws IncomparableError "DIR holds two
/// files for frame N: A and B" when two files have the same number.
std::map<int, std::string> listDirectory(const std::string& dir);

/// listPattern or listDirectory by `kind` (not File). Throws IncomparableError
/// "no files match PATTERN" or "no numbered image files in DIR" when there are none.
std::map<int, std::string> listFrames(const std::string& input, InputKind kind);

/// One frame of two sequences.
struct FramePair {
    std::optional<int> frame;  ///< absent for two single images
    std::string a, b;          ///< the files; "" on the side that lacks the frame
    std::string missing;       ///< why it cannot be compared: "seq/img.0003.exr does not
                               ///< exist", "no file for frame 3 in DIR"; "" when both exist
};

/// Every frame of either sequence, ascending, each with its files in `a` and `b`
/// (patterns or directories, of kinds `kindA` and `kindB`). Throws as listFrames.
std::vector<FramePair> pairFrames(const std::string& a, InputKind kindA, const std::string& b, InputKind kindB);

/// What `hamilton diff A B` compares: one pair of two images (frame absent), or
/// every frame of two sequences (pairFrames). Throws IncomparableError when one is
/// an image and the other a sequence.
std::vector<FramePair> comparisonPairs(const std::string& a, const std::string& b);

} // namespace hamilton::image
