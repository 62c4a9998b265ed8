// Animation tracks: every interpolation at and between keys, holding outside the
// keyed range, slerp at constant angular speed, splines through their keys, the
// Euler mode's gimbal-lock detour, and the example scenes' animations.

#include "core/animation.h"
#include "core/rotation.h"
#include "core/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iterator>

using namespace hamilton;

namespace {

Track scalarTrack(Interpolation mode, std::vector<std::pair<int, double>> keys)
{
    Track t;
    t.target = "fractal.slice";
    t.interpolation = mode;
    for (auto [f, v] : keys) t.keys.push_back(Key{f, {v}});
    return t;
}

double at(const Track& t, double frame) { return evaluateTrack(t, frame)[0]; }

Quatd quatAt(const Track& t, double frame)
{
    const std::vector<double> v = evaluateTrack(t, frame);
    return {v[0], v[1], v[2], v[3]};
}

Track orientationTrack(Interpolation mode, const std::vector<std::pair<int, Quatd>>& keys)
{
    Track t;
    t.target = "camera.orientation";
    t.isOrientation = true;
    t.interpolation = mode;
    for (const auto& [f, q] : keys) t.keys.push_back(Key{f, {q.w, q.x, q.y, q.z}});
    return t;
}

Quatd aboutY(double degrees) { return quatFromAxisAngle(Vec3d(0, 1, 0), radians(degrees)); }

std::string sceneFile(const char* name) { return std::string(HAMILTON_SOURCE_DIR "/scenes/") + name; }

} // namespace

TEST(Animation, StepLinearSmoothAtAndBetweenKeys)
{
    const std::vector<std::pair<int, double>> keys = {{1, 0.0}, {11, 1.0}, {21, -1.0}};
    const Track step = scalarTrack(Interpolation::Step, keys);
    EXPECT_EQ(at(step, 1), 0.0);
    EXPECT_EQ(at(step, 10.9), 0.0);
    EXPECT_EQ(at(step, 11), 1.0);
    EXPECT_EQ(at(step, 20), 1.0);
    const Track linear = scalarTrack(Interpolation::Linear, keys);
    EXPECT_DOUBLE_EQ(at(linear, 6), 0.5);
    EXPECT_DOUBLE_EQ(at(linear, 13.5), 0.5);
    EXPECT_EQ(at(linear, 11), 1.0);
    const Track smooth = scalarTrack(Interpolation::Smooth, keys);
    EXPECT_DOUBLE_EQ(at(smooth, 6), 0.5);                      // symmetric ease
    EXPECT_DOUBLE_EQ(at(smooth, 3), 3 * 0.04 - 2 * 0.008);     // t = 0.2: 3t² − 2t³
    EXPECT_EQ(at(smooth, 11), 1.0);
    // Ease in/out: zero slope at the keys.
    EXPECT_NEAR((at(smooth, 11.001) - at(smooth, 11)) / 0.001, 0.0, 1e-3);
}

TEST(Animation, HoldsOutsideTheKeyedRange)
{
    for (Interpolation mode : {Interpolation::Step, Interpolation::Linear, Interpolation::Smooth,
                               Interpolation::CatmullRom}) {
        const Track t = scalarTrack(mode, {{5, 2.0}, {9, 3.0}});
        EXPECT_EQ(at(t, -100), 2.0);
        EXPECT_EQ(at(t, 4), 2.0);
        EXPECT_EQ(at(t, 10), 3.0);
    }
    const Track one = scalarTrack(Interpolation::CatmullRom, {{5, 7.0}});
    EXPECT_EQ(at(one, 1), 7.0);
    EXPECT_EQ(at(one, 99), 7.0);
}

TEST(Animation, CatmullRomPassesThroughItsKeysAndIsLinearWithTwo)
{
    const Track t = scalarTrack(Interpolation::CatmullRom, {{1, 0.0}, {4, 2.0}, {6, -1.0}, {10, 0.5}});
    for (const Key& k : t.keys) EXPECT_DOUBLE_EQ(at(t, k.frame), k.value[0]);
    // C¹ at an interior key: both one-sided slopes equal the Bessel tangent
    // ((6−4)·(2−0)/3 + (4−1)·(−1−2)/2) / (6−1) = (4/3 − 9/2) / 5.
    const double expected = (4.0 / 3.0 - 4.5) / 5.0;
    const double h = 1e-6;
    EXPECT_NEAR((at(t, 4 + h) - at(t, 4)) / h, expected, 1e-5);
    EXPECT_NEAR((at(t, 4) - at(t, 4 - h)) / h, expected, 1e-5);
    const Track two = scalarTrack(Interpolation::CatmullRom, {{1, -0.6}, {120, 0.6}});
    EXPECT_NEAR(at(two, 60.5), 0.0, 1e-15);
    EXPECT_NEAR(at(two, 30), -0.6 + 1.2 * 29 / 119, 1e-15);
}

TEST(Animation, VectorsInterpolatePerComponent)
{
    Track t;
    t.interpolation = Interpolation::Linear;
    t.keys = {Key{0, {0, 10, -4}}, Key{4, {4, 30, 0}}};
    EXPECT_EQ(evaluateTrack(t, 1), (std::vector<double>{1, 15, -3}));
}

