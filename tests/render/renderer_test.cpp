// The renderer's contracts: EXR layout read back through OIIO, thread-count
// determinism, camera validation, progress, and ambient occlusion's expectation.

#include "util/error.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/accelerator.h"
#include "render/frame_checks.h"
#include "render/exr_output.h"
#include "render/renderer.h"
#include "render/shading.h"
#include "render_threads.h"
#include "sphere_volume.h"

#include <OpenImageIO/imageio.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/MeshToVolume.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

namespace hamilton::render {
namespace {

constexpr double kVoxel = 0.02;

fractal::Volume sphereVolume(double radius, openvdb::Vec3f centre)
{
    return testing::sphereVolume(radius, centre, kVoxel);
}

FrameParams smallScene(int width, int height)
{
    FrameParams p;
    p.frame = 7;
    p.camera.position = {0.3, 0.2, -3.0};
    p.camera.lookAt = {0, 0, 0};
    p.camera.fov = 40.0;
    p.render.width = width;
    p.render.height = height;
    p.volume.voxelSize = kVoxel;
    return p;
}

std::string outputDir()
{
    const std::string dir = std::string(HAMILTON_BINARY_DIR) + "/tests/render_out";
    std::filesystem::create_directories(dir);
    return dir;
}

TEST(Exr, ChannelsTypesCompressionAndAttributes)
{
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    const FrameParams p = smallScene(40, 30);
    const Framebuffer fb = renderFrame(p, &vol);
    const std::string path = outputDir() + "/layout.exr";
    writeExr(path, fb, {{"scene", "sphere.toml"}, {"fractal.c", "(0, 0, 0, 0)"}}, 7);

    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 40);
    EXPECT_EQ(spec.height, 30);
    ASSERT_EQ(spec.nchannels, kFrameChannelCount); // no raw layer: not denoised
    std::map<std::string, OIIO::TypeDesc> types;
    for (int c = 0; c < spec.nchannels; ++c) types[spec.channelnames[c]] = spec.channelformat(c);
    for (const char* name : {"R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B"})
        EXPECT_EQ(types.at(name), OIIO::TypeDesc::HALF) << name;
    for (const char* name : {"Z", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "iterations.Y"})
        EXPECT_EQ(types.at(name), OIIO::TypeDesc::FLOAT) << name;
    EXPECT_EQ(spec.get_string_attribute("compression"), "rle"); // output.compression's default (issue 17)
    EXPECT_EQ(spec.get_int_attribute("hamilton:frame", -1), 7);
    EXPECT_EQ(spec.get_string_attribute("hamilton:scene"), "sphere.toml");
    EXPECT_EQ(spec.get_string_attribute("hamilton:fractal.c"), "(0, 0, 0, 0)");

