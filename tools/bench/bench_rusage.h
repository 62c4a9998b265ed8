#pragma once
/// \file bench_rusage.h
/// Process resource figures the benchmarks print (Linux getrusage).

#include <sys/resource.h>

namespace hamilton::bench {

/// CPU seconds (user + system) of this process's threads (RUSAGE_SELF) or of its
/// waited-for children (RUSAGE_CHILDREN).
inline double cpuSeconds(int who = RUSAGE_SELF)
{
    rusage u{};
    getrusage(who, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Peak resident set size so far, MiB (ru_maxrss is in KiB on Linux).
inline double peakRssMiB(int who = RUSAGE_SELF)
{
    rusage u{};
    getrusage(who, &u);
    return double(u.ru_maxrss) / 1024.0;
}

} // namespace hamilton::bench