TEST(Animation, SlerpHasConstantAngularSpeed)
{
    const Track t = orientationTrack(Interpolation::Slerp, {{1, aboutY(0)}, {11, aboutY(120)}, {21, aboutY(150)}});
    for (double f = 1; f < 11; f += 0.5)
        EXPECT_NEAR(degrees(angleBetween(quatAt(t, f), quatAt(t, f + 0.5))), 6.0, 1e-9) << "frame " << f;
    for (double f = 11; f < 21; f += 0.5)
        EXPECT_NEAR(degrees(angleBetween(quatAt(t, f), quatAt(t, f + 0.5))), 1.5, 1e-9) << "frame " << f;
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 6), aboutY(60))), 0.0, 1e-9);
    EXPECT_NEAR(norm(quatAt(t, 3.3)), 1.0, 1e-15);
}

TEST(Animation, OrientationSplinePassesThroughItsKeys)
{
    const std::vector<std::pair<int, Quatd>> keys = {
        {1, aboutY(0)}, {5, quatFromAxisAngle(Vec3d(1, 0, 0), radians(40.0))}, {12, aboutY(90)}, {20, aboutY(10)}};
    const Track t = orientationTrack(Interpolation::Spline, keys);
    for (const auto& [f, q] : keys) EXPECT_NEAR(degrees(angleBetween(quatAt(t, f), q)), 0.0, 1e-9);
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 30), aboutY(10))), 0.0, 1e-9); // holds
    // Smooth: no jump in angular speed at the interior key 5.
    const double before = angleBetween(quatAt(t, 5 - 1e-4), quatAt(t, 5));
    const double after = angleBetween(quatAt(t, 5), quatAt(t, 5 + 1e-4));
    EXPECT_NEAR(before / after, 1.0, 1e-2);
}

TEST(Animation, StepOrientationHoldsThePreviousKey)
{
    const Track t = orientationTrack(Interpolation::Step, {{1, aboutY(0)}, {11, aboutY(90)}});
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 10.5), aboutY(0))), 0.0, 1e-12);
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 11), aboutY(90))), 0.0, 1e-12);
}

TEST(Animation, EulerModeInterpolatesTheAngles)
{
    Track t = orientationTrack(Interpolation::Euler, {});
    t.order = "yxz";
    Key a{1, {}}, b{11, {}};
    a.form = b.form = KeyForm::Euler;
    a.order = b.order = "yxz";
    a.eulerDegrees = {0, 80, 0};
    b.eulerDegrees = {180, 80, -180};
    for (Key* k : {&a, &b}) {
        const Quatd q = quatFromEuler(Vec3d(radians(k->eulerDegrees.x), radians(k->eulerDegrees.y),
                                            radians(k->eulerDegrees.z)),
                                      EulerOrder::YXZ, EulerFrame::Intrinsic);
        k->value = {q.w, q.x, q.y, q.z};
    }
    t.keys = {a, b};
    const Quatd middle = quatFromEuler(Vec3d(radians(90.0), radians(80.0), radians(-90.0)), EulerOrder::YXZ,
                                       EulerFrame::Intrinsic);
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 6), middle)), 0.0, 1e-9);
    // The two keys are 20 degrees apart (the gimbal scene's point) ...
    const Quatd qa(a.value[0], a.value[1], a.value[2], a.value[3]);
    const Quatd qb(b.value[0], b.value[1], b.value[2], b.value[3]);
    EXPECT_NEAR(degrees(angleBetween(qa, qb)), 20.0, 1e-9);
    // ... which slerp covers directly, while the Euler path turns much further.
    double eulerPath = 0;
    for (int i = 0; i < 100; ++i) eulerPath += angleBetween(quatAt(t, 1 + 0.1 * i), quatAt(t, 1 + 0.1 * (i + 1)));
    EXPECT_GT(degrees(eulerPath), 300.0);
    t.interpolation = Interpolation::Slerp;
    double slerpPath = 0;
    for (int i = 0; i < 100; ++i) slerpPath += angleBetween(quatAt(t, 1 + 0.1 * i), quatAt(t, 1 + 0.1 * (i + 1)));
    EXPECT_NEAR(degrees(slerpPath), 20.0, 1e-6);
}

TEST(Animation, EulerModeConvertsQuaternionKeys)
{
    // Keys written as quaternions are converted to the track's order: the same
    // path as keys written as those Euler angles.
    const Vec3d a(radians(10.0), radians(20.0), radians(30.0)), b(radians(-40.0), radians(50.0), radians(60.0));
    const Quatd qa = quatFromEuler(a, EulerOrder::ZYX, EulerFrame::Intrinsic);
    const Quatd qb = quatFromEuler(b, EulerOrder::ZYX, EulerFrame::Intrinsic);
    Track t = orientationTrack(Interpolation::Euler, {{1, qa}, {5, qb}});
    t.order = "zyx";
    const Vec3d mid = (a + b) * 0.5;
    EXPECT_NEAR(degrees(angleBetween(quatAt(t, 3), quatFromEuler(mid, EulerOrder::ZYX, EulerFrame::Intrinsic))), 0.0,
                1e-9);
}

