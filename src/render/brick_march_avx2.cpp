// The brick march at eight lanes (brick_march_lanes.h), compiled with -mavx2 (and
// -ffp-contract=off: no FMA, so every lane rounds as the one-lane march does; see
// CMakeLists.txt): lanes.h's gathers and movemasks are AVX2 instructions here. This
// file includes nothing but the march's light headers, all of whose functions are
// always_inline or instantiated only here, so no out-of-line function compiled for
// AVX2 can be picked by the linker for a caller in baseline code.

#include "render/brick_march_lanes.h"

namespace hamilton::render::detail {

unsigned marchRaysInBoxAvx2(const BoxFrame& box, const LaneRays<8>& rays, const float* brick,
                            const SkipMasks& masks, bool anyHit, bool* hit, float* tHit, unsigned* entered)
{
    return marchRaysInBox<8>(box, rays, brick, masks, anyHit, hit, tHit, entered);
}

} // namespace hamilton::render::detail
