// Keyframed colliders: interpolation at and between keys for each mode, slerp on the unit sphere,
// a piston that imposes its speed on the gas (plug flow in a tube, u = U within 0.1%), no smoke left
// inside a moving solid, divergence below tolerance, the same bytes twice and after a resume, and
// the loader's messages for bad animation keys.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "solver/core/errors.h"
#include "solver/core/volume_integral.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/collider.h"
#include "solver/anim/keyframes.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#include "tests/run_test_support.h"
#include "tests/sim_test_scenes.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

constexpr double kPi = 3.14159265358979323846;


// Angle (degrees) of a rotation about z, from where it sends the x axis.
double angleAboutZ(const Quaternion& q)
{
    const Vec3d x = rotate(q, {1, 0, 0});
    return std::atan2(x.y, x.x) * 180.0 / kPi;
}

double norm(const Quaternion& q) { return std::sqrt(dot(q, q)); }

TEST(Keyframes, LinearAtAndBetweenKeys)
{
    ColliderAnimation a;
    a.interpolation = Interpolation::Linear;
    a.keys = {test::transformKey(0.0, Vec3(0, 0, 0), 0.0, Vec3(1, 1, 1)),
              test::transformKey(2.0, Vec3(2, 4, 0), 90.0, Vec3(3, 1, 1))};
    const RigidPose k1 = samplePose(a, 2.0);
    EXPECT_NEAR(2.0, k1.translate.x, 1e-12);
    EXPECT_NEAR(4.0, k1.translate.y, 1e-12);
    EXPECT_NEAR(90.0, angleAboutZ(k1.rotate), 1e-9);
    const RigidPose m = samplePose(a, 0.5);
    EXPECT_NEAR(0.5, m.translate.x, 1e-12);
    EXPECT_NEAR(1.0, m.translate.y, 1e-12);
    EXPECT_NEAR(1.5, m.scale.x, 1e-12);
    EXPECT_NEAR(22.5, angleAboutZ(m.rotate), 1e-9) << "slerp turns at a constant rate";
    // Clamped outside the keys.
    EXPECT_NEAR(0.0, samplePose(a, -1.0).translate.x, 1e-12);
    EXPECT_NEAR(4.0, samplePose(a, 5.0).translate.y, 1e-12);
    EXPECT_NEAR(90.0, angleAboutZ(samplePose(a, 5.0).rotate), 1e-9);
}

TEST(Keyframes, StepHoldsEachKeyUntilTheNext)
{
    ColliderAnimation a;
    a.interpolation = Interpolation::Step;
    a.keys = {test::transformKey(0.0, Vec3(1, 0, 0), 10.0), test::transformKey(1.0, Vec3(2, 0, 0), 20.0),
              test::transformKey(3.0, Vec3(5, 0, 0), 30.0)};
    EXPECT_NEAR(1.0, samplePose(a, 0.999).translate.x, 1e-12);
    EXPECT_NEAR(10.0, angleAboutZ(samplePose(a, 0.999).rotate), 1e-9);
    EXPECT_NEAR(2.0, samplePose(a, 1.0).translate.x, 1e-12);
    EXPECT_NEAR(2.0, samplePose(a, 2.5).translate.x, 1e-12);
    EXPECT_NEAR(20.0, angleAboutZ(samplePose(a, 2.5).rotate), 1e-9);
    EXPECT_NEAR(5.0, samplePose(a, 3.0).translate.x, 1e-12);
}

