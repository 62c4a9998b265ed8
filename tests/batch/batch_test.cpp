// The batch driver: volume cache, batch == single frame (bitwise), resume after
// deleted, truncated and half-written frames, after SIGKILL of a running batch, and
// SIGINT (exit 130, temporaries removed, the resume command printed).

#include "batch/batch.h"

#include "util/parallel.h"
#include "util/progress.h"
#include "core/scene.h"
#include "fractal/volume.h"
#include "render/renderer.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/interrupt.h"

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <initializer_list>
#include <fstream>
#include <set>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace hamilton;
namespace fs = std::filesystem;

namespace {

/// A tiny animated scene: 64×48 pixels, a 64³ volume, the slice moving on frames
/// 1..4 and holding after frame 4 (frames 5, 6 share frame 4's volume).
const char* kScene = R"(
[fractal]
c = [-0.291, -0.399, 0.339, 0.437]
max_iterations = 8
[volume]
voxel_size = 0.046875
[camera]
position = [0.0, 0.0, -3.2]
[render]
width = 64
height = 48
[output]
image = "out/julia.####.exr"
[animation]
frames = [1, 6]
[[animation.track]]
target = "fractal.slice"
interpolation = "linear"
keys = [{ frame = 1, value = -0.3 }, { frame = 4, value = 0.3 }]
)";

/// A fresh directory for one test holding scene.toml.
std::string makeDir(const std::string& name)
{
    const fs::path dir = fs::path(HAMILTON_BINARY_DIR) / "tests" / "batch" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "scene.toml") << kScene;
    return dir.string();
}

batch::BatchOptions quietOptions(std::vector<int> frames = {})
{
    batch::BatchOptions o;
    o.frames = std::move(frames);
    o.progress = false;
    o.handleSignals = false;
    return o;
}

/// Every pixel of every channel of an EXR.
std::vector<float> readPixels(const std::string& path)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in) return {};
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> pixels(size_t(spec.width) * size_t(spec.height) * size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data())) return {};
    return pixels;
}

std::string frameFile(const std::string& dir, int frame)
{
    char name[64];
    std::snprintf(name, sizeof name, "/out/julia.%04d.exr", frame);
    return dir + name;
}

/// Files in dir/out whose names start with '.' (temporaries).
std::vector<std::string> temporaries(const std::string& dir)
{
    std::vector<std::string> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir + "/out", ec))
        if (e.path().filename().string()[0] == '.') found.push_back(e.path().string());
    return found;
}

