#include "image/oiio_door.h"

#include "image/png_structure.h"

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/format.h"
#include "util/memory.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#ifndef HAMILTON_MODULE_DIR
#define HAMILTON_MODULE_DIR ""
#endif

namespace hamilton::image::oiio {

namespace {

constexpr const char* kModuleName = "libhamilton_oiio.so";

std::atomic<bool> gOpened{false};

/// Where the module may be, in the order of oiio_door.h.
std::vector<std::string> candidates()
{
    std::vector<std::string> paths;
    if (const char* env = std::getenv("HAMILTON_OIIO_MODULE"); env && *env) paths.emplace_back(env);
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        paths.push_back((self.parent_path() / kModuleName).string());
        paths.push_back((self.parent_path().parent_path() / "lib" / "hamilton" / kModuleName).string());
    }
    if (*HAMILTON_MODULE_DIR) paths.push_back((std::filesystem::path(HAMILTON_MODULE_DIR) / kModuleName).string());
    return paths;
}

const Door* open(std::string& failure)
{
    for (const std::string& path : candidates()) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) {
            failure += "\n  " + path + ": not there";
            continue;
        }
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* why = dlerror();
            failure += "\n  " + path + ": " + (why ? why : "dlopen failed");
            continue;
        }
        using Entry = const Door* (*)();
        auto entry = reinterpret_cast<Entry>(dlsym(handle, kDoorSymbol));
        const Door* d = entry ? entry() : nullptr;
        if (!d || d->version != kDoorVersion || d->size != sizeof(Door)) {
            failure += "\n  " + path + ": not a module of this version of hamilton (rebuild it)";
            dlclose(handle);
            continue;
        }
        return d;  // never closed: OpenImageIO keeps threads and plugins
    }
    return nullptr;
}

} // namespace

const Door& door()
{
    static std::once_flag once;
    static const Door* opened = nullptr;
    static std::string failure;
    std::call_once(once, [] {
        opened = open(failure);
        gOpened = opened != nullptr;
    });
    if (!opened)
        throw IoError("cannot load OpenImageIO, which this needs: " + std::string(kModuleName) +
                      " was not found or did not load; looked in:" + failure);
    return *opened;
}

void writeChecked(AtomicOutput& out, const WriteSpec& spec, const float* pixels)
{
    const Door& d = door();
    // Encoded in memory and written here: a codec that writes a file itself may
    // miss a failed write(2) (libpng) or end the process on one (libjpeg's "Output
    // file write error --- out of disk space?" exits 1), so no library writes to
    // the disk; writeBytes checks every write(2) and says the system's words.
    std::string format;
    bool alpha = false;
    if (const std::string failure = d.writerFor(out.path(), format, alpha); !failure.empty()) out.fail(failure);
    if (format == "tiff") {
        // OIIO 2.4's TIFF writer through an IOProxy leaves out the ImageLength field
        // (the file does not read back); libtiff reports a failed write(2) as an
        // error, so TIFF writes its temporary itself, and the read-back below checks it.
        if (const std::string failure = d.write(out.temporaryPath(), spec, pixels); !failure.empty())
            out.fail(failure);
    } else {
        std::vector<unsigned char> bytes;
        if (const std::string failure = d.encode(format, spec, pixels, bytes); !failure.empty()) out.fail(failure);
        out.writeBytes(bytes.data(), bytes.size());
    }
    FloatImage back;
    Header header;
    const std::string failure = readPixelsWithin(out.temporaryPath(), back, header);
    if (!failure.empty() || back.width != spec.width || back.height != spec.height ||
        back.channels.size() != spec.channels.size())
        out.fail("the written file does not read back" + (failure.empty() ? std::string() : ": " + failure));
    out.commit();
}

std::string readPixelsWithin(const std::string& path, FloatImage& image, Header& header)
{
    const Door& d = door();
    if (std::string failure = d.readHeader(path, header); !failure.empty()) return failure;
    const double bytes = double(header.width) * double(header.height) * double(header.channels.size()) * sizeof(float);
    const double limit = double(defaultMemoryLimitBytes());
    if (bytes > limit)
        return "it declares " + std::to_string(header.width) + "x" + std::to_string(header.height) + " pixels of " +
               std::to_string(header.channels.size()) + " channels, " + formatBytes(bytes) +
               " as float, above the limit of " + formatBytes(limit) + " (half the physical memory)";
    if (header.format == "png")
        if (std::string problem = pngStructureProblem(path); !problem.empty()) return problem;
    return d.readPixels(path, image, header);
}

bool doorOpened() { return gOpened; }

} // namespace hamilton::image::oiio
