// The denoiser (render/denoise.h): on synthetic frames with a known truth its error
// falls by a stated factor, it does not cross edges between normals or depths, it
// leaves colour edges and noise-free visibility alone; on rendered frames the raw
// layer is the denoiser-off render, pixels are the same for 1 and 7 threads, and the
// EXR holds the raw layer only when denoised.

#include "util/error.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/denoise.h"
#include "render/exr_output.h"
#include "render/renderer.h"
#include "render/sampling.h"
#include "render_threads.h"
#include "sphere_volume.h"

#include <OpenImageIO/imageio.h>
#include <openvdb/tools/Composite.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace hamilton::render {
namespace {

constexpr int kW = 96, kH = 64;
constexpr float kPixelSize = 0.01f; ///< world size of a pixel at distance 1

/// A frame of a plane facing the camera at depth 1 (normal −z) with every pixel hit,
/// and its visibility planes: the ambient term open at `open` (RGB) with visibility
/// v(x, y) on every channel, the light term closed (open 0: takes no part).
struct SyntheticFrame {
    Framebuffer fb{kW, kH};
    VisibilityPlanes planes;

    SyntheticFrame(const std::function<float(int, int)>& v, const std::function<Vec3f(int, int)>& open,
                   const std::function<float(int, int)>& variance)
    {
        planes.reshape(kW, kH);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const std::size_t i = fb.index(x, y);
                fb.plane(Channel::A)[i] = 1;
                fb.plane(Channel::Z)[i] = 1;
                fb.plane(Channel::NZ)[i] = -1;
                fb.plane(Channel::PX)[i] = float(x) * kPixelSize;
                fb.plane(Channel::PY)[i] = float(y) * kPixelSize;
                fb.plane(Channel::PZ)[i] = 1;
                const Vec3f o = open(x, y);
                const float vis = v(x, y);
                fb.plane(Channel::R)[i] = o.x * vis;
                fb.plane(Channel::G)[i] = o.y * vis;
                fb.plane(Channel::B)[i] = o.z * vis;
                for (int c = 0; c < 3; ++c) {
                    planes.open[0][c][i] = o[c];
                    planes.open[1][c][i] = 0;
                }
                planes.visibility[0][i] = vis;
                planes.visibility[1][i] = 1;
                planes.variance[0][i] = variance(x, y);
                planes.variance[1][i] = 0;
            }
    }
};

/// A uniform number in [−1, 1) per pixel (fixed: the test's noise).
float noise(int x, int y) { return float(random01(7, std::uint64_t(y * kW + x), 0, 0)) * 2.0f - 1.0f; }

double rmsAgainst(const Framebuffer& fb, const std::function<float(int, int)>& truth, Channel c = Channel::R)
{
    double sum = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double d = double(fb.at(c, x, y)) - double(truth(x, y));
            sum += d * d;
        }
    return std::sqrt(sum / double(kW * kH));
}

TEST(Denoise, NoiseOnASmoothVisibilityFallsByAFactorOfFour)
{
    // Truth: a slow gradient of visibility 0.3 … 0.7 under an open value of 1. The
    // estimate carries uniform noise of ±0.2 (variance 0.2²/3), which the planes
    // report. A filter of radius 15 averaging ~100 effective taps would cut it 10×; the
    // luminance stopping (4σ) keeps some taps out, so 4× is the bound asserted.
    const auto truth = [](int x, int y) { return 0.3f + 0.4f * float(x + y) / float(kW + kH); };
    const float amplitude = 0.2f;
    SyntheticFrame f([&](int x, int y) { return truth(x, y) + amplitude * noise(x, y); },
                     [](int, int) { return Vec3f(1, 1, 1); },
                     [&](int, int) { return amplitude * amplitude / 3.0f; });
    const double before = rmsAgainst(f.fb, truth);
    denoiseFrame(f.fb, f.planes, kPixelSize, 1.0f);
    const double after = rmsAgainst(f.fb, truth);
    EXPECT_NEAR(before, amplitude / std::sqrt(3.0), 0.01); // the noise is what it says
    EXPECT_LT(after, before / 4) << "before " << before << ", after " << after;
    // The raw planes keep the input.
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            ASSERT_EQ(f.fb.at(Channel::RawR, x, y), truth(x, y) + amplitude * noise(x, y));
    EXPECT_TRUE(f.fb.denoised);
}

