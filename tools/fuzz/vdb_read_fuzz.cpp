// Fuzz target: reading a `.vdb` file back (fractal/volume.h: readVdbMetadata,
// readVdb; used by tests so far, and by whatever reads cached volumes later).
//
// Input: the bytes of a file named volume.vdb. Expected: values or an IoError
// (volume.h: "Throws IoError"); another exception, a sanitizer report, a leak or an
// allocation above libFuzzer's -malloc_limit_mb is a finding.
//
// OpenVDB's I/O (io::File, Archive) and the FloatGrid instantiations live in
// Debian's uninstrumented libopenvdb.so, so libFuzzer's coverage counts little of
// the parsing; the tree reading (readTopology, readBuffers) is instrumented, being
// templates compiled here.
//
// fuzz-links: hamilton_fractal

#include "fuzz_input.h"

#include "fractal/volume.h"
#include "util/error.h"

using namespace hamilton;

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
        (void)fractal::readVdbMetadata(path);
        const fractal::Volume volume = fractal::readVdb(path);
        (void)volume.surface->activeVoxelCount();
    } catch (const Error&) {
        // rejected with a message: fine
    }
    return 0;
}
