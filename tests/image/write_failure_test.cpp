// A picture whose write(2) fails comes back as our error, in the system's words,
// with nothing left (issue 28): libjpeg on a full disk printed "Output file write
// error --- out of disk space?" and exited the process with status 1. The failed
// write here is real and needs no root: RLIMIT_FSIZE makes write(2) past the limit
// fail with EFBIG ("File too large") once SIGXFSZ is ignored.
#include "image/encode.h"
#include "image/image_io.h"
#include "util/error.h"

#include "../util/scratch_files.h"

#include <gtest/gtest.h>

#include <csignal>
#include <functional>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/resource.h>

using namespace hamilton;
using namespace hamilton::image;

namespace {

namespace fs = std::filesystem;
using hamilton::testing::emptyScratch;

/// Files larger than `bytes` cannot be written while it lives (SIGXFSZ ignored).
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes)
    {
        mSignal = std::signal(SIGXFSZ, SIG_IGN);
        ::getrlimit(RLIMIT_FSIZE, &mPrevious);
        rlimit limit = mPrevious;
        limit.rlim_cur = bytes;
        mSet = ::setrlimit(RLIMIT_FSIZE, &limit) == 0;
    }
    ~FileSizeLimit()
    {
        ::setrlimit(RLIMIT_FSIZE, &mPrevious);
        std::signal(SIGXFSZ, mSignal);
    }
    bool isSet() const { return mSet; }

private:
    rlimit mPrevious{};
    void (*mSignal)(int) = SIG_DFL;
    bool mSet = false;
};

/// Noise, so that no format compresses it below the limit.
std::vector<float> noise(std::size_t count)
{
    std::vector<float> v(count);
    unsigned state = 12345;
    for (float& x : v) {
        state = state * 1664525u + 1013904223u;
        x = float(state >> 8) / float(1u << 24);
    }
    return v;
}

std::string messageOf(const std::function<void()>& write)
{
    try {
        write();
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

std::size_t entries(const fs::path& dir)
{
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(WriteFailure, EveryDisplayFormatReportsTheSystemsWordsAndLeavesNothing)
{
    const fs::path dir = emptyScratch("write_failure_beauty");
    constexpr int w = 256, h = 256;
    const std::vector<float> r = noise(w * h), g = noise(w * h + 7), b = noise(w * h + 13);
    const std::vector<float> a(std::size_t(w) * h, 1.0f);
    Beauty beauty;
    beauty.width = w;
    beauty.height = h;
    beauty.planes = {r.data(), g.data() + 7, b.data() + 13, a.data()};
    const FileSizeLimit limit(16 * 1024);
    ASSERT_TRUE(limit.isSet());
    for (const char* ext : {".jpg", ".png", ".tif", ".tga", ".bmp", ".ppm", ".hdr", ".webp", ".exr"}) {
        const std::string path = (dir / (std::string("f") + ext)).string();
        EXPECT_EQ(messageOf([&] { writeBeauty(path, beauty, {}); }), "cannot write '" + path + "': File too large")
            << ext;
        EXPECT_EQ(entries(dir), 0u) << ext << ": something was left";
    }
}

TEST(WriteFailure, DiffImagesReportTheSystemsWordsAndLeaveNothing)
{
    const fs::path dir = emptyScratch("write_failure_image");
    FloatImage image(256, 256, {"R", "G", "B"});
    image.pixels = noise(image.pixels.size());
    const FileSizeLimit limit(16 * 1024);
    ASSERT_TRUE(limit.isSet());
    for (const char* ext : {".jpg", ".png", ".exr"}) {
        const std::string path = (dir / (std::string("d") + ext)).string();
        EXPECT_EQ(messageOf([&] { writeImage(image, path); }), "cannot write '" + path + "': File too large") << ext;
        EXPECT_EQ(entries(dir), 0u) << ext << ": something was left";
    }
}

} // namespace
