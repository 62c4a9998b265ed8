#pragma once
/// \file parallel.h
/// The one project header through which Hamilton uses TBB.

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <memory>

namespace hamilton {

/// Limits TBB to `threads` worker threads for the lifetime of the object
/// (`--threads N`); 0 leaves TBB's default (every core).
class ThreadLimit {
public:
    explicit ThreadLimit(int threads)
    {
        if (threads > 0)
            mControl = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, size_t(threads));
    }

private:
    std::unique_ptr<tbb::global_control> mControl;
};

/// The number of threads TBB will use now.
inline int threadCount()
{
    return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

} // namespace hamilton
