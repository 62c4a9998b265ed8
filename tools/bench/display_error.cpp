// display_error REFERENCE IMAGE...: the display-space error of each IMAGE against
// REFERENCE (image::displayError: sRGB over black, in 1/255, over the pixels the
// reference covers): one line per image, "RMS P99BLOCK IMAGE".
// display_error --motion REF1 REF2 IMAGE1 IMAGE2: what changes between two frames
// beyond the real motion: the RMS over the pixels either reference covers of
// (IMAGE2 − IMAGE1) − (REF2 − REF1), each term in display sRGB, in 1/255.
// For bench_quality.sh.

#include "image/compare.h"
#include "image/image_io.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>

using hamilton::image::FloatImage;

namespace {

double motionError(const FloatImage& r1, const FloatImage& r2, const FloatImage& i1, const FloatImage& i2)
{
    const FloatImage* all[4] = {&r1, &r2, &i1, &i2};
    for (const FloatImage* f : all)
        if (f->width != r1.width || f->height != r1.height) throw std::runtime_error("the frames differ in size");
    const char* names[3] = {"R", "G", "B"};
    double sum = 0;
    std::size_t count = 0;
    const int a1 = r1.channelIndex("A"), a2 = r2.channelIndex("A");
    for (int y = 0; y < r1.height; ++y)
        for (int x = 0; x < r1.width; ++x) {
            if (a1 >= 0 && a2 >= 0 && !(r1.at(x, y, a1) > 0 || r2.at(x, y, a2) > 0)) continue;
            for (const char* name : names) {
                double v[4];
                for (int k = 0; k < 4; ++k) {
                    const int c = all[k]->channelIndex(name);
                    if (c < 0) throw std::runtime_error(std::string("no channel ") + name);
                    v[k] = 255.0 * double(hamilton::image::srgbEncode(all[k]->at(x, y, c)));
                }
                const double d = (v[3] - v[2]) - (v[1] - v[0]);
                sum += d * d;
                ++count;
            }
        }
    return count ? std::sqrt(sum / double(count)) : 0.0;
}

} // namespace

int main(int argc, char** argv)
{
    using namespace hamilton::image;
    try {
        if (argc == 6 && std::strcmp(argv[1], "--motion") == 0) {
            std::printf("%.2f\n", motionError(readImage(argv[2]), readImage(argv[3]), readImage(argv[4]),
                                              readImage(argv[5])));
            return 0;
        }
        if (argc < 3) {
            std::fprintf(stderr, "usage: display_error REFERENCE IMAGE... | --motion REF1 REF2 IMAGE1 IMAGE2\n");
            return 2;
        }
        const FloatImage reference = readImage(argv[1]);
        for (int i = 2; i < argc; ++i) {
            const DisplayError e = displayError(reference, readImage(argv[i]));
            std::printf("%.2f %.2f %s\n", e.rms, e.p99Block, argv[i]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "display_error: %s\n", e.what());
        return 1;
    }
    return 0;
}
