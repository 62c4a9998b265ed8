/// \file film.cpp
/// The Film (film.h): one frame's files, chosen, stamped and written.

#include "render/film.h"

#include "image/encode.h"
#include "image/frame_file.h"
#include "render/exr_output.h"
#include "render/frame_checks.h"
#include "util/check.h"

#include <cstdio>
#include <filesystem>

namespace hamilton::render {

namespace {

/// The EXR attributes known only at the render's end, held in the header until then:
/// hamilton:render_seconds, a float.
const std::vector<std::pair<std::string, int>> kLateAttributes{{"render_seconds", image::kLateFloat}};

/// The beauty planes of `fb` (R, G, B, A) for image::writeBeauty.
image::Beauty beautyOf(const Framebuffer& fb)
{
    image::Beauty b;
    b.width = fb.width;
    b.height = fb.height;
    for (int c = 0; c < 4; ++c) b.planes[std::size_t(c)] = fb.planes[std::size_t(c)].data();
    return b;
}

/// How a frame's non-EXR pictures are encoded (output.view, render.background), at
/// `width` (0: the frame's), stamped with `attributes` as "hamilton:KEY".
image::BeautySettings beautySettings(const FrameParams& params, const FrameAttributes& attributes, int width)
{
    image::BeautySettings b;
    b.background = {float(params.render.background.x), float(params.render.background.y),
                    float(params.render.background.z)};
    b.view = params.output.view == ViewTransform::Filmic ? image::View::Filmic : image::View::Standard;
    b.width = width;
    for (const auto& [key, value] : attributes) b.attributes.emplace_back("hamilton:" + key, value);
    return b;
}

/// hamilton:render_seconds as text, to the millisecond (an EXR stores the number).
std::string renderSecondsText(double seconds)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.3f", seconds);
    return text;
}

} // namespace

FilmMemory::FilmMemory() : mExr(std::make_unique<ExrScratch>()) {}
FilmMemory::~FilmMemory() = default;

Film::Film(const FrameParams& params, int frame, std::string imagePath, std::string previewPath, FilmMemory* memory)
    : mParams(params), mFrame(frame), mImagePath(std::move(imagePath)), mPreviewPath(std::move(previewPath)),
      mMemory(memory ? *memory : mLocalMemory)
{
    // The image's format, asked of OpenImageIO once for the frame.
    const image::FrameFormat format = checkFrameOutput(mImagePath, params.render.width, params.render.height);
    mLayered = format.encoding == image::Encoding::Layers;
    if (!mPreviewPath.empty()) checkFrameOutput(mPreviewPath, params.render.width, params.render.height);
    mStreamed = isStreamedFrame(params, format, !mPreviewPath.empty());
}

Film::~Film() = default;

std::vector<std::string> Film::paths() const
{
    std::vector<std::string> p{mImagePath};
    if (!mPreviewPath.empty()) p.push_back(mPreviewPath);
    return p;
}

void Film::begin(FrameAttributes attributes)
{
    mAttributes = std::move(attributes);
    if (!mPreviewPath.empty())
        mAttributes.emplace_back("preview", std::filesystem::absolute(mPreviewPath).lexically_normal().string());
    mNextRow = 0;
    if (mStreamed)
        mStream = std::make_unique<ExrStream>(mImagePath, mParams.render.width, mParams.render.height,
                                              mParams.output, mAttributes, mFrame, kLateAttributes,
                                              &mMemory.exr());
}

void Film::writeBand(const Framebuffer& band, int y0)
{
    HAMILTON_CHECK(mStream != nullptr);
    HAMILTON_CHECK(y0 >= 0 && band.height > 0 && y0 + band.height <= mParams.render.height);
    HAMILTON_CHECK(band.width == mParams.render.width);
    HAMILTON_CHECK(y0 == mNextRow); // bands in order, none missing
    mStream->write(band, y0);
    mNextRow = y0 + band.height;
}

void Film::finish(const Framebuffer& fb, double renderSeconds)
{
    const std::pair<std::string, std::string> renderTime{"render_seconds", renderSecondsText(renderSeconds)};
    if (mStream) {
        HAMILTON_CHECK(mNextRow == mParams.render.height); // every row is in the file
        HAMILTON_CHECK(mPreviewPath.empty()); // a preview reads the whole frame: isStreamedFrame
        mStream->finish({renderTime}); // its rows are in the file: the header's time, the rename
        mStream.reset();
        return;
    }
    // Formats without layers keep the frame number and the render's time with the
    // other attributes (as text: JPEG and TIFF keep only a description).
    const auto writeBeauty = [&](const std::string& path, int width) {
        FrameAttributes stamped = mAttributes;
        stamped.emplace(stamped.begin(), "frame", std::to_string(mFrame));
        stamped.push_back(renderTime);
        image::writeBeauty(path, beautyOf(fb), beautySettings(mParams, stamped, width));
    };
    HAMILTON_CHECK(fb.width == mParams.render.width && fb.height == mParams.render.height);
    if (mLayered) {
        // writeExr's stream of one band, with the time as the streamed frame's float.
        ExrStream exr(mImagePath, fb.width, fb.height, mParams.output, mAttributes, mFrame, kLateAttributes,
                      &mMemory.exr(), fb.denoised);
        exr.write(fb, 0);
        exr.finish({renderTime});
    } else {
        writeBeauty(mImagePath, 0);
    }
    if (!mPreviewPath.empty()) writeBeauty(mPreviewPath, mParams.output.previewWidth);
}

} // namespace hamilton::render