TEST(Keyframes, SmoothIsCatmullRomHermite)
{
    ColliderAnimation a;
    a.interpolation = Interpolation::Smooth;
    a.keys = {test::transformKey(0, Vec3(0, 0, 0)), test::transformKey(1, Vec3(0, 0, 0)),
              test::transformKey(2, Vec3(1, 0, 0)), test::transformKey(3, Vec3(3, 0, 0))};
    for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(a.keys[size_t(i)].translate.x, samplePose(a, double(i)).translate.x, 1e-12) << "key " << i;
    // Tangents at t = 1 and 2: (1 - 0) / 2 and (3 - 0) / 2; the Hermite basis at s = 1/2 gives
    // 0.5 * 0 + 0.125 * 0.5 + 0.5 * 1 - 0.125 * 1.5 = 0.375.
    EXPECT_NEAR(0.375, samplePose(a, 1.5).translate.x, 1e-12);

    // Keys on a line at constant speed, unevenly spaced in time, give exactly that motion.
    ColliderAnimation line;
    line.interpolation = Interpolation::Smooth;
    for (double t : {0.0, 0.5, 2.0, 2.2, 4.0})
        line.keys.push_back(test::transformKey(t, Vec3(float(2 * t), 1.f, float(-t))));
    for (double t = 0.0; t <= 4.0; t += 0.0625) {
        const RigidPose p = samplePose(line, t);
        EXPECT_NEAR(2 * t, p.translate.x, 1e-5) << "t = " << t;
        EXPECT_NEAR(-t, p.translate.z, 1e-5) << "t = " << t;
    }

    // Squad: a turn at a constant rate stays at that rate; any turn passes through its keys on the
    // unit sphere.
    ColliderAnimation turn;
    turn.interpolation = Interpolation::Smooth;
    turn.keys = {test::transformKey(0, {}, 0), test::transformKey(1, {}, 30), test::transformKey(2, {}, 60),
                 test::transformKey(3, {}, 90)};
    EXPECT_NEAR(45.0, angleAboutZ(samplePose(turn, 1.5).rotate), 1e-9);
    EXPECT_NEAR(15.0, angleAboutZ(samplePose(turn, 0.5).rotate), 1e-9);
    turn.keys = {test::transformKey(0, {}, 0), test::transformKey(1, {}, 10), test::transformKey(2, {}, 80),
                 test::transformKey(3, {}, 90)};
    for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(angleAboutZ(poseOfKey(turn.keys[size_t(i)]).rotate),
                    angleAboutZ(samplePose(turn, double(i)).rotate), 1e-9);
    double previous = -1.0;
    for (double t = 0.0; t <= 3.0; t += 0.05) {
        const Quaternion q = samplePose(turn, t).rotate;
        EXPECT_NEAR(1.0, norm(q), 1e-12);
        const double angle = angleAboutZ(q);
        EXPECT_GT(angle, previous) << "monotone between monotone keys, t = " << t;
        previous = angle;
    }
}

TEST(Keyframes, SlerpStaysUnitLengthAndTakesTheShortArc)
{
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        const Quaternion a = normalize({n(rng), n(rng), n(rng), n(rng)});
        const Quaternion b = normalize({n(rng), n(rng), n(rng), n(rng)});
        for (double s = 0.0; s <= 1.0; s += 0.125) EXPECT_NEAR(1.0, norm(slerp(a, b, s)), 1e-6);
    }
    // -q is q's rotation: halfway from none to -(90 degrees about z) is 45 degrees, not 135.
    const Quaternion q = quaternionFromAxisAngle({0, 0, 1}, kPi / 2);
    EXPECT_NEAR(45.0, angleAboutZ(slerp(Quaternion{}, Quaternion{-q.w, -q.x, -q.y, -q.z}, 0.5)), 1e-9);
}

TEST(KeyframedCollider, VelocityIsTheMaterialPointsMotion)
{
    Shape box;
    box.type = ShapeType::Box;
    box.min = Vec3(-0.1f, -0.1f, -0.1f);
    box.max = Vec3(0.1f, 0.1f, 0.1f);
    ColliderAnimation a;
    a.keys = {test::transformKey(0, Vec3(0, 0, 0)), test::transformKey(1, Vec3(0.5f, 0, 0))};
    KeyframedCollider c(box, a, 0.0);
    EXPECT_LT(c.signedDistance(Vec3(0, 0, 0)), 0.f);
    c.update(0.5, 0.01);
    EXPECT_NEAR(-0.1f, c.signedDistance(Vec3(0.25f, 0, 0)), 1e-6f) << "posed at t = 0.5 s";
    const Vec3 v = c.velocityAt(Vec3(0.3f, 0.05f, 0));
    EXPECT_NEAR(0.5, v.x, 1e-5);
    EXPECT_NEAR(0.0, v.y, 1e-5);
    EXPECT_NEAR(0.5f, c.maxSpeed(0.0, 1.0), 1e-5f);

    // A turn about z at 1 rad/s: v = omega x r, to O(omega dt) for the chord.
    ColliderAnimation spin;
    spin.keys = {test::transformKey(0, {}, 0), test::transformKey(1, {}, 180.0 / kPi)};
    KeyframedCollider s(box, spin, 0.0);
    s.update(0.5, 1e-3);
    const Vec3 w = s.velocityAt(Vec3(0.05f, 0, 0));
    EXPECT_NEAR(0.0, w.x, 1e-4);
    EXPECT_NEAR(0.05, w.y, 1e-4);
}

