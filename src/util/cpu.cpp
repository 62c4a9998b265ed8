/// \file cpu.cpp
/// cpuFeatures (cpu.h) from cpuid leaves 1 and 7 and XCR0.

#include "util/cpu.h"

#include <cpuid.h>

namespace hamilton::util {

namespace {

CpuFeatures detect()
{
    CpuFeatures f;
    unsigned a = 0, b = 0, c = 0, d = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return f;
    const bool osxsave = c & (1u << 27);
    if (!osxsave) return f; // no xgetbv: the OS saves no wide registers
    const unsigned leaf1c = c;
    unsigned lo = 0, hi = 0;
    __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    const bool ymm = (lo & 0x6u) == 0x6u;    // SSE and AVX state
    const bool zmm = (lo & 0xe6u) == 0xe6u;  // and the opmask, ZMM_Hi256 and Hi16_ZMM state
    f.avx = ymm && (leaf1c & (1u << 28));
    f.f16c = f.avx && (leaf1c & (1u << 29));
    if (__get_cpuid_count(7, 0, &a, &b, &c, &d)) {
        f.avx2 = f.avx && (b & (1u << 5));
        f.avx512f = zmm && (b & (1u << 16));
    }
    return f;
}

} // namespace

const CpuFeatures& cpuFeatures()
{
    static const CpuFeatures features = detect();
    return features;
}

} // namespace hamilton::util
