#include "util/check.h"

#include <cstdio>
#include <cstdlib>

namespace hamilton::detail {

void checkFailed(const char* expression, const char* file, int line) noexcept
{
    std::fprintf(stderr, "hamilton: check failed: %s at %s:%d\n", expression, file, line);
    std::fflush(stderr);
    std::abort();
}

} // namespace hamilton::detail