// A collider that forwards everything but its cell box, which is the whole grid: what voxelising
// and emitting give without the box shortcut.
class WholeGrid : public Collider {
public:
    explicit WholeGrid(const Collider& c) : mC(c) {}
    float signedDistance(const Vec3& p) const override { return mC.signedDistance(p); }
    Vec3 velocityAt(const Vec3& p) const override { return mC.velocityAt(p); }
    bool moves() const override { return mC.moves(); }

private:
    const Collider& mC;
};

// The cell boxes of static and keyframed shapes (sphere, capsule, a turned and scaled box, one
// partly outside the grid) change nothing: the flags, the solid velocities and the emitted smoke are
// the bytes a sweep of the whole grid gives, and the boxes are much smaller than the grid.
TEST(ColliderBounds, BoxesGiveTheWholeGridsBytes)
{
    const GridSpec g{40, 32, 36, 0.025f, Vec3(-0.5f, 0.f, -0.45f)};
    Shape sphere;
    sphere.type = ShapeType::Sphere;
    sphere.center = Vec3(0.1f, 0.3f, 0.f);
    sphere.radius = 0.12f;
    Shape capsule;
    capsule.type = ShapeType::Capsule;
    capsule.a = Vec3(-0.4f, 0.6f, -0.2f);
    capsule.b = Vec3(-0.1f, 0.7f, 0.3f);
    capsule.radius = 0.05f;
    Shape box;
    box.type = ShapeType::Box;
    box.min = Vec3(-0.1f, -0.05f, -0.08f);
    box.max = Vec3(0.1f, 0.05f, 0.08f);
    ColliderAnimation turn;
    turn.keys = {test::transformKey(0.0, Vec3(0.3f, 0.5f, 0.1f), 0.0, Vec3(1.f, 1.f, 1.f)),
                 test::transformKey(1.0, Vec3(0.45f, 0.55f, 0.2f), 60.0, Vec3(1.5f, 1.f, 1.f))};
    ColliderAnimation out;  // leaves the grid through x+
    out.keys = {test::transformKey(0.0, Vec3(0.4f, 0.2f, 0.f)), test::transformKey(1.0, Vec3(0.9f, 0.2f, 0.f))};
    std::vector<std::unique_ptr<Collider>> boxed;
    boxed.push_back(std::make_unique<ShapeCollider>(sphere));
    boxed.push_back(std::make_unique<ShapeCollider>(capsule));
    boxed.push_back(std::make_unique<KeyframedCollider>(box, turn, 0.0));
    boxed.push_back(std::make_unique<KeyframedCollider>(box, out, 0.0));
    for (auto& c : boxed) c->update(0.62, 0.01);
    std::vector<std::unique_ptr<Collider>> whole;
    for (const auto& c : boxed) whole.push_back(std::make_unique<WholeGrid>(*c));

    FlagGrid fb, fw;
    MacVelocity vb, vw;
    const size_t solidB = voxelizeColliders(g, boxed, &fb, &vb);
    const size_t solidW = voxelizeColliders(g, whole, &fw, &vw);
    EXPECT_GT(solidB, 100u);
    EXPECT_EQ(solidW, solidB);
    EXPECT_EQ(0, std::memcmp(fb.data(), fw.data(), fb.size()));
    for (int a = 0; a < 3; ++a)
        EXPECT_EQ(0, std::memcmp(vb.component(a).data(), vw.component(a).data(), vb.component(a).size() * 4))
            << "axis " << a;

    Scene scene;
    scene.grid = g;
    for (int c = 0; c < 4; ++c) {
        ColliderSpec spec;
        spec.name = "c" + std::to_string(c);
        spec.emit = ColliderEmit{2.f, 0.f, 500.f, 1, 10, std::nullopt};
        scene.colliders.push_back(spec);
    }
    Array3f db(g.nx, g.ny, g.nz, 0.f), dw = db, tb(g.nx, g.ny, g.nz, scene.gas.ambientTemperature), tw = tb;
    applyColliderEmission(scene, boxed, 1, 0.02f, &db, &tb, nullptr);
    applyColliderEmission(scene, whole, 1, 0.02f, &dw, &tw, nullptr);
    EXPECT_GT(volumeIntegral(g, db), 0.0);
    EXPECT_EQ(0, std::memcmp(db.data(), dw.data(), db.size() * 4));
    EXPECT_EQ(0, std::memcmp(tb.data(), tw.data(), tb.size() * 4));

    // The boxes are small: the sphere's spans about its diameter (9.6 cells) plus the margins.
    int lo[3], hi[3];
    boxed[0]->cellBounds(g, lo, hi);
    for (int a = 0; a < 3; ++a) EXPECT_LE(hi[a] - lo[a] + 1, 14) << "axis " << a;
    boxed[3]->cellBounds(g, lo, hi);
    EXPECT_EQ(g.nx - 1, hi[0]) << "a box leaving the grid is clamped to it";
}

