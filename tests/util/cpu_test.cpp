#include "util/cpu.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace hamilton {
namespace {

/// The "flags" of /proc/cpuinfo's first processor: the kernel's own reading of
/// cpuid, with the sets it does not save the registers of cleared.
std::set<std::string> procCpuFlags()
{
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("flags", 0) != 0) continue;
        std::istringstream words(line.substr(line.find(':') + 1));
        std::set<std::string> flags;
        for (std::string w; words >> w;) flags.insert(w);
        return flags;
    }
    return {};
}

TEST(CpuFeatures, AgreeWithTheKernelsFlags)
{
    const std::set<std::string> flags = procCpuFlags();
    if (flags.empty()) GTEST_SKIP() << "no /proc/cpuinfo flags on this system";
    const util::CpuFeatures& f = util::cpuFeatures();
    EXPECT_EQ(f.avx, flags.count("avx") == 1);
    EXPECT_EQ(f.avx2, flags.count("avx2") == 1);
    EXPECT_EQ(f.f16c, flags.count("f16c") == 1);
    EXPECT_EQ(f.avx512f, flags.count("avx512f") == 1);
}

TEST(CpuFeatures, AgreeWithTheCompilersBuiltin)
{
    // __builtin_cpu_supports: the compiler runtime's own cpuid and XCR0 reading (no
    // "f16c" in clang 14, hence cpu.h), for the sets it knows.
    __builtin_cpu_init();
    const util::CpuFeatures& f = util::cpuFeatures();
    EXPECT_EQ(f.avx, bool(__builtin_cpu_supports("avx")));
    EXPECT_EQ(f.avx2, bool(__builtin_cpu_supports("avx2")));
    EXPECT_EQ(f.avx512f, bool(__builtin_cpu_supports("avx512f")));
}

TEST(CpuFeatures, WiderSetsImplyTheNarrower)
{
    const util::CpuFeatures& f = util::cpuFeatures();
    EXPECT_TRUE(f.avx || !(f.avx2 || f.f16c));
    EXPECT_EQ(&f, &util::cpuFeatures()); // read once
}

} // namespace
} // namespace hamilton
