#pragma once
/// \file render_threads.h
/// A frame rendered on exactly `threads` threads, for the determinism tests.
/// ThreadLimit alone only caps TBB: its default arena has one slot per core, so a
/// count above the cores would run on fewer (and "all threads" on a one-core runner
/// compares a render with itself); an arena of `threads` slots runs them all.

#include "util/parallel.h"
#include "render/renderer.h"

namespace hamilton::render::testing {

inline Framebuffer renderOnThreads(const FrameParams& params, const fractal::Volume* volume, int threads)
{
    const ThreadLimit limit(threads);
    tbb::task_arena arena(threads);
    Framebuffer fb;
    arena.execute([&] { fb = renderFrame(params, volume); });
    return fb;
}

} // namespace hamilton::render::testing