// A tube along x, open at both ends, with a piston filling its cross-section moving at U: the gas
// must move as a plug at U on both sides.
Scene pistonTube(float speed)
{
    Scene s = test::closedBox(32, 8, 8, 1e-6);
    s.grid.dx = 1.f / 32.f;
    s.boundary.faces[kXMinus].type = BoundaryType::Open;
    s.boundary.faces[kXPlus].type = BoundaryType::Open;
    s.gas.advection = AdvectionScheme::SemiLagrangian;
    s.gas.buoyancyDensity = 0.f;  // the smoke is a passive tracer here
    ColliderSpec c;
    c.name = "piston";
    c.shape.type = ShapeType::Box;
    c.shape.min = Vec3(-0.05f, -1.f, -1.f);
    c.shape.max = Vec3(0.05f, 1.f, 1.f);
    c.animation.keys = {test::transformKey(0.0, Vec3(0.3f, 0.f, 0.f)),
                        test::transformKey(1.0, Vec3(0.3f + speed, 0.f, 0.f))};
    s.colliders.push_back(c);
    return s;
}

TEST(MovingCollider, PistonImposesItsSpeedOnTheGas)
{
    const float speed = 0.5f;  // m/s
    Scene sc = pistonTube(speed);
    SmokeSolver s(sc);
    s.density().fill(1.f);
    const float dt = 1.f / 48.f;  // a third of a cell a substep, 4 cells in 12
    double t = 0.0;
    const FlagGrid before = s.flags();
    for (int n = 0; n < 12; ++n) {
        t += dt;
        s.step(dt, t, 1);
        // The projection's tolerance is 1e-6 relative; divergence stays far below U / dx.
        EXPECT_LT(s.maxDivergence(), 1e-4 * speed / sc.grid.dx) << "substep " << n;
    }
    const GridSpec& g = sc.grid;
    const FlagGrid& flags = s.flags();
    auto firstSolid = [&](const FlagGrid& f) {
        int i = 0;
        while (i < g.nx && !isSolid(f(i, 0, 0))) ++i;
        return i;
    };
    EXPECT_EQ(8, firstSolid(before)) << "the piston's back face at x = 0.25 m";
    EXPECT_EQ(12, firstSolid(flags)) << "0.125 m (4 cells) later";
    const MacVelocity& v = s.velocity();
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i <= g.nx; ++i) {
                const bool lo = i > 0 && isSolid(flags(i - 1, j, k)), hi = i < g.nx && isSolid(flags(i, j, k));
                if (lo != hi) {
                    EXPECT_NEAR(speed, v.u(i, j, k), 1e-5) << "u.n on the piston face " << i;
                } else if (!lo) {
                    EXPECT_NEAR(speed, v.u(i, j, k), 1e-3 * speed) << "plug flow at face " << i;
                }
            }
    // Nothing is left inside the solid; the gas elsewhere is untouched.
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                if (isSolid(flags(i, j, k))) {
                    EXPECT_EQ(0.f, s.density()(i, j, k)) << "cell " << i;
                    EXPECT_EQ(sc.gas.ambientTemperature, s.temperature()(i, j, k)) << "cell " << i;
                }
            }
}

