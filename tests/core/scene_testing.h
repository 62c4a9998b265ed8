#pragma once
/// \file scene_testing.h
/// Shared by the scene tests (scene_test.cpp, output_layers_test.cpp).

#include "core/scene.h"

#include <string>
#include <vector>

namespace hamilton::testing {

/// The message of the SceneError thrown by parsing `text` (with `overrides`), or
/// "(no error)".
inline std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {})
{
    try {
        parseScene(text, "scene.toml", overrides);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

} // namespace hamilton::testing
