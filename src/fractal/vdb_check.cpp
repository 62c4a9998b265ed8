#include "fractal/vdb_check.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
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
class DescriptorReader : public openvdb::io::Archive {
public:
    std::optional<std::string> check(std::istream& is, std::int64_t fileSize, const std::vector<std::string>& required)
    {
        readHeader(is);
        setFormatVersion(is);
        setLibraryVersion(is);
        setDataCompression(is);
        if (!inputHasGridOffsets()) return std::string("it has no grid offsets (an OpenVDB file older than 2.0)");
        openvdb::MetaMap meta;
        meta.readMeta(is);
        if (!is) return std::string("its metadata is cut short");
        const std::int32_t count = readGridCount(is);
        if (!is || count < 0) return std::string("its grid count is missing");
        std::set<std::string> names;
        for (std::int32_t i = 0; i < count; ++i) {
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