TEST(MovingCollider, SubstepsKeepTheColliderWithinACellPerStep)
{
    Scene sc = pistonTube(3.f);  // 3 m/s: 96 cells a second, 4 per frame at 24 fps
    sc.time.cfl = 4.f;
    SmokeSolver s(sc);
    const double bound = s.speedBound(1);
    EXPECT_NEAR(4.0 * 3.0, bound, 1e-3) << "the collider's speed, times the CFL number above 1";
    const double dtCfl = sc.time.cfl * sc.grid.dx / bound;  // the substep the planner takes
    EXPECT_LE(3.0 * dtCfl, sc.grid.dx * (1 + 1e-6)) << "the piston moves at most one cell a substep";
}

using test::readBytes;

class PistonRun : public test::RunDirTest {
protected:
    void SetUp() override
    {
        test::RunDirTest::SetUp();
        // scenes/piston.json at a quarter of its resolution, over its first frames of motion.
        mScene = loadScene(std::string(STOKE_SOURCE_DIR) + "/scenes/piston.json");
        const float dx = 0.1f;
        mScene.grid = {16, 5, 5, dx, mScene.grid.origin};
        mScene.time.startFrame = 12;
        mScene.time.endFrame = 16;
        mScene.time.cfl = 0.1f;  // several substeps a frame, so that a cut falls inside one
        for (Source& src : mScene.sources) src.startFrame = 12, src.endFrame = 14;
    }
    Scene mScene;
};

TEST_F(PistonRun, SameBytesTwiceAndAfterAResume)
{
    RunOptions straight;
    straight.outDir = dir("straight");
    runSimulation(mScene, straight);
    RunOptions again = straight;
    again.outDir = dir("again");
    runSimulation(mScene, again);

    const test::StopAndResume runs = test::stopDuringFrameAndResume(mScene, straight, 14, dir("resumed"));
    EXPECT_TRUE(runs.stopped.cancelled);
    EXPECT_EQ(13, runs.stopped.lastCompleteFrame) << "cut inside frame 14, with the piston moving";
    EXPECT_EQ(16, runs.resumed.lastCompleteFrame);
    for (int f = 12; f <= 16; ++f) {
        const std::string a = readBytes(cacheFramePath(dir("straight"), mScene.name, f));
        ASSERT_FALSE(a.empty()) << "frame " << f;
        EXPECT_EQ(a, readBytes(cacheFramePath(dir("again"), mScene.name, f))) << "frame " << f;
        EXPECT_EQ(a, readBytes(cacheFramePath(dir("resumed"), mScene.name, f))) << "frame " << f;
    }
}

TEST(PistonScene, MovesSmokeAndStaysDivergenceFree)
{
    Scene sc = loadScene(std::string(STOKE_SOURCE_DIR) + "/scenes/piston.json");
    sc.grid = {32, 10, 10, 0.05f, sc.grid.origin};
    SmokeSolver s(sc);
    // Frames 13 to 24 (0.5 to 1 s): the piston accelerates into the smoke.
    const double fps = sc.time.fps;
    double t = 0.5;
    for (int frame = 13; frame <= 24; ++frame) {
        while (t < frame / fps - 1e-12) {
            const double dtCfl = sc.time.cfl * sc.grid.dx / std::max(1e-6f, s.speedBound(frame));
            const double next = std::min(frame / fps, t + dtCfl);
            s.step(float(next - t), next, frame);
            t = next;
            EXPECT_LT(s.maxDivergence(), 1e-3) << "frame " << frame;
        }
    }
    const GridSpec& g = sc.grid;
    double inside = 0.0;
    float fastest = 0.f;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                if (isSolid(s.flags()(i, j, k))) inside += s.density()(i, j, k);
                fastest = std::max(fastest, std::fabs(s.velocity().u(i, j, k)));
            }
    EXPECT_EQ(0.0, inside);
    EXPECT_GT(fastest, 0.2f) << "the piston (about 0.57 m/s at 1 s) pushes the gas";
}

