// One build of the batched kernel (julia_batch.cpp compiled for one -march, no
// clones) over 1.28 million points of the classic set's box, for every SIMD formula
// (quaternion and hypercomplex z² and z³),
// surface mode and orbit trap, in float and double: prints one FNV-1a hash of the
// results per case. kernel_clones_test.sh runs the AVX2 and AVX-512 builds and
// requires the same hashes (the clones must agree bitwise).

#include "core/params.h"
#include "fractal/julia.h"
#include "fractal/julia_batch.h"
#include "util/hash.h"

#include <cstdio>

using namespace hamilton;
using namespace hamilton::fractal;

namespace {

template <class T>
std::uint64_t hashOfCase(bool cube, bool hyper, bool escape, int trap)
{
    FractalParams f;
    f.c = Quatd(-0.291, -0.399, 0.339, 0.437);
    f.maxIterations = 10;
    f.formula = cube ? Formula::Z3 : Formula::Z2;
    if (hyper) { // the hypercomplex sqr and cube (fractal/hypercomplex.h): SIMD formulas too
        f.algebra = Algebra::Hypercomplex;
        f.c = Quatd(-0.56, 0.425, 0.325, -0.44);
    }
    f.surface = escape ? SurfaceMode::Escape : SurfaceMode::Distance;
    KernelParams<T> k = KernelParams<T>::make(f);
    if (trap) {
        OrbitTrap t;
        t.isPlane = trap == 2;
        t.point = Quatd(0.1, 0.2, 0.3, 0.4);
        k.setTrap(t);
    }
    std::uint64_t hash = kFnv1aOffset;
    const auto add = [&hash](const T* values) {
        hash = fnv1a(std::string_view(reinterpret_cast<const char*>(values), sizeof(T) * kBatchSize), hash);
    };
    BatchPoints<T> p;
    BatchResult<T> r;
    for (int b = 0; b < 20000; ++b) {
        for (int l = 0; l < kBatchSize; ++l) {
            const long long i = (long long)b * kBatchSize + l;
            p.x[l] = T(-1.5 + 3.0 * ((i * 7919) % 1000) / 1000.0);
            p.y[l] = T(-1.5 + 3.0 * ((i / 1000 * 104729) % 1000) / 1000.0);
            p.z[l] = T(-1.5 + 3.0 * (i % 997) / 997.0);
        }
        evaluateBatch(k, p, r);
        add(r.distance);
        add(r.smoothIterations);
        add(r.escapeStep);
        if (trap) add(r.orbitTrap);
    }
    return hash;
}

} // namespace

int main()
{
    for (int hyper = 0; hyper < 2; ++hyper)
        for (int cube = 0; cube < 2; ++cube)
            for (int escape = 0; escape < 2; ++escape)
                for (int trap = 0; trap < 3; ++trap)
                    std::printf("%s z%d %s trap %d: float %016llx double %016llx\n", hyper ? "hypercomplex" : "quaternion",
                                cube ? 3 : 2, escape ? "escape" : "distance", trap,
                                (unsigned long long)hashOfCase<float>(cube, hyper, escape, trap),
                                (unsigned long long)hashOfCase<double>(cube, hyper, escape, trap));
    return 0;
}
