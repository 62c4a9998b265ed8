#pragma once
/// \file output_kind.h
/// What an output may replace. Scene files travel between artists, so a name in
/// one (`output.vdb = "../important.txt"`) must not replace a file that is not
/// ours: every output has a kind, its name must end in one of the kind's
/// extensions, and an existing file there is replaced only when it is empty or,
/// judged by its first bytes (its magic), of the same kind. That is how a
/// re-render or `--resume` replaces its own frames. AtomicOutput checks it when
/// it is made and again just before its rename; the batches check every frame's
/// outputs before the first frame's work.

#include <string>

namespace hamilton {

enum class OutputKind {
    Volume,   ///< OpenVDB (.vdb)
    Image,    ///< a picture: .exr .png .jpg .jpeg .tif .tiff .hdr .tga .webp .bmp .ppm .pnm
    Mesh,     ///< .ply .obj .stl
    Movie,    ///< .mp4 .mov (ISO base media) .mkv (Matroska)
    Json,     ///< .json
    Html,     ///< .html .htm
    Script,   ///< a shell script (any name; starts "#!")
    Summary,  ///< `farm status --summary` text (any name; starts "scene: ")
};

/// The kind as messages name it, with its extensions: "an OpenVDB volume (.vdb)".
std::string describeKind(OutputKind kind);

/// What the first bytes of `head` (the start of a file of `size` bytes; `tail`
/// its last 18 bytes, for TGA's footer) are: "an OpenEXR image", "a PNG image",
/// "an OpenVDB volume", "a PLY mesh", "text", "binary data", ...
std::string identifyContents(const std::string& head, const std::string& tail, unsigned long long size);

/// Whether those bytes are a file of `kind`.
bool contentsAreKind(const std::string& head, const std::string& tail, unsigned long long size, OutputKind kind);

/// Throws IoError "cannot write 'PATH': ..." unless `path` may receive a file of
/// `kind`: it is not a directory or device (checkOutputPath), its extension is
/// one of the kind's (case-insensitive), and a file already there is empty or of
/// `kind` by its first bytes. The message names what was found and what was
/// expected.
void checkOutputTarget(const std::string& path, OutputKind kind);

} // namespace hamilton
