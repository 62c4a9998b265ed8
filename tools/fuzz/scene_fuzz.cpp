// Fuzz target: the TOML scene loader with `--set` overrides (core/scene.h).
//
// Input: the scene text, then each override after a NUL byte:
//   "[fractal]\nslice = 0.5\n" NUL "render.width=16" NUL "light[1].position=[1,2,3]"
// Expected: a Scene or a hamilton::Error (SceneError, ValueError). Then, for a scene
// that loads, what scene.h promises: toToml prints it back as a scene that loads
// and prints the same ("parseScene(toToml(s)) gives s again"), and the frames at
// and around both ends and the middle of the animation range evaluate. Anything
// else (another exception, a sanitizer report, a leak, a broken round trip) is a
// finding.
//
// fuzz-links: hamilton_core

#include "fuzz_input.h"

#include "core/scene.h"
#include "util/error.h"

#include <algorithm>

using namespace hamilton;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::vector<std::string> parts = fuzz::splitInput(data, size, '\0');
    const std::string text = parts.front();
    const std::vector<std::string> overrides(parts.begin() + 1, parts.end());

    Scene scene;
    try {
        scene = parseScene(text, "fuzz.toml", overrides, "fuzz-dir");
    } catch (const Error&) {
        return 0; // rejected with a message: fine
    }

    const std::string printed = toToml(scene);
    Scene again;
    try {
        again = parseScene(printed, "printed.toml");
    } catch (const Error& e) {
        fuzz::invariantFailed(std::string("toToml printed a scene that does not load: ") + e.what() + "\n" + printed);
    }
    if (toToml(again) != printed)
        fuzz::invariantFailed("toToml(parseScene(toToml(s))) differs from toToml(s):\n" + printed + "\n---\n" +
                              toToml(again));
    if (sceneHash(again) != sceneHash(scene)) fuzz::invariantFailed("sceneHash changed in the round trip");

    // The frames a render would evaluate: both ends, the middle, and one either side.
    const Animation& a = scene.animation;
    const long long mid = (static_cast<long long>(a.firstFrame) + a.lastFrame) / 2;
    for (long long frame : {static_cast<long long>(a.firstFrame) - 1, static_cast<long long>(a.firstFrame), mid,
                            static_cast<long long>(a.lastFrame), static_cast<long long>(a.lastFrame) + 1}) {
        (void)evaluateFrame(scene, int(frame));
    }
    if (!isSameVolume(evaluateFrame(scene, a.firstFrame), evaluateFrame(again, a.firstFrame)))
        fuzz::invariantFailed("the printed scene builds another volume at frame " + std::to_string(a.firstFrame));
    return 0;
}
