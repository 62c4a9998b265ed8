// bench_denoise: what the denoiser (render.denoise, render/denoise.h) costs. The
// shipped classic scene (scenes/classic.toml: 1 sample, adaptive rounds up to 16,
// soft light and sky) rendered in this process at 640×360 and 1920×1080 with the
// denoiser off and on, alternately, on the same volume; it prints the median wall time
// of each, the difference (the denoiser and its planes) and the ratio on/off. The
// whole command's figures are bench_quality.sh's (with the picture's error).
//
//   build/bench/bench_denoise [--threads N] [--repeat R]

#include "core/scene.h"
#include "util/parallel.h"
#include "fractal/volume.h"
#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace hamilton;

namespace {

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

} // namespace

int main(int argc, char** argv)
{
    int threads = 0, repeat = 5;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
        else {
            std::fprintf(stderr, "usage: bench_denoise [--threads N] [--repeat R]\n");
            return 2;
        }
    }
    ThreadLimit limit(threads);
    const Scene scene = loadScene(HAMILTON_SOURCE_DIR "/scenes/classic.toml");
    const FrameParams base = evaluateFrame(scene, 1);
    const fractal::Volume volume = fractal::buildVolume(base.fractal, base.volume);
    std::printf("bench_denoise: scenes/classic.toml, %d threads, median of %d alternating runs\n", threadCount(),
                repeat);
    std::printf("  %-10s %10s %10s %10s %8s\n", "size", "off s", "on s", "on - off", "on/off");
    for (const auto& [w, h] : {std::pair{640, 360}, std::pair{1920, 1080}}) {
        FrameParams p = base;
        p.render.width = w;
        p.render.height = h;
        std::vector<double> off, on;
        render::SceneCache cache; // the Embree scene once, as a batch keeps it
        render::RenderOptions options;
        options.sceneCache = &cache;
        for (int r = 0; r <= repeat; ++r) { // run 0 warms up
            for (const bool denoise : {false, true}) {
                p.render.denoise = denoise;
                const double t0 = now();
                const render::Framebuffer fb = render::renderFrame(p, &volume, options);
                const double t = now() - t0;
                if (r > 0) (denoise ? on : off).push_back(t);
                if (denoise && !fb.denoised) {
                    std::fprintf(stderr, "bench_denoise: the frame was not denoised\n");
                    return 1;
                }
            }
        }
        const double a = median(off), b = median(on);
        std::printf("  %4dx%-5d %10.3f %10.3f %10.3f %8.3f\n", w, h, a, b, b - a, b / a);
    }
    return 0;
}
