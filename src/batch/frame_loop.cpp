/// \file frame_loop.cpp
/// The loop over frames (frame_loop.h): its steps, the volume cache, the pending
/// write that may overlap the next build, and the stage clocks.

#include "batch/frame_loop.h"

#include "core/validate.h"
#include "fractal/volume.h"
#include "util/atomic_file.h"
#include "util/check.h"
#include "util/format.h"
#include "util/frames.h"
#include "util/interrupt.h"
#include "util/parallel.h"
#include "util/process.h"
#include "util/progress.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>
#include <utility>

namespace hamilton::batch {

namespace {

using Clock = std::chrono::steady_clock;

/// CPU seconds of this process so far (all threads, user + system).
double processCpuSeconds()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// Wall-clock and CPU time of one stage of one frame.
class StageClock {
public:
    StageClock() : mStart(Clock::now()), mCpu(processCpuSeconds()) {}
    double seconds() const { return secondsSince(mStart); }
    double cpuSeconds() const { return processCpuSeconds() - mCpu; }

private:
    Clock::time_point mStart;
    double mCpu;
};

/// The last volume built, kept while the next frames' fractal and volume
/// parameters are the same and it holds the grids they ask for.
class VolumeCache {
public:
    /// The volume for `params` built with `build`: the kept one, or a new build
    /// (the old one freed first). Adds the build's time to `summary`.
    const fractal::Volume& volumeFor(const FrameParams& params, const fractal::BuildOptions& build,
                                     BatchSummary& summary, const std::function<void()>& beforeBuild)
    {
        if (mVolume && isSameVolume(mParams, params) && (mVolume->density || !build.buildDensity) &&
            (mVolume->iterations || !build.buildIterations) && (mVolume->orbitTrap || !build.orbitTrap))
            return *mVolume;
        beforeBuild();
        mVolume.reset(); // free the old grids before building the new ones
        const StageClock clock;
        mVolume = std::make_shared<fractal::Volume>(fractal::buildVolume(params.fractal, params.volume, build));
        summary.buildSeconds += clock.seconds();
        summary.buildCpuSeconds += clock.cpuSeconds();
        mParams = params;
        ++summary.volumeBuilds;
        return *mVolume;
    }

    /// The volume is no longer needed (the process ends: it goes with the exit).
    std::shared_ptr<fractal::Volume> release() { return std::move(mVolume); }

private:
    std::shared_ptr<fractal::Volume> mVolume;
    FrameParams mParams; ///< the parameters mVolume was built from
};

/// A frame whose files are being written on a thread of their own while the next
/// frame's volume builds (BatchOptions::overlapWrites). The frame counts as done
/// only once finish() has returned: a failed write throws there.
class PendingWrite {
public:
    PendingWrite() = default;
    PendingWrite(const PendingWrite&) = delete;
    PendingWrite& operator=(const PendingWrite&) = delete;
    ~PendingWrite() { wait(); } // an exception left the batch: the write ends, its error with it

    bool isActive() const { return mActive; } ///< started and not yet finished
    int frame() const { return mFrame; }
    /// Whether the writer makes (one of) these files, so that another frame must wait
    /// for it before it touches them.
    bool writes(const std::vector<std::string>& paths) const
    {
        for (const std::string& p : paths)
            if (!p.empty() && std::find(mPaths.begin(), mPaths.end(), p) != mPaths.end()) return true;
        return false;
    }

    /// Runs `write` on a new thread (or here, when `overlap` is false).
    void start(int frame, std::vector<std::string> paths, Clock::time_point frameStart, std::function<void()> write,
               bool overlap)
    {
        HAMILTON_CHECK(!isActive());
        mFrame = frame;
        mPaths = std::move(paths);
        mFrameStart = frameStart;
        mActive = true;
        mError = nullptr;
        const auto run = [this, write = std::move(write)] {
            const Clock::time_point start = Clock::now();
            try {
                if (write) write();
            } catch (...) {
                mError = std::current_exception();
            }
            mSeconds = secondsSince(start);
        };
        if (overlap) mThread = std::thread(run);
        else run();
    }

    /// Waits for the write; rethrows its error. Returns the write's wall-clock seconds
    /// and sets `frameStart` to when its frame began.
    double finish(Clock::time_point& frameStart)
    {
        wait();
        mActive = false;
        frameStart = mFrameStart;
        if (mError) std::rethrow_exception(std::exchange(mError, nullptr));
        return mSeconds;
    }

private:
    void wait()
    {
        if (mThread.joinable()) mThread.join();
    }