    // Values survive: floats exactly, halves to half precision (2⁻¹¹ relative).
    std::vector<float> pixels(std::size_t(spec.width) * spec.height * spec.nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
    std::map<std::string, int> index;
    for (int c = 0; c < spec.nchannels; ++c) index[spec.channelnames[c]] = c;
    int compared = 0;
    for (std::size_t i = 0; i < fb.pixelCount(); ++i) {
        const float* px = &pixels[i * spec.nchannels];
        EXPECT_EQ(px[index["Z"]], fb.plane(Channel::Z)[i]);
        EXPECT_EQ(px[index["N.Y"]], fb.plane(Channel::NY)[i]);
        EXPECT_NEAR(px[index["R"]], fb.plane(Channel::R)[i], fb.plane(Channel::R)[i] / 1024 + 1e-6);
        EXPECT_EQ(px[index["A"]], fb.plane(Channel::A)[i]); // 0 and 1 are exact halves
        compared += fb.plane(Channel::A)[i] > 0;
    }
    EXPECT_GT(compared, 100);
}

/// A scene whose samples draw on every per-pixel sequence: several camera samples,
/// a lens, a soft light and ambient occlusion, at a size that is no multiple of a tile.
FrameParams seededScene()
{
    FrameParams p = smallScene(70, 53);
    p.render.samples = 3;
    p.render.shadows = true;
    p.render.shadowSamples = 2;
    p.render.ambientOcclusion = 2;
    p.lights[0].radius = 0.4;
    p.camera.aperture = 0.05;
    return p;
}

TEST(Renderer, BandsHoldTheWholeFramesPixelsBitForBit)
{
    // renderFrameBands renders the frame's own tiles, and a pixel's samples are
    // seeded by its place in the frame, not in the band.
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    const FrameParams p = seededScene();
    const Framebuffer whole = renderFrame(p, &vol);
    for (int bandRows : {1, 16, 40, 64, 500}) {
        SCOPED_TRACE(bandRows);
        const int expected = std::min(p.render.height, (bandRows + 15) / 16 * 16); // whole tile rows
        Framebuffer assembled(p.render.width, p.render.height);
        Framebuffer band;
        int nextRow = 0;
        renderFrameBands(band, bandRows, p, &vol, {}, [&](const Framebuffer& b, int y0) {
            EXPECT_EQ(y0, nextRow);
            EXPECT_EQ(b.width, p.render.width);
            EXPECT_EQ(b.height, std::min(expected, p.render.height - y0));
            for (int c = 0; c < kFrameChannelCount; ++c)
                for (int y = 0; y < b.height; ++y)
                    for (int x = 0; x < b.width; ++x)
                        assembled.planes[c][assembled.index(x, y0 + y)] = b.planes[c][b.index(x, y)];
            nextRow = y0 + b.height;
        });
        EXPECT_EQ(nextRow, p.render.height);
        EXPECT_TRUE(assembled.isIdentical(whole));
    }
    FrameParams adaptive = p;
    adaptive.render.adaptiveThreshold = 0.05;
    Framebuffer band;
    EXPECT_THROW(renderFrameBands(band, 16, adaptive, &vol, {}, [](const Framebuffer&, int) {}), ValueError);
}

TEST(Exr, AStreamedFrameIsTheWholeFramesFile)
{
    // The same pixels and attributes as writeExr of the whole frame, the late
    // attribute filled in right-aligned; a stream never finished leaves nothing.
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    const FrameParams p = seededScene();
    const std::string dir = outputDir() + "/streamed";
    std::filesystem::remove_all(dir);
    const std::string wholePath = dir + "/whole.exr", streamedPath = dir + "/streamed.exr";
    const std::vector<std::pair<std::string, std::string>> attributes = {{"scene", "sphere.toml"}};
    writeExr(wholePath, renderFrame(p, &vol), attributes, 7);
    {
        ExrStream exr(streamedPath, p.render.width, p.render.height, OutputSettings{}, attributes, 7,
                      {{"render_seconds", 12}});
        Framebuffer band;
        renderFrameBands(band, 16, p, &vol, {}, [&](const Framebuffer& b, int y0) { exr.write(b, y0); });
        EXPECT_FALSE(std::filesystem::exists(streamedPath)); // not before finish
        exr.finish({{"render_seconds", "1.250"}});
    }
    const auto read = [](const std::string& path, OIIO::ImageSpec* spec) {
        auto in = OIIO::ImageInput::open(path);
        EXPECT_TRUE(in) << OIIO::geterror();
        if (!in) return std::vector<float>();
        *spec = in->spec();
        std::vector<float> pixels(std::size_t(spec->width) * spec->height * spec->nchannels);
        EXPECT_TRUE(in->read_image(0, 0, 0, spec->nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
        return pixels;
    };
    OIIO::ImageSpec wholeSpec, streamedSpec;
    const std::vector<float> a = read(wholePath, &wholeSpec), b = read(streamedPath, &streamedSpec);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    EXPECT_EQ(streamedSpec.channelnames, wholeSpec.channelnames);
    EXPECT_EQ(streamedSpec.get_int_attribute("hamilton:frame", -1), 7);
    EXPECT_EQ(streamedSpec.get_string_attribute("hamilton:scene"), "sphere.toml");
    EXPECT_EQ(streamedSpec.get_string_attribute("hamilton:render_seconds"), "       1.250");

    // Rows out of order are refused; a stream destroyed unfinished leaves no file.
    const std::string abandoned = dir + "/abandoned.exr";
    {
        ExrStream exr(abandoned, p.render.width, p.render.height, OutputSettings{}, attributes, 7);
        Framebuffer band(p.render.width, 16);
        EXPECT_THROW(exr.write(band, 16), ValueError);
        exr.write(band, 0);
    }
    EXPECT_FALSE(std::filesystem::exists(abandoned));
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) files += entry.is_regular_file();
    EXPECT_EQ(files, 2); // whole.exr and streamed.exr: no temporary left
}

TEST(Renderer, SameImageForOneAndTwoThreads)
{
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    FrameParams p = smallScene(48, 36);
    p.render.samples = 4;
    p.render.ambientOcclusion = 4;
    p.render.shadows = true;
    const Framebuffer one = testing::renderOnThreads(p, &vol, 1);
    EXPECT_TRUE(one.isIdentical(testing::renderOnThreads(p, &vol, 2)));
    // Anti-aliasing did something: some pixels are partly covered.
    int partial = 0;
    for (float a : one.plane(Channel::A)) partial += a > 0 && a < 1;
    EXPECT_GT(partial, 10);
}

TEST(Renderer, AdaptiveRoundsInPacketsAreTheUniformRendersSamples)
{
    // Sample k of a pixel is its Sobol' point k in every pass, and a pixel's sums add
    // its samples in k order either way: a pixel the adaptive rounds took to the cap
    // (rounds traced in packets of its own samples) is bitwise the uniform render's
    // pixel at that many samples (first pass, packets across the row's pixels). With a
    // threshold of 1e-30 every pixel whose estimate is not exactly 0 is taken there;
    // those that stay at one sample are the ones whose error and contrast are 0.
    const fractal::Volume vol = sphereVolume(0.8, {0.1, 0, 0});
    FrameParams p = smallScene(40, 30);
    p.render.samples = 1;
    p.render.adaptiveThreshold = 1e-30;
    p.render.maxSamples = 8;
    p.render.ambientOcclusion = 2;
    p.render.shadows = true;
    p.render.shadowSamples = 2;
    p.lights = {LightParams{}};
    p.lights[0].position = {3, 4, -5};
    p.lights[0].radius = 0.5; // soft: the shader traces its rays; a hard light's go in packets
    for (const double radius : {0.5, 0.0}) {
        p.lights[0].radius = radius;
        const Framebuffer adaptive = testing::renderOnThreads(p, &vol, 2);
        FrameParams uniform = p;
        uniform.render.adaptiveThreshold = 0;
        uniform.render.samples = 8;
        const Framebuffer eight = testing::renderOnThreads(uniform, &vol, 2);
        uniform.render.samples = 1;
        const Framebuffer one = testing::renderOnThreads(uniform, &vol, 2);
        int same = 0, asOne = 0, covered = 0;
        for (std::size_t i = 0; i < adaptive.pixelCount(); ++i) {
            bool eq8 = true, eq1 = true;
            for (int c = 0; c < 4; ++c) {
                eq8 = eq8 && adaptive.planes[c][i] == eight.planes[c][i];
                eq1 = eq1 && adaptive.planes[c][i] == one.planes[c][i];
            }
            same += eq8;
            asOne += !eq8 && eq1;
            covered += eight.plane(Channel::A)[i] > 0;
            EXPECT_TRUE(eq8 || eq1) << "pixel " << i << " is neither the 8- nor the 1-sample render's";
        }
        // Every covered pixel had samples that disagree or neighbours off their line.
        EXPECT_GE(same, covered) << "light radius " << radius;
        EXPECT_GT(covered, 200);
        std::printf("  light radius %.1f: %d pixels as at 8 samples (%d covered), %d left at 1\n", radius, same,
                    covered, asOne);
    }
}

TEST(Renderer, SceneCacheBuildsOncePerVolumeAndRendersTheSamePixels)
{
    const fractal::Volume a = sphereVolume(1.0, {0, 0, 0});
    const fractal::Volume b = sphereVolume(0.8, {0.1, 0, 0});
    FrameParams p = smallScene(48, 36);
    p.render.shadows = true;
    SceneCache cache;
    RenderOptions cached;
    cached.sceneCache = &cache;
    FrameParams moved = p; // a camera move: same volume, other pixels
    moved.camera.position = {-0.4, 0.3, -3.0};
    const Framebuffer first = renderFrame(p, &a, cached);
    const Framebuffer second = renderFrame(moved, &a, cached);
    EXPECT_EQ(cache.builds(), 1);
    EXPECT_TRUE(first.isIdentical(renderFrame(p, &a)));
    EXPECT_TRUE(second.isIdentical(renderFrame(moved, &a)));
    EXPECT_FALSE(first.isIdentical(second));
    // Another volume (other grid objects) replaces the kept scene. Its bricks go into
    // the first scene's memory (b's fewer bricks fit), which still holds a's values:
    // the pixels must be a fresh scene's all the same.
    const Framebuffer other = renderFrame(p, &b, cached);
    EXPECT_EQ(cache.builds(), 2);
    EXPECT_TRUE(other.isIdentical(renderFrame(p, &b)));
    EXPECT_FALSE(other.isIdentical(first));
    cache.clear();
    EXPECT_TRUE(renderFrame(p, &b, cached).isIdentical(other));
    EXPECT_EQ(cache.builds(), 3);
    // A larger volume than the memory holds gets a new block, and the smaller one
    // after it is built in that block.
    const fractal::Volume c = sphereVolume(1.2, {0, 0.1, 0});
    EXPECT_TRUE(renderFrame(p, &c, cached).isIdentical(renderFrame(p, &c)));
    EXPECT_TRUE(renderFrame(p, &b, cached).isIdentical(other));
    EXPECT_EQ(cache.builds(), 5);
}

TEST(Renderer, ProgressIsSerialisedMonotonicAndEndsAtOne)
{
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    FrameParams p = smallScene(64, 48); // 4 × 3 tiles of 16²
    std::vector<double> calls;
    RenderOptions options;
    options.progress = [&](double f) { calls.push_back(f); };
    renderFrame(p, &vol, options);
    ASSERT_EQ(calls.size(), 12u);
    for (std::size_t i = 1; i < calls.size(); ++i) EXPECT_GT(calls[i], calls[i - 1]);
    EXPECT_DOUBLE_EQ(calls.back(), 1.0);
}

TEST(Renderer, StatsCountRays)
{
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    FrameParams p = smallScene(32, 24);
    p.render.samples = 2;
    p.render.shadows = true;
    RenderStats stats;
    const Framebuffer fb = renderFrame(p, &vol, {}, &stats);
    EXPECT_EQ(stats.primaryRays, 32u * 24u * 2u);
    double covered = 0;
    for (float a : fb.plane(Channel::A)) covered += a * 2;
    EXPECT_EQ(double(stats.hits), covered);
    EXPECT_GT(stats.shadowRays, 0u);
    EXPECT_LE(stats.shadowRays, stats.hits); // one light, one ray per lit hit
    EXPECT_GT(stats.boxes, 0u);
}

void expectValueError(const FrameParams& p, const std::string& message)
{
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    try {
        renderFrame(p, &vol);
        ADD_FAILURE() << "no error; expected: " << message;
    } catch (const ValueError& e) {
        EXPECT_EQ(std::string(e.what()), message);
    }
}

TEST(Renderer, DegenerateCameraIsAClearError)
{
    FrameParams p = smallScene(8, 6);
    p.camera.up = {0, 0, 0};
    expectValueError(p, "camera.up: the zero vector has no direction");
    p = smallScene(8, 6);
    p.camera.position = {0, 3, 0};
    expectValueError(p, "camera.up: [0, 1, 0] is parallel to the view direction [0, -1, 0]");
    p = smallScene(8, 6);
    p.camera.fov = 0;
    expectValueError(p, "camera.fov: expected a vertical field of view in (0, 180) degrees, got 0");
    p.camera.fov = 180;
    expectValueError(p, "camera.fov: expected a vertical field of view in (0, 180) degrees, got 180");
    p.camera.fov = std::nan("");
    expectValueError(p, "camera.fov: expected a vertical field of view in (0, 180) degrees, got nan");
    p = smallScene(8, 6);
    p.camera.position = {0, std::numeric_limits<double>::infinity(), 0};
    expectValueError(p, "camera.position: expected finite values, got [0, inf, 0]");
    p = smallScene(8, 6);
    p.camera.lookAt = p.camera.position;
    expectValueError(p, "camera: position and look_at coincide at [0.3, 0.2, -3]");
    p = smallScene(8, 6);
    p.camera.hasOrientation = true;
    p.camera.orientation = Quatd(0, 0, 0, 0);
    expectValueError(p, "camera.orientation: the zero quaternion is not a rotation");
    p = smallScene(0, 6);
    expectValueError(p, "render: image size must be positive, got 0x6");
    p = smallScene(8, 6);
    p.render.samples = 0;
    expectValueError(p, "render.samples: expected at least 1 sample per pixel, got 0");
}

TEST(Renderer, OrientationQuaternionMatchesLookAt)
{
    // The identity orientation looks along +z with +y up: the same camera as
    // look_at = position + z.
    const fractal::Volume vol = sphereVolume(1.0, {0, 0, 0});
    FrameParams a = smallScene(24, 18);
    a.camera.position = {0, 0, -3};
    FrameParams b = a;
    b.camera.hasOrientation = true;
    b.camera.lookAt = {5, 5, 5}; // ignored
    EXPECT_TRUE(renderFrame(a, &vol).isIdentical(renderFrame(b, &vol)));
}

TEST(Renderer, WorldPlusXAppearsOnTheLeft)
{
    // docs/DESIGN.md §3.5: from (0, 0, −3.2) looking at the origin, world +x is on the image's left.
    const fractal::Volume vol = sphereVolume(0.3, {1, 0, 0});
    FrameParams p = smallScene(40, 20);
    p.camera.position = {0, 0, -3.2};
    const Framebuffer fb = renderFrame(p, &vol);
    double sumX = 0, n = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x)
            if (fb.at(Channel::A, x, y) > 0) {
                sumX += x + 0.5;
                ++n;
            }
    ASSERT_GT(n, 0);
    EXPECT_LT(sumX / n, fb.width / 2.0);
}

TEST(Shading, AmbientOcclusionUnderASphereMatchesItsFormFactor)
{
    // A floor (the top face y = 0 of a box) and a sphere of radius r centred at height
    // h above the floor point O. The cosine-weighted fraction of O's hemisphere that
    // the sphere covers is its form factor, sin²α = (r/h)² (a sphere on the normal),
    // so AO = 1 − (r/h')², h' = h − 2 voxels: the AO rays start 2 voxels up.
    openvdb::initialize();
    const double r = 0.3, h = 0.6;
    fractal::Volume vol = sphereVolume(r, {0, float(h), 0});
    auto xform = openvdb::math::Transform::createLinearTransform(kVoxel);
    auto floor = openvdb::tools::createLevelSetBox<openvdb::FloatGrid>(
        openvdb::BBoxd(openvdb::Vec3d(-1.5, -0.5, -1.5), openvdb::Vec3d(1.5, 0.0, 1.5)), *xform, 3.0);
    openvdb::tools::csgUnion(*vol.surface, *floor);

    FrameParams p = smallScene(8, 8);
    p.render.ambientOcclusion = 64;
    p.render.aoDistance = 10.0;
    p.material.ambient = 1.0;
    p.material.albedo = {1, 1, 1};
    p.lights.clear();
    const Accelerator accel(vol.surface, nullptr);
    const Shader shader(p);
    std::unique_ptr<Tracer::Context> ctx(accel.newContext());
    Hit hit;
    hit.position = {0, 0, 0};
    hit.normal = {0, 1, 0};
    const Ray view{{0, 1, -1}, normalize(Vec3f(0, -1, 1))};
    double sum = 0;
    const int pixels = 256; // 256 × 64 = 16384 rays
    ShadeCounters counters;
    for (int i = 0; i < pixels; ++i)
        sum += shader.shade(hit, view, accel, *ctx, std::uint64_t(i), 0, &counters).color.x;
    const double ao = sum / pixels;
    const double hp = h - 2 * kVoxel;
    const double expected = 1.0 - (r / hp) * (r / hp);
    // Binomial standard error of the mean over 16384 rays: √(p(1−p)/16384) ≈ 0.0035;
    // allow 4σ plus 0.005 for the level set's sphere (a voxel-resolved surface).
    const double sigma = std::sqrt(expected * (1 - expected) / (pixels * 64.0));
    EXPECT_NEAR(ao, expected, 4 * sigma + 0.005);
    EXPECT_EQ(counters.aoRays, std::size_t(pixels) * 64u);
}

TEST(FrameMemory, AdaptiveSamplingCountsItsSums)
{
    // Adaptive sampling keeps one running sum per pixel for the whole frame: the
    // estimate must hold it, so a frame that fits without it can be refused with it.
    EXPECT_EQ(frameMemoryBytes(100, 50, true) - frameMemoryBytes(100, 50, false), 5000 * adaptivePixelBytes());
    EXPECT_GE(adaptivePixelBytes(), 13 * sizeof(float) + 2 * sizeof(int)); // 4 colors/vectors, Y, z, Σ Y, Σ Y², 2 counts
    FrameParams p;
    p.render.width = 1000;
    p.render.height = 1000;
    const double plain = double(frameMemoryBytes(1000, 1000, false));
    p.volume.memoryLimitGiB = (plain + 0.5 * 1e6 * double(adaptivePixelBytes())) / double(1ull << 30);
    EXPECT_NO_THROW(checkFrameMemory(p));
    p.render.adaptiveThreshold = 0.01;
    p.render.maxSamples = 16;
    try {
        checkFrameMemory(p);
        ADD_FAILURE() << "an adaptive frame above the limit was not refused";
    } catch (const ResourceError& e) {
        EXPECT_NE(std::string(e.what()).find("the EXR buffer and adaptive sampling's sums"), std::string::npos)
            << e.what();
    }
}

TEST(FrameMemory, AStreamedFrameCountsOneBand)
{
    // A streamed EXR frame holds one band of kStreamBandRows rows: a frame far above
    // the limit whole fits streamed, and the estimate is exactly the band's.
    EXPECT_EQ(frameMemoryBytes(1000, 5000, false, true), frameMemoryBytes(1000, kStreamBandRows, false, false));
    EXPECT_EQ(frameMemoryBytes(1000, 10, false, true), frameMemoryBytes(1000, 10, false, false));
    FrameParams p;
    p.render.width = 20000;
    p.render.height = 20000;
    p.volume.memoryLimitGiB = 1.0;
    EXPECT_THROW(checkFrameMemory(p, false), ResourceError); // 42 GB whole
    EXPECT_NO_THROW(checkFrameMemory(p, true));               // 95 MB a band
    EXPECT_TRUE(isStreamedFrame(p, image::frameFormat("out/f.0001.exr", 20000, 20000), false));
    EXPECT_FALSE(isStreamedFrame(p, image::frameFormat("out/f.0001.exr", 20000, 20000), true)); // a preview reads the whole frame
    EXPECT_FALSE(isStreamedFrame(p, image::frameFormat("out/f.0001.png", 20000, 20000), false));
    p.render.adaptiveThreshold = 0.01;
    p.render.maxSamples = 16;
    EXPECT_FALSE(isStreamedFrame(p, image::frameFormat("out/f.0001.exr", 20000, 20000), false)); // adaptive rounds read the whole frame
}

} // namespace
} // namespace hamilton::render
