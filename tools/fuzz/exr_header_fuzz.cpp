// Fuzz target: the EXR check of `hamilton render --resume` (batch::isFrameComplete,
// batch/batch.h), which opens a frame's EXR, compares the hamilton:* attributes of
// its header and reads the pixels back.
//
// Input: the bytes of a file named frame.exr. The attributes it names (read by the
// same OpenEXR header reader, image::readFrameStamp without pixels) are passed back
// to isFrameComplete, so that a mutated header still reaches the pixel read-back; a
// second call with another hash takes the early way out. Expected: true or false,
// never an exception, a sanitizer report or a leak. OpenEXR is Debian's
// uninstrumented library: libFuzzer's coverage counts only hamilton's code here, so
// the search is mostly blind inside it (crashes, uncaught exceptions and memory use
// there are still caught).
//
// fuzz-links: hamilton_batch

#include "fuzz_input.h"

#include "batch/batch.h"
#include "image/frame_file.h"
#include "util/parallel.h"

#include <memory>

using namespace hamilton;

namespace {

struct FrameTag {
    std::string sceneHash = "0000000000000000";
    int frame = 1;
    std::string renderMode = "volume";
};

/// The hamilton:* attributes of the file's header, or the defaults.
FrameTag readTag(const std::string& path)
{
    FrameTag tag;
    const image::FrameStamp stamp = image::readFrameStamp(path, false);
    if (stamp.frame) tag.frame = *stamp.frame;
    if (!stamp.sceneHash.empty()) tag.sceneHash = stamp.sceneHash;
    if (!stamp.renderMode.empty()) tag.renderMode = stamp.renderMode;
    return tag;
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    // One thread: every read in this thread (OpenEXR's pool is sized to TBB's limit;
    // a hand-off to a pool thread per input costs more than the read).
    static const ThreadLimit one(1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static fuzz::TemporaryFile file(".exr");
    const std::string& path = file.write(data, size);
    const FrameTag tag = readTag(path);
    (void)batch::isFrameComplete(path, tag.sceneHash, tag.frame, tag.renderMode);
    (void)batch::isFrameComplete(path, tag.sceneHash + "x", tag.frame, tag.renderMode);
    return 0;
}
