// display_error REFERENCE IMAGE...: the display-space error of each IMAGE against
// REFERENCE (image::displayError: sRGB over black, in 1/255, over the pixels the
// reference covers): one line per image, "RMS P99BLOCK IMAGE". For bench_quality.sh.

#include "image/compare.h"
#include "image/image_io.h"
#include "util/error.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: display_error REFERENCE IMAGE...\n");
        return 2;
    }
    try {
        const hamilton::image::FloatImage reference = hamilton::image::readImage(argv[1]);
        for (int i = 2; i < argc; ++i) {
            const hamilton::image::DisplayError e =
                hamilton::image::displayError(reference, hamilton::image::readImage(argv[i]));
            std::printf("%.2f %.2f %s\n", e.rms, e.p99Block, argv[i]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "display_error: %s\n", e.what());
        return 1;
    }
    return 0;
}