    std::thread mThread;
    bool mActive = false;
    int mFrame = 0;
    std::vector<std::string> mPaths;
    Clock::time_point mFrameStart;
    double mSeconds = 0;
    std::exception_ptr mError;
};

/// One run of the loop: its state and its steps (frame_loop.h numbers them).
class FrameLoop {
public:
    FrameLoop(const Scene& scene, FrameProduct& product, const BatchOptions& options)
        : mScene(scene), mProduct(product), mOptions(options),
          mFrames(options.frames.empty() ? defaultFrames(scene) : options.frames),
          mLog(options.log ? *options.log : std::cerr),
          mInterrupter(options.interrupter ? *options.interrupter : mSignals),
          // One thread (--threads 1) means one: the batch's own thread writes.
          mOverlap(options.overlapWrites && threadCount() > 1),
          mProgress(int(mFrames.size()), options.progress ? mLog : mQuiet, options.interactive)
    {
        mSummary.frames = int(mFrames.size());
    }

    BatchSummary run()
    {
        const Clock::time_point start = Clock::now();
        mLastFrameEnd = start;
        checkEveryFrame();
        try {
            for (int frame : mFrames) {
                if (mInterrupter.wasInterrupted()) break;
                try {
                    runFrame(frame);
                } catch (const Interrupted&) {
                    break;
                }
            }
            finishPending(0); // interrupted in the next frame: this one's files still complete
        } catch (const Interrupted&) {
            // A stop that reached a write: that frame is abandoned (its temporaries go).
        } catch (...) {
            // The batch fails (a scene value, the memory guard, a failed write): a frame
            // still being written ends first, and counts when its files are complete.
            try {
                finishPending(0);
            } catch (...) {
            }
            throw;
        }
        mProgress.finish();
        const bool stopped = mInterrupter.wasInterrupted();
        mSummary.interrupted = stopped && mSummary.rendered + mSummary.skipped < mSummary.frames;
        if (stopped && mInterrupter.signal() != 0) removeAllTemporaries();
        mSummary.totalSeconds = secondsSince(start);
        if (mOptions.progress) printSummary();
        if (mOptions.processEndsAfter) {
            if (auto volume = mVolumes.release()) keepUntilExit(std::move(volume));
        }
        return mSummary;
    }

private:
    /// Every frame's parameters and output paths, before the first frame's work.
    void checkEveryFrame() const
    {
        for (int frame : mFrames) {
            const FrameParams params = evaluateFrame(mScene, frame);
            validateFrame(mScene, params);
            for (const OutputFile& file : mProduct.outputs(params)) checkOutputTarget(file.path, file.kind);
        }
    }

    void runFrame(int frame)
    {
        const FrameParams params = evaluateFrame(mScene, frame);
        std::vector<std::string> outputs;
        for (const OutputFile& file : mProduct.outputs(params)) outputs.push_back(file.path);
        // A writer still at work on one of this frame's files finishes first.
        if (mPending.writes(outputs)) finishPending(0);
        if (!mPending.isActive()) mProgress.beginFrame(frame);
        const Clock::time_point frameStart = Clock::now();

        for (const std::string& path : outputs) removeStaleTemporaries(path);
        if (mOptions.resume && mProduct.isComplete(params)) {
            skip(frame);
            return;
        }
        mProduct.check(params);
        const fractal::Volume* volume = nullptr;
        const double buildSecondsBefore = mSummary.buildSeconds;
        if (const std::optional<fractal::BuildOptions> needed = mProduct.volumeFor(params)) {
            fractal::BuildOptions build = *needed;
            build.interrupter = &mInterrupter;
            const int builds = mSummary.volumeBuilds;
            volume = &mVolumes.volumeFor(params, build, mSummary, [&] {
                if (!mPending.isActive()) mProgress.update(0, "build");
                mProduct.releaseVolume();
            });
            if (mSummary.volumeBuilds != builds) warnIfCut(params, *volume);
        }
        // The previous frame's write ends before this frame makes its product.
        finishPending(frame);

        MakeContext context{mInterrupter, {}, {}, mSummary.buildSeconds - buildSecondsBefore};
        if (mOptions.interactive && mOptions.progress)
            context.progress = [this](double fraction) { mProgress.update(fraction, mProduct.stage()); };
        const StageClock clock;
        std::function<void()> write = mProduct.make(params, volume, context);
        const WriteTime& written = context.writeTime;
        mSummary.renderSeconds += clock.seconds() - written.seconds;
        mSummary.renderCpuSeconds += clock.cpuSeconds() - written.cpuSeconds;
        mSummary.writeSeconds += written.seconds;
        mSummary.writeCpuSeconds += written.cpuSeconds;

        // The rest of the writes read only what make made: they run while the next
        // frame's volume builds, unless this is the last frame (nothing to overlap with).
        const bool last = frame == mFrames.back();
        const bool overlap = mOverlap && !last && mProduct.canOverlap();
        mPending.start(frame, outputs, frameStart, std::move(write), overlap);
        if (!overlap) finishPending(0);
    }

