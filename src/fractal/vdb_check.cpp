#include "fractal/vdb_check.h"

#include "util/input_file.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/io.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <fstream>
#include <set>

namespace hamilton::fractal {

namespace {

/// OpenVDB's archive reader, used only for what io::File::open reads before the
/// grids: the header, the stream tags it implies, the file metadata and the
/// grid descriptors. (File::open would do the same but skips from descriptor to
/// descriptor without checking that the file holds the grids in between.)
/// Reads a 32-bit length and skips that many bytes, when the file holds them.
/// OpenVDB's readers allocate a string of the length they read before reading
/// it, so a cut-short or random file would make them allocate gigabytes; the
/// records are walked first with these bounded skips, then read for real.
bool skipRecord(std::istream& is, std::int64_t fileSize)
{
    std::uint32_t n = 0;
    if (!is.read(reinterpret_cast<char*>(&n), sizeof n)) return false;
    const std::int64_t at = std::int64_t(is.tellg());
    if (at < 0 || std::int64_t(n) > fileSize - at) return false;
    is.seekg(std::int64_t(n), std::ios::cur);
    return bool(is);
}

/// Reads a 32-bit length and then that many bytes into `out`, when the file holds them.
bool readRecord(std::istream& is, std::int64_t fileSize, std::string& out)
{
    std::uint32_t n = 0;
    if (!is.read(reinterpret_cast<char*>(&n), sizeof n)) return false;
    const std::int64_t at = std::int64_t(is.tellg());
    if (at < 0 || std::int64_t(n) > fileSize - at) return false;
    out.resize(n);
    return n == 0 || bool(is.read(&out[0], std::streamsize(n)));
}

/// Reads past the file metadata as MetaMap::readMeta does (a count, then per
/// entry a name, a type name and the value: a sized record, except that a
/// registered fixed-size type reads its own size whatever the record says),
/// with every length checked against the file. False when it does not fit.
bool skipMetadata(std::istream& is, std::int64_t fileSize)
{
    std::int32_t count = 0;
    if (!is.read(reinterpret_cast<char*>(&count), sizeof count) || count < 0 || std::int64_t(count) * 12 > fileSize)
        return false;
    std::string name, type;
    for (std::int32_t i = 0; i < count; ++i) {
        if (!readRecord(is, fileSize, name) || !readRecord(is, fileSize, type)) return false;
        // The value's record: a 32-bit size, then the value. Fixed-size typed values
        // (float, int, vectors…) read their own size whatever the record says;
        // strings, unknown types and the variable-length delayed-load metadata
        // read the record's size, which must fit in the file.
        const bool variable = type == openvdb::StringMetadata::staticTypeName() ||
                              type == openvdb::io::DelayedLoadMetadata::staticTypeName() ||
                              !openvdb::Metadata::isRegisteredType(type);
        if (variable) {
            if (!skipRecord(is, fileSize)) return false;
        } else {
            openvdb::Metadata::createMetadata(type)->read(is); // sizeof(T) bytes
            if (!is) return false;
        }
    }
    return true;
}

/// Whether a grid descriptor's strings (unique name, type, and the instance
/// parent from file format 216 on) fit in the file.
bool descriptorFits(std::istream& is, std::int64_t fileSize)
{
    const std::streampos start = is.tellg();
    const int strings = openvdb::io::getFormatVersion(is) >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING ? 3 : 2;
    bool ok = true;
    for (int i = 0; ok && i < strings; ++i) ok = skipRecord(is, fileSize);
    is.clear();
    is.seekg(start);
    return ok;
}

class DescriptorReader : public openvdb::io::Archive {
public:
    std::optional<std::string> check(std::istream& is, std::int64_t fileSize, const std::vector<std::string>& required)
    {
        readHeader(is);
        setFormatVersion(is);
        setLibraryVersion(is);
        setDataCompression(is);
        if (!inputHasGridOffsets()) return std::string("it has no grid offsets (an OpenVDB file older than 2.0)");
        if (!skipMetadata(is, fileSize)) return std::string("its metadata is cut short or corrupt");
        const std::int32_t count = readGridCount(is);
        if (!is || count < 0 || std::int64_t(count) * 36 > fileSize) return std::string("its grid count is missing");
        std::set<std::string> names;
        for (std::int32_t i = 0; i < count; ++i) {
            if (!descriptorFits(is, fileSize))
                return "the descriptor of grid " + std::to_string(i + 1) + " of " + std::to_string(count) +
                       " is cut short or corrupt";
            openvdb::io::GridDescriptor gd;
            gd.read(is);
            if (!is) return "the descriptor of grid " + std::to_string(i + 1) + " of " + std::to_string(count) +
                            " is cut short";
            if (gd.getEndPos() > fileSize || gd.getGridPos() > gd.getEndPos())
                return "grid '" + gd.gridName() + "' ends at byte " + std::to_string(gd.getEndPos()) +
                       " but the file has " + std::to_string(fileSize) + " bytes (cut short)";
            names.insert(gd.gridName());
            gd.seekToEnd(is);
        }
        for (const std::string& name : required)
            if (!names.count(name)) return "it has no grid '" + name + "'";
        return std::nullopt;
    }
};

} // namespace

std::optional<std::string> vdbFileProblem(const std::string& path, const std::vector<std::string>& requiredGrids)
{
    openvdb::initialize();
    // Asked before opening: opening a FIFO for reading blocks until a writer comes.
    if (const std::optional<std::string> what = notRegularFile(path)) return "it " + *what;
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return std::string("it cannot be opened");
    const std::int64_t size = std::int64_t(in.tellg());
    if (size <= 0) return std::string("it is empty");
    in.seekg(0);
    try {
        DescriptorReader reader;
        return reader.check(in, size, requiredGrids);
    } catch (const std::exception& e) {
        return std::string("it is not a readable VDB file (") + e.what() + ")";
    }
}

} // namespace hamilton::fractal