TEST(Denoise, EdgesBetweenNormalsAndBetweenDepthsAreNotCrossed)
{
    // Two noise-free halves, visibility 0.2 and 0.9, reported as noisy (variance 0.05):
    // only the guides can keep them apart. (a) The right half's normal turns 60°;
    // (b) the right half lies 20 pixel footprints further away along the view.
    for (const char* edge : {"normal", "depth"}) {
        SCOPED_TRACE(edge);
        const auto truth = [](int x, int) { return x < kW / 2 ? 0.2f : 0.9f; };
        SyntheticFrame f(truth, [](int, int) { return Vec3f(1, 1, 1); }, [](int, int) { return 0.05f; });
        for (int y = 0; y < kH; ++y)
            for (int x = kW / 2; x < kW; ++x) {
                if (std::string(edge) == "normal") {
                    f.fb.at(Channel::NX, x, y) = -std::sin(float(M_PI) / 3);
                    f.fb.at(Channel::NZ, x, y) = -std::cos(float(M_PI) / 3);
                } else {
                    f.fb.at(Channel::PZ, x, y) = 1.0f + 20 * kPixelSize;
                }
            }
        denoiseFrame(f.fb, f.planes, kPixelSize, 1.0f);
        // exp(−20) for the depth step, 0.5^64 for the normal: nothing measurable crosses.
        EXPECT_LT(rmsAgainst(f.fb, truth), 1e-6);
    }
    // Without either guide the same halves blend: the test can fail.
    const auto truth = [](int x, int) { return x < kW / 2 ? 0.2f : 0.9f; };
    SyntheticFrame f(truth, [](int, int) { return Vec3f(1, 1, 1); }, [](int, int) { return 0.05f; });
    denoiseFrame(f.fb, f.planes, kPixelSize, 1.0f);
    EXPECT_GT(rmsAgainst(f.fb, truth), 0.01);
}

TEST(Denoise, ColourEdgesAndNoiseFreeVisibilityStayBitForBit)
{
    // An albedo edge (open colour orange | blue) under a visibility with a sharp,
    // real penumbra edge, noise-free and reported so (variance 0): the frame is unchanged.
    const auto truth = [](int, int y) { return y < kH / 2 ? 0.25f : 0.75f; };
    SyntheticFrame f(truth, [](int x, int) { return x < kW / 3 ? Vec3f(0.9f, 0.5f, 0.2f) : Vec3f(0.2f, 0.4f, 0.9f); },
                     [](int, int) { return 0.0f; });
    const Framebuffer before = f.fb;
    denoiseFrame(f.fb, f.planes, kPixelSize, 1.0f);
    for (int c = int(Channel::R); c <= int(Channel::B); ++c)
        for (std::size_t i = 0; i < before.pixelCount(); ++i) ASSERT_EQ(f.fb.planes[c][i], before.planes[c][i]);
}

TEST(Denoise, ExposureScalesTheCorrectionAsTheBeauty)
{
    // The beauty carries 2^exposure, the open values do not: with exposure 2 (×4) the
    // denoised beauty is 4 × the exposure-0 one.
    const auto v = [](int x, int y) { return 0.5f + 0.3f * noise(x, y); };
    SyntheticFrame plain(v, [](int, int) { return Vec3f(1, 1, 1); }, [](int, int) { return 0.03f; });
    SyntheticFrame bright(v, [](int, int) { return Vec3f(1, 1, 1); }, [](int, int) { return 0.03f; });
    for (int c = 0; c < 3; ++c)
        for (float& value : bright.fb.planes[c]) value *= 4;
    denoiseFrame(plain.fb, plain.planes, kPixelSize, 1.0f);
    denoiseFrame(bright.fb, bright.planes, kPixelSize, 4.0f);
    for (std::size_t i = 0; i < plain.fb.pixelCount(); ++i)
        ASSERT_NEAR(bright.fb.plane(Channel::R)[i], 4 * plain.fb.plane(Channel::R)[i], 1e-5f);
}

TEST(Denoise, MismatchedPlanesAreRefused)
{
    SyntheticFrame f([](int, int) { return 1.0f; }, [](int, int) { return Vec3f(1, 1, 1); }, [](int, int) { return 0.0f; });
    f.planes.reshape(kW, kH - 1);
    EXPECT_THROW(denoiseFrame(f.fb, f.planes, kPixelSize, 1.0f), ValueError);
}