/// Starts `hamilton ARGS...` with stdout/stderr to `logPath`; returns the pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& logPath)
{
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int fd = ::open(logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        std::vector<char*> argv;
        static std::string exe = HAMILTON_EXECUTABLE;
        argv.push_back(exe.data());
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    return pid;
}

int waitExit(pid_t pid)
{
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Waits (up to a minute) until `path` exists.
bool waitForFile(const std::string& path)
{
    for (int i = 0; i < 6000; ++i) {
        if (fs::exists(path)) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

/// Waits until process `pid` catches `signal` (the SigCgt mask of /proc/PID/status):
/// the batch installs its handler just before the first frame, so a signal sent
/// after this is handled by it, however long start-up took (under ASan, seconds).
bool waitForHandler(pid_t pid, int signal)
{
    const std::string path = "/proc/" + std::to_string(pid) + "/status";
    for (int i = 0; i < 6000; ++i) {
        std::ifstream in(path);
        std::string line;
        while (std::getline(in, line))
            if (line.rfind("SigCgt:", 0) == 0 &&
                (std::stoull(line.substr(7), nullptr, 16) >> (signal - 1) & 1) != 0)
                return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
}

/// The reference: all six frames rendered once, uninterrupted (built on first use,
/// one per test, since ctest runs the tests of this file in parallel processes).
const std::string& referenceDir()
{
    static const std::string dir = [] {
        const std::string d =
            makeDir(std::string("reference-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        batch::renderBatch(loadScene(d + "/scene.toml"), quietOptions());
        return d;
    }();
    return dir;
}

void expectSameFrames(const std::string& dir, const std::vector<int>& frames)
{
    for (int f : frames) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const std::vector<float> a = readPixels(frameFile(dir, f));
        ASSERT_FALSE(a.empty());
        EXPECT_TRUE(a == readPixels(frameFile(referenceDir(), f))); // bitwise
    }
}

} // namespace

TEST(Batch, VolumesAreRebuiltOnlyWhenTheFractalChanges)
{
    const std::string dir = referenceDir();
    const std::string again = makeDir("cache");
    const batch::BatchSummary s = batch::renderBatch(loadScene(again + "/scene.toml"), quietOptions());
    EXPECT_EQ(s.frames, 6);
    EXPECT_EQ(s.rendered, 6);
    EXPECT_EQ(s.volumeBuilds, 4); // frames 1, 2, 3, 4; 5 and 6 hold frame 4's slice
    EXPECT_FALSE(s.interrupted);
    EXPECT_EQ(s.lastFrame, 6);
    // A camera-only animation builds one volume; --direct builds none.
    const Scene orbit = parseScene(std::string(kScene) + R"(
[[animation.track]]
target = "camera.position"
keys = [{ frame = 1, value = [0, 0, -3.2] }, { frame = 3, value = [0, 1, -3.2] }]
)",
                                   "orbit.toml", {"animation.track[0].interpolation=step"}, again);
    EXPECT_EQ(batch::renderBatch(orbit, quietOptions({1, 2, 3})).volumeBuilds, 1);
    auto direct = quietOptions({1, 2});
    direct.direct = true;
    EXPECT_EQ(batch::renderBatch(orbit, direct).volumeBuilds, 0);
}

TEST(Batch, AFrameInABatchIsIdenticalToTheFrameAlone)
{
    const std::string dir = makeDir("alone");
    batch::renderBatch(loadScene(dir + "/scene.toml"), quietOptions({5}));
    // Frame 5 alone builds its own volume; in the reference batch it reused frame 4's.
    expectSameFrames(dir, {5});
    EXPECT_FALSE(fs::exists(frameFile(dir, 4)));
}

TEST(Batch, ALayerSubsetHasTheEveryLayerFramesPixels)
{
    // RGBA + Z alone: with flat color the build skips the iterations grid, which
    // nothing written reads; with palette coloring the color needs it. Either way
    // the channels are those of the every-layer frame, bit for bit.
    for (const char* color : {"flat", "palette"}) {
        SCOPED_TRACE(color);
        const std::string dir = makeDir(std::string("subset-") + color);
        const std::string mode = std::string("material.color_mode=\"") + color + "\"";
        const std::string palette = "material.palette=[[0.9, 0.35, 0.1], [0.35, 0.55, 0.8]]";
        batch::renderBatch(loadScene(dir + "/scene.toml", {mode, palette}), quietOptions({2}));
        const std::vector<float> all = readPixels(frameFile(dir, 2));
        batch::renderBatch(loadScene(dir + "/scene.toml", {mode, palette, "output.layers=[\"rgba\", \"z\"]",
                                                           "output.image=\"sub/julia.####.exr\""}),
                           quietOptions({2}));
        const std::vector<float> sub = readPixels(dir + "/sub/julia.0002.exr");
        ASSERT_EQ(all.size(), 64u * 48u * 15u);
        ASSERT_EQ(sub.size(), 64u * 48u * 5u);
        int differing = 0, covered = 0;
        for (std::size_t i = 0; i < 64u * 48u; ++i) {
            for (std::size_t c = 0; c < 5; ++c) differing += std::memcmp(&all[i * 15 + c], &sub[i * 5 + c], 4) != 0;
            covered += sub[i * 5 + 3] > 0;
        }
        EXPECT_EQ(differing, 0);
        EXPECT_GT(covered, 100); // the set is in the picture
    }
}

TEST(Batch, OverlappedWritesGiveTheFilesAndLinesOfWritesInTurn)
{
    // Frame N's EXR is written while frame N+1's volume builds (overlapWrites), or in
    // turn (the default): the same pixels, attributes and per-frame lines, in frame order. Two
    // threads at least (one thread never overlaps).
    const ThreadLimit limit(2);
    const auto run = [](const std::string& name, bool overlap, std::string& lines) {
        const std::string dir = makeDir(name);
        auto options = quietOptions();
        options.overlapWrites = overlap;
        options.progress = true;
        std::ostringstream log;
        options.log = &log;
        const batch::BatchSummary s = batch::renderBatch(loadScene(dir + "/scene.toml"), options);
        EXPECT_EQ(s.rendered, 6);
        EXPECT_EQ(s.lastFrame, 6);
        EXPECT_EQ(s.volumeBuilds, 4);
        std::vector<int> order;
        for (const auto& f : s.frameSeconds) order.push_back(f.first);
        EXPECT_EQ(order, (std::vector<int>{1, 2, 3, 4, 5, 6}));
        std::istringstream in(log.str());
        for (std::string line; std::getline(in, line);) lines += line.substr(0, line.find(')') + 1) + "\n";
        return dir;
    };
    std::string inTurn, overlapped;
    const std::string a = run("write-in-turn", false, inTurn), b = run("write-overlapped", true, overlapped);
    for (int f = 1; f <= 6; ++f) {
        SCOPED_TRACE("frame " + std::to_string(f));
        const std::vector<float> pixels = readPixels(frameFile(b, f));
        ASSERT_FALSE(pixels.empty());
        EXPECT_TRUE(pixels == readPixels(frameFile(a, f))); // bitwise
        EXPECT_TRUE(pixels == readPixels(frameFile(referenceDir(), f)));
    }
    EXPECT_TRUE(temporaries(b).empty());
    // "frame 1 (1 of 6)" ... "frame 6 (6 of 6)", then the summary line.
    std::string expected;
    for (int f = 1; f <= 6; ++f)
        expected += "frame " + std::to_string(f) + " (" + std::to_string(f) + " of 6)\n";
    expected += "hamilton: 6 frames (6 rendered, 0 skipped)\n";
    EXPECT_EQ(overlapped, expected);
    EXPECT_EQ(inTurn, expected);
}

TEST(Batch, AWriteThatFailsWhileTheNextFrameBuildsFailsTheBatch)
{
    // A tmpfs of 80 KiB holds frame 1 (54 KB) but not frame 2 (58 KB) as well: frame
    // 2's EXR fails while frame 3's volume builds (two threads, overlapped writes).
    // The batch throws the write's error; frame 2 is not under its name, frame 3 was
    // never written, and no temporary stays. Needs root for mount(8).
    if (::geteuid() != 0) GTEST_SKIP() << "mount needs root";
    const std::string dir = makeDir("full-disk");
    const std::string full = dir + "/full";
    fs::create_directories(full);
    if (std::system(("mount -t tmpfs -o size=80k tmpfs '" + full + "' 2>/dev/null").c_str()) != 0)
        GTEST_SKIP() << "cannot mount a tmpfs here";
    struct Unmount {
        std::string path;
        ~Unmount() { std::system(("umount '" + path + "'").c_str()); }
    } unmount{full};
    const ThreadLimit limit(2);
    const Scene scene = loadScene(dir + "/scene.toml", {"output.image=\"full/julia.####.exr\""});
    auto options = quietOptions({1, 2, 3});
    options.overlapWrites = true;
    std::string message;
    try {
        batch::renderBatch(scene, options);
    } catch (const IoError& e) {
        message = e.what();
    }
    EXPECT_EQ(message, "cannot write '" + full + "/julia.0002.exr': No space left on device");
    EXPECT_TRUE(batch::isFrameComplete(full + "/julia.0001.exr", sceneHash(scene), 1, "volume"));
    EXPECT_FALSE(fs::exists(full + "/julia.0002.exr"));
    EXPECT_FALSE(fs::exists(full + "/julia.0003.exr"));
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(full)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"julia.0001.exr"});
}

TEST(Batch, HeaderNamesSceneFrameAndMode)
{
    const std::string dir = referenceDir();
    const std::string hash = sceneHash(loadScene(dir + "/scene.toml"));
    EXPECT_TRUE(batch::isFrameComplete(frameFile(dir, 2), hash, 2, "volume"));
    EXPECT_FALSE(batch::isFrameComplete(frameFile(dir, 2), hash, 3, "volume"));
    EXPECT_FALSE(batch::isFrameComplete(frameFile(dir, 2), hash, 2, "direct"));
    EXPECT_FALSE(batch::isFrameComplete(frameFile(dir, 2), "0000000000000000", 2, "volume"));
    EXPECT_FALSE(batch::isFrameComplete(dir + "/out/none.exr", hash, 2, "volume"));
}

TEST(Batch, AFrameIsCompleteOnlyAtTheSizeAsked)
{
    // --resume knows the frame's size: a file that declares another is not the
    // frame, decided from its header (a few bytes may declare gigabytes of pixels).
    const std::string dir = referenceDir();
    const Scene scene = loadScene(dir + "/scene.toml");
    const std::string hash = sceneHash(scene);
    const int w = scene.base.render.width, h = scene.base.render.height;
    EXPECT_TRUE(batch::isFrameComplete(frameFile(dir, 2), hash, 2, "volume", w, h));
    EXPECT_FALSE(batch::isFrameComplete(frameFile(dir, 2), hash, 2, "volume", w + 1, h));
    EXPECT_FALSE(batch::isFrameComplete(frameFile(dir, 2), hash, 2, "volume", w, 2 * h));
}

TEST(Batch, ResumeRedoesMissingTruncatedAndStaleFrames)
{
    const std::string dir = makeDir("resume");
    const Scene scene = loadScene(dir + "/scene.toml");
    batch::renderBatch(scene, quietOptions());
    // Damage: frame 2 deleted, frame 3 truncated, frame 4 from another scene,
    // and a temporary left by a process that no longer exists beside frame 5.
    fs::remove(frameFile(dir, 2));
    fs::resize_file(frameFile(dir, 3), fs::file_size(frameFile(dir, 3)) / 2);
    batch::renderBatch(loadScene(dir + "/scene.toml", {"render.shadows=false"}), quietOptions({4}));
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    waitExit(dead);
    const std::string stale = dir + "/out/.julia.0005.tmp-" + temporaryOwner(dead) + "-0123456789abcdef.exr";
    std::ofstream(stale) << "partial";

    auto options = quietOptions();
    options.resume = true;
    const batch::BatchSummary s = batch::renderBatch(scene, options);
    EXPECT_EQ(s.rendered, 3); // 2, 3, 4
    EXPECT_EQ(s.skipped, 3);  // 1, 5, 6
    expectSameFrames(dir, {1, 2, 3, 4, 5, 6});
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(Batch, ResumeAfterSigkillGivesTheUninterruptedFrames)
{
    // 400 frames (the slice holds after frame 4), so that the kill lands inside the
    // batch however late it comes: the six frames of the scene's range are done
    // within a few polls of frame 2, and a kill after them left nothing to resume.
    const std::string dir = makeDir("sigkill");
    const std::string scene = dir + "/scene.toml";
    const pid_t pid = spawn({"render", scene, "--frames", "1-400", "--threads", "1"}, dir + "/first.log");
    ASSERT_TRUE(waitForFile(frameFile(dir, 2)));
    ::kill(pid, SIGKILL);
    EXPECT_EQ(waitExit(pid), 128 + SIGKILL);
    ASSERT_FALSE(fs::exists(frameFile(dir, 400))) << "the kill came after the batch; nothing to resume";
    const int rc = waitExit(spawn({"render", scene, "--frames", "1-400", "--resume"}, dir + "/resume.log"));
    EXPECT_EQ(rc, 0) << readText(dir + "/resume.log");
    expectSameFrames(dir, {1, 2, 3, 4, 5, 6});
    EXPECT_TRUE(fs::exists(frameFile(dir, 400)));
    EXPECT_TRUE(temporaries(dir).empty());
    EXPECT_NE(readText(dir + "/resume.log").find("frame 1 (1 of 400) complete on disk, skipped"), std::string::npos)
        << readText(dir + "/resume.log");
}

TEST(Batch, SigintStopsCleanlyAndSaysHowToResume)
{
    const std::string dir = makeDir("sigint");
    const std::string scene = dir + "/scene.toml";
    // Many frames so that the batch is still running when the signal comes.
    const pid_t pid = spawn({"render", scene, "--frames", "1-400", "--threads", "1"}, dir + "/run.log");
    ASSERT_TRUE(waitForFile(frameFile(dir, 1)));
    ::kill(pid, SIGINT);
    EXPECT_EQ(waitExit(pid), 130);
    const std::string log = readText(dir + "/run.log");
    EXPECT_NE(log.find("temporary files removed. Resume with:\n  hamilton render " + scene +
                       " --frames 1-400 --threads 1 --resume\n"),
              std::string::npos)
        << log;
    EXPECT_TRUE(temporaries(dir).empty());
    EXPECT_FALSE(fs::exists(frameFile(dir, 400)));
}

TEST(Batch, SigintStopsInsideALongFrame)
{
    // One frame whose volume alone takes seconds on one thread (768 voxels
    // across): the signal reaches into the build (util/interrupt.h), so the
    // batch stops without finishing the frame. Before, it finished the frame,
    // wrote it, and only then stopped.
    const std::string dir = makeDir("sigint-long");
    const std::string scene = dir + "/scene.toml";
    const auto start = std::chrono::steady_clock::now();
    const pid_t pid = spawn({"render", scene, "--frames", "1", "--threads", "1", "--set", "volume.voxel_size=0.00390625",
                             "--set", "render.width=1920", "--set", "render.height=1080"},
                            dir + "/run.log");
    ASSERT_TRUE(waitForHandler(pid, SIGINT));
    std::this_thread::sleep_for(std::chrono::milliseconds(300)); // into the build
    const auto signalled = std::chrono::steady_clock::now();
    ::kill(pid, SIGINT);
    EXPECT_EQ(waitExit(pid), 130);
    const auto stopped = std::chrono::steady_clock::now();
    const std::string log = readText(dir + "/run.log");
    EXPECT_NE(log.find("temporary files removed. Resume with:"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(frameFile(dir, 1))) << "the frame was finished after the signal";
    EXPECT_TRUE(temporaries(dir).empty());
    // Reported, not asserted (shared machines are noisy): how long the stop took.
    std::printf("SIGINT %.3f s after start: stopped %.3f s later\n",
                std::chrono::duration<double>(signalled - start).count(),
                std::chrono::duration<double>(stopped - signalled).count());
}

TEST(Batch, SigintStopsInsideALongRender)
{
    // Direct mode (no volume) at 1920x1080 on one thread renders for seconds:
    // the renderer polls the request per tile.
    const std::string dir = makeDir("sigint-render");
    const std::string scene = dir + "/scene.toml";
    const pid_t pid = spawn({"render", scene, "--frames", "1", "--threads", "1", "--direct", "--set",
                             "render.width=1920", "--set", "render.height=1080"},
                            dir + "/run.log");
    ASSERT_TRUE(waitForHandler(pid, SIGINT));
    std::this_thread::sleep_for(std::chrono::milliseconds(300)); // into the render
    const auto signalled = std::chrono::steady_clock::now();
    ::kill(pid, SIGINT);
    EXPECT_EQ(waitExit(pid), 130);
    const std::string log = readText(dir + "/run.log");
    EXPECT_NE(log.find("temporary files removed. Resume with:"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(frameFile(dir, 1))) << "the frame was finished after the signal";
    EXPECT_TRUE(temporaries(dir).empty());
    std::printf("SIGINT during the render: stopped %.3f s later\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled).count());
}

TEST(Progress, OneLinePerFrameWithEtaWhenNotATerminal)
{
    std::ostringstream os;
    Progress p(4, os, false);
    p.beginFrame(10);
    p.endFrame(2.0);
    p.beginFrame(11);
    p.endFrame(0, "complete on disk, skipped");
    p.beginFrame(12);
    p.endFrame(4.0);
    EXPECT_EQ(p.etaSeconds(), 3.0); // mean of the rendered frames (2 s, 4 s) × 1 left
    p.finish();
    EXPECT_EQ(os.str(),
              "frame 10 (1 of 4) 2.00 s  ETA 0:06\n"
              "frame 11 (2 of 4) complete on disk, skipped\n"
              "frame 12 (3 of 4) 4.00 s  ETA 0:03\n");
}

TEST(Progress, RedrawsInPlaceOnATerminal)
{
    std::ostringstream os;
    Progress p(2, os, true);
    p.beginFrame(1);
    p.update(0.5, "render");
    p.endFrame(1.0);
    p.finish();
    EXPECT_EQ(os.str(),
              "\rframe 1 (1 of 2) start   0%  ETA 0:00\x1b[K"
              "\rframe 1 (1 of 2) render  50%  ETA 0:00\x1b[K"
              "\rframe 1 (1 of 2) 1.00 s  ETA 0:01\x1b[K\n");
}

TEST(Progress, FormatDuration)
{
    EXPECT_EQ(formatDuration(65), "1:05");
    EXPECT_EQ(formatDuration(3723), "1:02:03");
    EXPECT_EQ(formatDuration(-1), "0:00");
    EXPECT_EQ(formatDuration(0.4), "0:00");
}

namespace {

/// Says stop once `path` exists: a batch given it stops after the frame that
/// writes that file, at the next frame's start.
class StopOnceFileExists final : public Interrupter {
public:
    explicit StopOnceFileExists(std::string path) : mPath(std::move(path)) {}
    bool wasInterrupted() const noexcept override
    {
        std::error_code ec;
        return fs::exists(mPath, ec);
    }

private:
    std::string mPath;
};

} // namespace

TEST(Batch, AnInterrupterStopsItsOwnBatchAndNoOther)
{
    // Two batches at once in one process, no signal: the first is told to stop once
    // its frame 1 is on disk, the second is not. The first keeps frame 1 and no
    // temporary; the second renders all six frames; the process-wide request a
    // signal would set stays clear.
    const std::string stopped = makeDir("interrupter-stopped"), running = makeDir("interrupter-running");
    const StopOnceFileExists stop(frameFile(stopped, 1));
    batch::BatchSummary first, second;
    std::thread other([&] { second = batch::renderBatch(loadScene(running + "/scene.toml"), quietOptions()); });
    auto options = quietOptions();
    options.interrupter = &stop;
    first = batch::renderBatch(loadScene(stopped + "/scene.toml"), options);
    other.join();

    EXPECT_TRUE(first.interrupted);
    EXPECT_EQ(first.rendered, 1);
    EXPECT_EQ(first.lastFrame, 1);
    EXPECT_TRUE(fs::exists(frameFile(stopped, 1)));
    for (int f = 2; f <= 6; ++f) EXPECT_FALSE(fs::exists(frameFile(stopped, f))) << f;
    EXPECT_TRUE(temporaries(stopped).empty());

    EXPECT_FALSE(second.interrupted);
    EXPECT_EQ(second.rendered, 6);
    for (int f = 1; f <= 6; ++f) EXPECT_TRUE(fs::exists(frameFile(running, f))) << f;
    EXPECT_EQ(interruptSignal(), 0);
}

TEST(Batch, AStopFlagStopsABuildAndARenderWithoutASignal)
{
    // A flag set before the work: the build and the render throw Interrupted at
    // their first block or tile, with no signal named; a fresh flag lets both run.
    const std::string dir = makeDir("stop-flag");
    const FrameParams params = evaluateFrame(loadScene(dir + "/scene.toml"), 1);
    StopFlag flag;
    flag.stop();
    fractal::BuildOptions build;
    build.interrupter = &flag;
    try {
        (void)fractal::buildVolume(params.fractal, params.volume, build);
        ADD_FAILURE() << "the build ran past a stopped flag";
    } catch (const Interrupted& e) {
        EXPECT_EQ(e.signal(), 0);
        EXPECT_STREQ(e.what(), "interrupted");
    }
    const StopFlag running;
    build.interrupter = &running;
    const fractal::Volume volume = fractal::buildVolume(params.fractal, params.volume, build);
    render::RenderOptions renderOptions;
    renderOptions.interrupter = &flag;
    EXPECT_THROW((void)render::renderFrame(params, &volume, renderOptions), Interrupted);
    renderOptions.interrupter = &running;
    EXPECT_EQ(render::renderFrame(params, &volume, renderOptions).width, 64);
}

namespace {

/// Overrides for soft shading that draws on every per-pixel sequence (a sphere light,
/// the sky and their rays), then `more`.
std::vector<std::string> softLook(std::initializer_list<std::string> more)
{
    std::vector<std::string> v{"render.shadow_samples=2", "light[0].radius=0.5", "render.ambient_occlusion=2",
                               "sky.intensity=0.3"};
    v.insert(v.end(), more);
    return v;
}

} // namespace

TEST(Batch, FramesOfTheSameSceneStateAreTheSamePicture)
{
    // Frames 5 and 6 hold frame 4's slice (the track ends at 4) and nothing else
    // moves: every channel bitwise equal, with several samples and soft shading, so
    // that random numbers reach every pixel. Sampling hashes render.seed, not the
    // frame number (sampling.h); an animation whose state holds does not boil.
    const std::string dir = makeDir("held-state");
    const Scene scene = loadScene(dir + "/scene.toml", softLook({"render.samples=4"}));
    (void)batch::renderBatch(scene, quietOptions({4, 5, 6}));
    const std::vector<float> five = readPixels(frameFile(dir, 5)), six = readPixels(frameFile(dir, 6));
    ASSERT_FALSE(five.empty());
    EXPECT_TRUE(five == six);
    // The seed does change the picture: a frame rendered with another seed differs.
    const Scene reseeded = loadScene(
        dir + "/scene.toml", softLook({"render.samples=4", "render.seed=7", "output.image=\"out/seed7.####.exr\""}));
    (void)batch::renderBatch(reseeded, quietOptions({6}));
    const std::vector<float> seven = readPixels(dir + "/out/seed7.0006.exr");
    ASSERT_EQ(seven.size(), six.size());
    EXPECT_FALSE(seven == six);
}

TEST(Batch, DenoisedFramesOfTheSameSceneStateAreTheSamePictureWithTheirRawLayer)
{
    // As above with render.denoise: the held frames stay bitwise equal, and each file
    // holds the raw layer (18 channels, against 15 without the denoiser).
    const std::string dir = makeDir("held-state-denoised");
    (void)batch::renderBatch(loadScene(dir + "/scene.toml", softLook({"render.samples=2", "render.denoise=true"})),
                             quietOptions({4, 5, 6}));
    const std::vector<float> five = readPixels(frameFile(dir, 5)), six = readPixels(frameFile(dir, 6));
    ASSERT_FALSE(five.empty());
    EXPECT_TRUE(five == six);
    auto in = OIIO::ImageInput::open(frameFile(dir, 5));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 18);
    EXPECT_GE(in->spec().channelindex("raw.R"), 0);
}

TEST(Batch, TheSummaryOfOneFrameSaysFrameAndVolumeInTheSingular)
{
    batch::BatchSummary s;
    s.frames = 1;
    s.rendered = 1;
    s.volumeBuilds = 1;
    std::ostringstream text;
    text << s;
    EXPECT_EQ(text.str().rfind("1 frame (1 rendered, 0 skipped) in 0.00 s: build 0.00 s (1 volume), render", 0), 0u)
        << text.str();
    s.frames = 2;
    s.volumeBuilds = 2;
    std::ostringstream two;
    two << s;
    EXPECT_EQ(two.str().rfind("2 frames (1 rendered, 0 skipped) in 0.00 s: build 0.00 s (2 volumes), render", 0), 0u)
        << two.str();
}

TEST(Batch, ASetCutByItsBoundsIsWarnedOfOnceWithBoundsThatHoldIt)
{
    // Issue 27: tight bounds sliced the shape silently. The tiny scene's set spans
    // about ±1 world units: bounds ending at z = 0.1 cut it at z+, once per batch
    // however many frames build; the default ±1.5 holds it, and nothing is said. The
    // suggested half-width: max(2, |c| = 0.741) + ε (half a voxel, 0.0234) + a voxel
    // (0.0469) = 2.0703, rounded up to a twentieth: 2.1.
    const std::string dir = makeDir("cut-bounds");
    std::ostringstream cutLog, wholeLog;
    auto options = quietOptions({1, 2});
    options.log = &cutLog;
    (void)batch::renderBatch(loadScene(dir + "/scene.toml", {"volume.bounds=[[-1.5,-1.5,-1.5],[1.5,1.5,0.1]]"}),
                             options);
    const std::string warning = "hamilton: warning: frame 1: the set is cut by volume.bounds at its z+ face; "
                                "bounds that hold all of it: [[-2.1, -2.1, -2.1], [2.1, 2.1, 2.1]]\n";
    EXPECT_EQ(cutLog.str(), warning);
    options.log = &wholeLog;
    (void)batch::renderBatch(loadScene(dir + "/scene.toml"), options);
    EXPECT_EQ(wholeLog.str(), "");
}

TEST(Batch, MeshesCarryTheRendersColorsPerVertex)
{
    // Issue 27: Blender reads PLY's (and OBJ's common extension's) vertex colors, not
    // our iterations. Flat: every vertex holds the albedo, sRGB-encoded in 8 bits
    // (0.9, 0.6, 0.3 linear give codes 243, 203, 149). Palette: the colors vary
    // over the surface as the render's do. STL: none.
    const std::string dir = makeDir("mesh-colors");
    const auto vertexColors = [&](const std::string& path) {
        std::ifstream in(path);
        std::set<std::array<int, 3>> colors;
        std::size_t lines = 0;
        for (std::string line; std::getline(in, line);) {
            if (line.rfind("v ", 0) != 0) continue;
            std::istringstream w(line.substr(2));
            float x, y, z, r = -1, g = -1, b = -1;
            w >> x >> y >> z >> r >> g >> b;
            colors.insert({int(std::lround(r * 255)), int(std::lround(g * 255)), int(std::lround(b * 255))});
            ++lines;
        }
        EXPECT_GT(lines, 100u);
        return colors;
    };
    batch::MeshBatchSettings settings;
    settings.output = dir + "/flat.obj";
    (void)batch::meshBatch(loadScene(dir + "/scene.toml", {"material.albedo=[0.9,0.6,0.3]"}), settings,
                           quietOptions({1}));
    const auto flat = vertexColors(dir + "/flat.obj");
    ASSERT_EQ(flat.size(), 1u);
    EXPECT_EQ(*flat.begin(), (std::array<int, 3>{243, 203, 149}));
    settings.output = dir + "/palette.obj";
    (void)batch::meshBatch(loadScene(dir + "/scene.toml", {"material.color_mode=\"palette\"",
                                                          "material.palette=[[0.9,0.6,0.3],[0.3,0.5,0.9]]"}),
                           settings,
                           quietOptions({1}));
    EXPECT_GT(vertexColors(dir + "/palette.obj").size(), 10u);
}

// output.grids (issue 29): a volume frame writes and builds only the grids asked,
// and --resume asks of the file exactly those: a file that has them is complete,
// one from a run that asked fewer is made again.
TEST(Batch, ResumeAsksTheFileForTheGridsOfOutputGrids)
{
    const std::string dir = makeDir("grids");
    const std::string vdb = dir + "/out/julia_####.vdb";
    const std::string first = dir + "/out/julia_0001.vdb";
    const Scene surfaceOnly = loadScene(dir + "/scene.toml", {"output.grids=[\"surface\"]"});
    const FrameParams params = evaluateFrame(surfaceOnly, 1);
    EXPECT_EQ(batch::volumeFileGrids(params), std::vector<std::string>{"surface"});
    EXPECT_EQ(batch::volumeFileGrids(evaluateFrame(loadScene(dir + "/scene.toml"), 1)),
              (std::vector<std::string>{"surface", "density", "iterations"})); // not coloured by an orbit trap
    batch::volumeBatch(surfaceOnly, vdb, false, quietOptions({1}));
    const fractal::Volume written = fractal::readVdb(first);
    ASSERT_TRUE(written.surface);
    EXPECT_EQ(written.density, nullptr);
    EXPECT_EQ(written.iterations, nullptr);
    EXPECT_TRUE(batch::isVolumeFileComplete(first, batch::volumeFileGrids(params)));
    EXPECT_FALSE(batch::isVolumeFileComplete(first)); // the default grids: density and iterations are missing

    auto options = quietOptions({1});
    options.resume = true;
    batch::BatchSummary s = batch::volumeBatch(surfaceOnly, vdb, false, options);
    EXPECT_EQ(s.skipped, 1);
    EXPECT_EQ(s.rendered, 0);
    // The default grids: the file lacks two of them, so the frame is made again.
    s = batch::volumeBatch(loadScene(dir + "/scene.toml"), vdb, false, options);
    EXPECT_EQ(s.skipped, 0);
    EXPECT_EQ(s.rendered, 1);
    const fractal::Volume again = fractal::readVdb(first);
    EXPECT_TRUE(again.surface && again.density && again.iterations);
}