TEST(Animation, InterpolationTableHoldsTheDocumentedNames)
{
    // Written out from scenes/README.md, not read from the table: each mode's
    // scene-file name, in declaration order, and the tracks it is allowed on.
    struct Expected {
        Interpolation mode;
        const char* name;
        bool numeric, orientation;
    };
    const Expected expected[] = {
        {Interpolation::Step, "step", true, true},
        {Interpolation::Linear, "linear", true, false},
        {Interpolation::Smooth, "smooth", true, false},
        {Interpolation::CatmullRom, "catmull-rom", true, false},
        {Interpolation::Slerp, "slerp", false, true},
        {Interpolation::Spline, "spline", false, true},
        {Interpolation::Euler, "euler", false, true},
    };
    const std::vector<InterpolationInfo>& table = interpolationTable();
    ASSERT_EQ(table.size(), std::size(expected));
    for (size_t i = 0; i < table.size(); ++i) {
        const Expected& e = expected[i];
        EXPECT_EQ(int(table[i].mode), int(e.mode)) << e.name;
        EXPECT_STREQ(table[i].name, e.name);
        EXPECT_STREQ(interpolationName(e.mode), e.name);
        EXPECT_EQ(table[i].numeric, e.numeric) << e.name;
        EXPECT_EQ(table[i].orientation, e.orientation) << e.name;
        EXPECT_STRNE(table[i].doc, "") << e.name;
    }
}

TEST(ExampleAnimations, SliceSweepGoesFromMinusToPlusPointSix)
{
    const Scene s = loadScene(sceneFile("slice-sweep.toml"));
    EXPECT_EQ(defaultFrames(s).size(), 120u);
    EXPECT_EQ(evaluateFrame(s, 1).fractal.slice, -0.6);
    EXPECT_EQ(evaluateFrame(s, 120).fractal.slice, 0.6);
}

TEST(ExampleAnimations, COrbitIsAClosedLoop)
{
    const Scene s = loadScene(sceneFile("c-orbit.toml"));
    EXPECT_EQ(evaluateFrame(s, 1).fractal.c, evaluateFrame(s, 121).fractal.c);
    const Quatd centre(-0.291, -0.399, 0.339, 0.437);
    for (int f = 1; f <= 120; f += 7) {
        const Quatd d = evaluateFrame(s, f).fractal.c - centre;
        EXPECT_NEAR(norm(d), 0.1, 0.0005) << "frame " << f; // on the circle of radius 0.1
    }
    // The seam is smooth: the velocity arriving at frame 121 equals the one leaving frame 1.
    const Track& track = s.animation.tracks[0];
    const double h = 1e-4;
    const std::vector<double> a = evaluateTrack(track, 121 - h), b = evaluateTrack(track, 121);
    const std::vector<double> c = evaluateTrack(track, 1), d = evaluateTrack(track, 1 + h);
    for (size_t k = 0; k < 4; ++k) EXPECT_NEAR((b[k] - a[k]) / h, (d[k] - c[k]) / h, 1e-6) << "component " << k;
}

TEST(ExampleAnimations, TurntableOrbitsAtConstantDistance)
{
    const Scene s = loadScene(sceneFile("turntable.toml"));
    for (int f : {1, 16, 31, 47, 61, 100}) {
        const FrameParams p = evaluateFrame(s, f);
        const double angle = 360.0 * (f - 1) / 120.0;
        EXPECT_NEAR(degrees(angleBetween(p.camera.orientation, aboutY(angle))), 0.0, 1e-9) << "frame " << f;
        EXPECT_NEAR(length(p.camera.position), 3.2, 1e-12);
        // The camera faces look_at (the origin).
        const Vec3d forward = rotate(p.camera.orientation, Vec3d(0, 0, 1));
        EXPECT_NEAR(length(normalize(-p.camera.position) - forward), 0.0, 1e-12);
    }
    EXPECT_NEAR(evaluateFrame(s, 31).camera.position.x, -3.2, 1e-12); // 90° about y: forward +x
}

TEST(ExampleAnimations, GimbalScenesTwoPaths)
{
    const Scene quaternion = loadScene(sceneFile("gimbal.toml"));
    const Scene euler = loadScene(sceneFile("gimbal.toml"), {"animation.track[0].interpolation=euler"});
    const FrameParams first = evaluateFrame(quaternion, 1), last = evaluateFrame(quaternion, 48);
    EXPECT_NEAR(degrees(angleBetween(first.camera.orientation, last.camera.orientation)), 20.0, 1e-9);
    // Same keys, same ends ...
    EXPECT_NEAR(degrees(angleBetween(evaluateFrame(euler, 48).camera.orientation, last.camera.orientation)), 0.0,
                1e-9);
    // ... but halfway the Euler path has swung far from the quaternion path.
    EXPECT_GT(degrees(angleBetween(evaluateFrame(euler, 24).camera.orientation,
                                   evaluateFrame(quaternion, 24).camera.orientation)),
              60.0);
}
