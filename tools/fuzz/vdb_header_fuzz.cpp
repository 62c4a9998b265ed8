// Fuzz target: the VDB header check of `--resume` and `farm status`
// (fractal::vdbFileProblem, fractal/vdb_check.h).
//
// Input: the bytes of a file named volume.vdb. Expected: a reason or nothing,
// never an exception (the check catches them), a sanitizer report, a leak, or an
// allocation above libFuzzer's -malloc_limit_mb (the check reads kilobytes).
//
// Retargeting: checkVdb below is the one place that names the code under test.
// Without fractal/vdb_check.h it falls back to the metadata read (readVdbMetadata),
// the part of the readers that a header check would replace. The full readers
// have their own target, vdb_read_fuzz.cpp.
//
// OpenVDB's I/O (io::Archive, GridDescriptor, MetaMap) lives in Debian's
// uninstrumented libopenvdb.so, so libFuzzer's coverage counts little of the
// parsing: the search is mostly blind there.
//
// fuzz-links: hamilton_fractal

#include "fuzz_input.h"

#include "fractal/volume.h"
#include "util/error.h"

#if __has_include("fractal/vdb_check.h")
#include "fractal/vdb_check.h"
#define HAMILTON_FUZZ_VDB_CHECK 1
#endif

using namespace hamilton;

namespace {

/// The code under test: the check of the file at `path`, as batch.cpp asks it.
void checkVdb(const std::string& path)
{
#ifdef HAMILTON_FUZZ_VDB_CHECK
    (void)fractal::vdbFileProblem(path, {"surface", "density", "iterations"});
#else
    (void)fractal::readVdbMetadata(path);
#endif
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    openvdb::initialize();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static fuzz::TemporaryFile file(".vdb");
    const std::string& path = file.write(data, size);
    try {
        checkVdb(path);
    } catch (const Error&) {
        // rejected with a message: fine
    }
    return 0;
}
