#pragma once
/// \file sequence.h
/// The frame sequence that both `hamilton farm` subcommands work on: a scene file,
/// a frame list and output patterns, loaded once and with every path made
/// absolute (the scripts run on other nodes, from another directory).

#include "core/scene.h"

#include <string>
#include <vector>

namespace hamilton::farm {

/// `path` made absolute against the working directory and normalised ("a/../b" → "b").
std::string absolutePath(const std::string& path);

/// What a `hamilton farm` command is given, as given.
struct SequenceRequest {
    std::string scene;                   ///< the scene file
    std::string frames;                  ///< frame list; "" for the scene's animation
    std::string output;                  ///< EXR frame pattern
    std::string vdb;                     ///< VDB frame pattern; "" for the scene's output.vdb
    std::vector<std::string> overrides;  ///< `--set` values, "key=value"
};

/// A loaded request.
struct Sequence {
    Scene scene;
    std::string sceneFile;  ///< the scene file, absolute
    std::string hash;       ///< sceneHash(scene)
    std::vector<int> frames;
    std::string frameText;  ///< the frame list as passed on (compact)
    std::string output;     ///< the EXR pattern, absolute
    std::string vdb;        ///< the VDB pattern, absolute (the request's, else the scene's); "" for none
};

/// Loads the scene (with overrides) and the frame list of `request`. Throws as
/// loadScene and parseFrameList.
Sequence loadSequence(const SequenceRequest& request);

} // namespace hamilton::farm