/// A sphere under a soft light and a sky, few rays: a noisy frame to denoise.
FrameParams noisyScene()
{
    FrameParams p;
    p.camera.position = {0.3, 0.2, -3.0};
    p.camera.lookAt = {0, 0, 0};
    p.render.width = 72;
    p.render.height = 54;
    p.render.samples = 2;
    p.render.shadowSamples = 2;
    p.render.ambientOcclusion = 2;
    p.render.aoDistance = 1.0;
    p.lights[0].radius = 0.6;
    p.sky.intensity = 0.4;
    p.volume.voxelSize = 0.02;
    return p;
}

fractal::Volume twoSpheres()
{
    // A small sphere in front of a large one: the small one shades it and hides sky.
    fractal::Volume v = testing::sphereVolume(1.0, {0, 0, 0.5}, 0.02);
    const fractal::Volume small = testing::sphereVolume(0.4, {0.5, 0.6, -0.9}, 0.02);
    openvdb::tools::csgUnion(*v.surface, *small.surface->deepCopy());
    return v;
}

TEST(Denoise, TheRawLayerIsTheDenoiserOffRenderAndTheOtherLayersTooBitForBit)
{
    const fractal::Volume vol = twoSpheres();
    FrameParams p = noisyScene();
    const Framebuffer off = renderFrame(p, &vol);
    p.render.denoise = true;
    const Framebuffer on = renderFrame(p, &vol);
    ASSERT_TRUE(on.denoised);
    ASSERT_FALSE(off.denoised);
    int changed = 0;
    for (std::size_t i = 0; i < on.pixelCount(); ++i) {
        for (int c = 0; c < 3; ++c) {
            ASSERT_EQ(on.planes[int(Channel::RawR) + c][i], off.planes[c][i]);
            changed += on.planes[c][i] != off.planes[c][i];
        }
        for (int c = int(Channel::A); c < kFrameChannelCount; ++c) ASSERT_EQ(on.planes[c][i], off.planes[c][i]);
    }
    EXPECT_GT(changed, 100); // it did something
}

TEST(Denoise, SameImageForOneAndSevenThreadsAdaptiveOrNot)
{
    const fractal::Volume vol = twoSpheres();
    for (const double threshold : {0.0, 0.05}) {
        SCOPED_TRACE(threshold);
        FrameParams p = noisyScene();
        p.render.denoise = true;
        p.render.adaptiveThreshold = threshold;
        p.render.maxSamples = 8;
        EXPECT_TRUE(testing::renderOnThreads(p, &vol, 1).isIdentical(testing::renderOnThreads(p, &vol, 7)));
    }
}

TEST(Denoise, TheEXRHoldsTheRawLayerOnlyWhenDenoised)
{
    const fractal::Volume vol = twoSpheres();
    FrameParams p = noisyScene();
    const std::string dir = std::string(HAMILTON_BINARY_DIR) + "/tests/render_out";
    std::filesystem::create_directories(dir);
    for (const bool denoise : {false, true}) {
        SCOPED_TRACE(denoise);
        p.render.denoise = denoise;
        const Framebuffer fb = renderFrame(p, &vol);
        const std::string path = dir + "/denoise_layers.exr";
        writeExr(path, fb, OutputSettings{}, {}, 1);
        auto in = OIIO::ImageInput::open(path);
        ASSERT_TRUE(in) << OIIO::geterror();
        const OIIO::ImageSpec& spec = in->spec();
        EXPECT_EQ(spec.nchannels, denoise ? kChannelCount : kFrameChannelCount);
        const int raw = spec.channelindex("raw.R");
        EXPECT_EQ(raw >= 0, denoise);
        if (!denoise) continue;
        EXPECT_EQ(spec.channelformat(raw), OIIO::TypeDesc::HALF);
        std::vector<float> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
        ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
        for (std::size_t i = 0; i < fb.pixelCount(); ++i)
            ASSERT_NEAR(pixels[i * spec.nchannels + std::size_t(raw)], fb.plane(Channel::RawR)[i],
                        fb.plane(Channel::RawR)[i] / 1024 + 1e-6); // half precision
        // Asking for the layers without raw leaves it out of a denoised frame.
        OutputSettings noRaw;
        noRaw.layers = kAllExrLayers & ~(1u << int(ExrLayer::Raw));
        writeExr(path, fb, noRaw, {}, 1);
        auto again = OIIO::ImageInput::open(path);
        ASSERT_TRUE(again);
        EXPECT_EQ(again->spec().channelindex("raw.R"), -1);
    }
}

} // namespace
} // namespace hamilton::render
