#pragma once
/// \file cpu.h
/// What this CPU and its OS run of the instruction sets the SIMD paths choose between
/// at run time: one answer for the whole program (the VDB writer's F16C and AVX
/// paths, the brick march's 8-lane object, the direct tracer's orbit batches).

namespace hamilton::util {

/// Each set usable only where the CPU has it and the OS saves its registers (XCR0:
/// YMM for AVX, AVX2 and F16C; ZMM and the opmasks for AVX-512F).
struct CpuFeatures {
    bool avx = false;
    bool avx2 = false;
    bool f16c = false;
    bool avx512f = false;
};

/// This machine's features, read once from cpuid and XCR0 (clang 14's
/// __builtin_cpu_supports has no "f16c", so all of them come from here).
const CpuFeatures& cpuFeatures();

} // namespace hamilton::util
