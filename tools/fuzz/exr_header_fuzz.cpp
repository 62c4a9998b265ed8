// Fuzz target: the EXR check of `hamilton render --resume` (batch::isFrameComplete,
// batch/batch.h), which opens a frame's EXR, compares the hamilton:* attributes of
// its header and reads the pixels back.
//
// Input: the bytes of a file named frame.exr. The attributes it names (when OIIO
// can open it) are passed back to isFrameComplete, so that a mutated header still
// reaches the pixel read-back; a second call with another hash takes the early
// way out. Expected: true or false, never an exception, a sanitizer report or a
// leak. OIIO and OpenEXR are Debian's uninstrumented libraries: libFuzzer's
// coverage counts only hamilton's code here, so the search is mostly blind inside
// them (crashes, uncaught exceptions and memory use there are still caught).
//
// fuzz-links: hamilton_batch

#include "fuzz_input.h"

#include "batch/batch.h"

#include <OpenImageIO/imageio.h>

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
    std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return tag;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (const OIIO::ParamValue* f = spec.find_attribute("hamilton:frame", OIIO::TypeDesc::INT))
        tag.frame = f->get_int();
    tag.sceneHash = spec.get_string_attribute("hamilton:scene_hash", tag.sceneHash);
    tag.renderMode = spec.get_string_attribute("hamilton:render_mode", tag.renderMode);
    in->close();
    return tag;
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    // No thread pools: every read in this thread (a hand-off to a pool thread per
    // input costs more than the read on a busy machine).
    OIIO::attribute("threads", 1);
    OIIO::attribute("exr_threads", -1);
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