std::string errorOf(const std::string& animation)
{
    const std::string text = R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "voxel_size": 0.125},
        "colliders": [{"shape": {"type": "box", "min": [-0.1, -0.1, -0.1], "max": [0.1, 0.1, 0.1]},
                       "animation": )" + animation + "}]}";
    try {
        parseScene(text, "scenes/anim.json");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "no error";
}

TEST(AnimationKeys, BadKeysAreRejectedWithTheirPointer)
{
    const std::string p = "scenes/anim.json: /colliders/0/animation";
    EXPECT_EQ("no error", errorOf(R"({"keys": [{"time": 0, "translate": [0.5, 0.5, 0.5]}]})"));
    EXPECT_EQ(p + "/keys/1/time: expected a time in seconds greater than the previous key's (1), got 1",
              errorOf(R"({"keys": [{"time": 1, "translate": [0.5, 0.5, 0.5]}, {"time": 1}]})"));
    EXPECT_EQ(p + ": missing required key \"keys\"", errorOf(R"({"interpolation": "linear"})"));
    EXPECT_EQ(p + "/keys: expected a non-empty array of key objects, got []", errorOf(R"({"keys": []})"));
    EXPECT_EQ(p + "/interpolation: expected one of \"linear\", \"step\", \"smooth\", got \"cubic\"",
              errorOf(R"({"interpolation": "cubic", "keys": [{"time": 0}]})"));
    EXPECT_EQ(p + "/keys/0: missing required key \"time\"", errorOf(R"({"keys": [{"translate": [0, 0, 0]}]})"));
    EXPECT_EQ(p + "/keys/0/rotate: expected a non-zero quaternion [w, x, y, z] or an {\"axis\", \"angle_deg\"} "
                  "object, got [0,0,0,0]",
              errorOf(R"({"keys": [{"time": 0, "translate": [0.5, 0.5, 0.5], "rotate": [0, 0, 0, 0]}]})"));
    EXPECT_EQ(p + "/keys/0/rotate/axis: expected a non-zero direction, got [0,0,0]",
              errorOf(R"({"keys": [{"time": 0, "rotate": {"axis": [0, 0, 0], "angle_deg": 5}}]})"));
    EXPECT_EQ(p + "/keys/0/rotate/turns: unknown key (expected one of: angle_deg, axis)",
              errorOf(R"({"keys": [{"time": 0, "rotate": {"turns": 1}}]})"));
    EXPECT_EQ(p + "/keys/0/scale: expected an array of 3 scale factors > 0, got [1,0,1]",
              errorOf(R"({"keys": [{"time": 0, "translate": [0.5, 0.5, 0.5], "scale": [1, 0, 1]}]})"));
    EXPECT_EQ(p + "/keys/0/speed: unknown key (expected one of: rotate, scale, time, translate)",
              errorOf(R"({"keys": [{"time": 0, "speed": 1}]})"));
    EXPECT_EQ(p + ": the posed shape lies entirely outside the domain at every key",
              errorOf(R"({"keys": [{"time": 0, "translate": [3, 0, 0]}, {"time": 1, "translate": [0, 3, 0]}]})"));

    // A quaternion is normalised; an axis and angle is the same rotation.
    const std::string text = R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "voxel_size": 0.125},
        "colliders": [{"shape": {"type": "sphere", "center": [0, 0, 0], "radius": 0.1},
          "animation": {"interpolation": "smooth", "keys": [{"time": 0, "rotate": [2, 0, 0, 2]},
                                   {"time": 1, "rotate": {"axis": [0, 0, 3], "angle_deg": 90}}]}}]})";
    const Scene sc = parseScene(text, "scenes/anim.json");
    ASSERT_EQ(2u, sc.colliders[0].animation.keys.size());
    EXPECT_EQ(Interpolation::Smooth, sc.colliders[0].animation.interpolation);
    for (const TransformKey& k : sc.colliders[0].animation.keys) {
        EXPECT_NEAR(std::sqrt(0.5), k.rotate[0], 1e-12);
        EXPECT_NEAR(std::sqrt(0.5), k.rotate[3], 1e-12);
    }
}

}  // namespace
}  // namespace stoke
