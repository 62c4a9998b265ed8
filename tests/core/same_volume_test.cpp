// isSameVolume (issue 26): derived from the parameter table, so every [fractal] and
// [volume] entry of the table tells two frames' volumes apart, and no entry of the
// other tables does. The tests iterate the table itself: a parameter added to it
// is covered without a change here.

#include "core/scene.h"
#include "core/scene_params.h"

#include <gtest/gtest.h>

#include <string>

using namespace hamilton;

namespace {

/// A valid value of `p` different from its value in `f` (within the table's range).
ParamValue otherValue(const ParamInfo& p, const FrameParams& f)
{
    ParamValue v = p.get(f, 0);
    if (p.type == ParamType::Enum) {
        for (const EnumEntry& e : p.enums->entries)
            if (v.text != e.name) {
                v.text = e.name;
                return v;
            }
    }
    if (p.type == ParamType::Bool) {
        v.numbers[0] = v.numbers[0] != 0 ? 0 : 1;
        return v;
    }
    if (p.type == ParamType::Bounds) {
        v.numbers[3] += 0.5; // a larger max x keeps min < max
        return v;
    }
    if (!v.numbers.empty()) {
        double& x = v.numbers[0];
        x = x + 1 <= p.maximum ? x + 1 : x - 1 >= p.minimum ? x - 1 : 0.5 * (p.minimum + p.maximum);
        if (p.type == ParamType::Orientation) x = 0.5; // [0.5, 0, 0, 0]: another rotation's value before normalising
        return v;
    }
    v.text += "x";
    return v;
}

bool isVolumeTable(const ParamInfo& p)
{
    const std::string t = p.table;
    return t == "fractal" || t == "volume";
}

} // namespace

TEST(SameVolume, EveryFractalAndVolumeParameterTellsVolumesApart)
{
    const FrameParams a;
    int checked = 0;
    for (const ParamInfo& p : sceneParameters()) {
        if (!isVolumeTable(p)) continue;
        FrameParams b = a;
        const ParamValue v = otherValue(p, a);
        p.set(b, 0, v);
        ASSERT_FALSE(p.get(a, 0) == p.get(b, 0)) << p.path(0) << ": the test did not change it";
        EXPECT_FALSE(isSameVolume(a, b)) << p.path(0);
        EXPECT_TRUE(isSameVolume(b, b)) << p.path(0);
        ++checked;
    }
    // fractal: c, slice, slice_left, slice_right, algebra, formula, power, exponent,
    // max_iterations, bailout, convention, epsilon, surface; volume: bounds,
    // voxel_size, band, half_float, memory_limit.
    EXPECT_GE(checked, 18);
}

TEST(SameVolume, NoOtherParameterDoes)
{
    const FrameParams a;
    for (const ParamInfo& p : sceneParameters()) {
        if (isVolumeTable(p) || p.isArrayTable()) continue;
        // The orbit trap is the material's, and it is part of the volume when the
        // material colors by it (the orbit_trap grid); not with the default flat color.
        FrameParams b = a;
        p.set(b, 0, otherValue(p, a));
        if (std::string(p.key) == "color_mode") continue; // switches the trap grid on
        EXPECT_TRUE(isSameVolume(a, b)) << p.path(0);
    }
}