    /// Warns, once a batch, when the frame's set reaches the faces of volume.bounds:
    /// its shape is cut there, which a user who framed it tightly does not see.
    void warnIfCut(const FrameParams& params, const fractal::Volume& volume)
    {
        if (mWarnedCut) return;
        const std::vector<std::string> faces = fractal::cutFaces(volume);
        if (faces.empty()) return;
        mWarnedCut = true;
        std::string list;
        for (const std::string& f : faces) list += (list.empty() ? "" : ", ") + f;
        const auto [lo, hi] = fractal::containingBounds(params.fractal, params.volume);
        mLog << "hamilton: warning: frame " << params.frame << ": the set is cut by volume.bounds at its " << list
             << (faces.size() == 1 ? " face" : " faces") << "; bounds that hold all of it: [[" << formatNumber(lo.x)
             << ", " << formatNumber(lo.y) << ", " << formatNumber(lo.z) << "], [" << formatNumber(hi.x) << ", "
             << formatNumber(hi.y) << ", " << formatNumber(hi.z) << "]]\n";
    }

    /// A frame complete on disk (resume).
    void skip(int frame)
    {
        finishPending(frame);
        ++mSummary.skipped;
        mSummary.lastFrame = frame;
        mLastFrameEnd = Clock::now();
        mProgress.endFrame(0, "complete on disk, skipped");
        if (!mOptions.progress) return;
        if (const char* label = mProduct.label(); *label)
            mLog << "hamilton: " << label << "frame " << frame << ": complete on disk, skipped\n";
    }

    /// The pending frame's files are complete: it counts as done and gets its line.
    /// Throws the write's error. `current` (0: none) is the frame whose line was held
    /// back while the write ran; it is begun again.
    void finishPending(int current)
    {
        if (!mPending.isActive()) return;
        const StageClock clock;
        Clock::time_point frameStart;
        const int frame = mPending.frame();
        mSummary.writeSeconds += mPending.finish(frameStart);
        mSummary.writeCpuSeconds += clock.cpuSeconds();
        ++mSummary.rendered;
        mSummary.lastFrame = frame;
        const Clock::time_point end = Clock::now();
        const double frameSeconds = std::chrono::duration<double>(end - std::max(frameStart, mLastFrameEnd)).count();
        mLastFrameEnd = end;
        mSummary.frameSeconds.emplace_back(frame, frameSeconds);
        if (current != 0) mProgress.beginFrame(frame); // the line names the written frame
        mProgress.endFrame(frameSeconds);
        mProduct.report(frame, mLog);
        if (current != 0) mProgress.beginFrame(current);
    }

    void printSummary() const
    {
        mLog << "hamilton: " << mProduct.label();
        describe(mLog, mSummary, mProduct.doneWord(), mProduct.stage());
        mLog << "\n";
    }

    const Scene& mScene;
    FrameProduct& mProduct;
    const BatchOptions& mOptions;
    const std::vector<int> mFrames;
    std::ostream& mLog;
    std::ostringstream mQuiet;
    const StopSignals mStopSignals{mOptions.handleSignals};
    const SignalInterrupter mSignals;
    const Interrupter& mInterrupter;
    const bool mOverlap;
    BatchSummary mSummary;
    Progress mProgress;
    VolumeCache mVolumes;
    // The frame being written (reading what make made) while the next one builds;
    // declared last, so that its destructor waits for the writer first.
    PendingWrite mPending;
    Clock::time_point mLastFrameEnd;
    bool mWarnedCut = false; ///< the cut-by-bounds warning was given
};

} // namespace

void WriteTime::measure(const std::function<void()>& write)
{
    const StageClock clock;
    write();
    seconds += clock.seconds();
    cpuSeconds += clock.cpuSeconds();
}

BatchSummary runFrames(const Scene& scene, FrameProduct& product, const BatchOptions& options)
{
    return FrameLoop(scene, product, options).run();
}

} // namespace hamilton::batch
