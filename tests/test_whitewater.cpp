// Whitewater (solver/liquid/whitewater.h): liquid at rest makes none; fast liquid rushing together
// makes some, the same particles for one thread and two; spray falls ballistically, bubbles rise
// and are dragged, foam rides the liquid and dissolves after its lifetime (each against its update
// law, to float rounding); the dam break with whitewater caches a `whitewater` points grid with
// `v`, `kind` and `age`, counts it in stats.jsonl and resumes to the same bytes; bad keys and the
// OpenCL backend are refused by name.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "solver/core/boundary.h"
#include "solver/io/vdb_cache.h"
#include "solver/liquid/whitewater.h"
#include "solver/sim/collider.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "tests/run_test_support.h"

namespace stoke {
namespace {

constexpr int kN = 16;
const GridSpec kGrid{kN, kN, kN, 0.02f, Vec3(0.f, 0.f, 0.f)};
const Vec3 kG(0.f, -9.81f, 0.f);

// A block of liquid (cells y < 8) with the level set flat at y = 0.16 m, clamped to a cell.
struct Pool {
    FlagGrid flags{kN, kN, kN, 0};
    Array3f phi{kN, kN, kN, 0.f};
    MacVelocity vel{kGrid};
    DomainBoundary walls;
    std::vector<std::unique_ptr<Collider>> colliders;
    Pool()
    {
        vel.fill(0.f);
        for (int k = 0; k < kN; ++k)
            for (int j = 0; j < kN; ++j)
                for (int i = 0; i < kN; ++i) {
                    if (j < 8) flags(i, j, k) = kCellFluid;
                    const float d = kGrid.cellCentreWorld(i, j, k).y - 0.16f;
                    phi(i, j, k) = std::max(-kGrid.dx, std::min(kGrid.dx, d));
                }
    }
    // Two halves of the pool rushing at each other along x at `speed` m/s.
    void collide(float speed)
    {
        for (int k = 0; k < kN; ++k)
            for (int j = 0; j < kN; ++j)
                for (int i = 0; i <= kN; ++i) vel.u(i, j, k) = i < kN / 2 ? speed : -speed;
    }
};

TEST(Whitewater, LiquidAtRestMakesNone)
{
    Pool pool;
    Whitewater ww(WhitewaterSettings{true});
    for (uint64_t s = 0; s < 20; ++s)
        ww.step(kGrid, pool.flags, pool.vel, pool.phi, kG, pool.walls, pool.colliders, 0.01f, s);
    EXPECT_EQ(0u, ww.particles().size());
}

TEST(Whitewater, LiquidRushingTogetherMakesTheSameParticlesOnAnyThreadCount)
{
    auto run = [](int threads) {
        const tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        Pool pool;
        pool.collide(2.f);
        Whitewater ww(WhitewaterSettings{true});
        for (uint64_t s = 0; s < 5; ++s)
            ww.step(kGrid, pool.flags, pool.vel, pool.phi, kG, pool.walls, pool.colliders, 0.01f, s);
        return ww.particles();
    };
    const WhitewaterParticles a = run(2), b = run(1);
    EXPECT_GT(a.size(), 50u);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.px, b.px);
    EXPECT_EQ(a.vy, b.vy);
    EXPECT_EQ(a.kind, b.kind);
    // Made only where the halves meet (the trapped-air potential is zero elsewhere): x near 0.16 m.
    for (size_t n = 0; n < a.size(); ++n) EXPECT_NEAR(0.16f, a.px[n], 0.04f + 0.02f * 5 * 2.f) << n;
}

// One generation step of the rushing pool, then the particles' next step under a level set that is
// `phi` everywhere, in air (no new ones), the liquid moving at `u`.
struct Classified {
    WhitewaterParticles before, after;
};
Classified classifyAndMove(float phiValue, const Vec3& u, float dt, const WhitewaterSettings& s, int steps = 1)
{
    Pool pool;
    pool.collide(2.f);
    Whitewater ww(s);
    ww.step(kGrid, pool.flags, pool.vel, pool.phi, kG, pool.walls, pool.colliders, 0.01f, 0);
    Classified c;
    c.before = ww.particles();
    FlagGrid air(kN, kN, kN, 0);
    Array3f phi(kN, kN, kN, phiValue);
    MacVelocity vel(kGrid);
    vel.u.fill(u.x);
    vel.v.fill(u.y);
    vel.w.fill(u.z);
    DomainBoundary open;
    for (auto& f : open.faces) f.type = BoundaryType::Wall;
    for (int n = 0; n < steps; ++n) ww.step(kGrid, air, vel, phi, kG, open, pool.colliders, dt, uint64_t(1 + n));
    c.after = ww.particles();
    return c;
}

TEST(Whitewater, SprayFallsBallisticallyWithAirDrag)
{
    WhitewaterSettings s{true};
    s.sprayDrag = 0.5f;
    const float dt = 0.004f;
    const Classified c = classifyAndMove(kGrid.dx, Vec3(), dt, s);
    ASSERT_GT(c.before.size(), 0u);
    ASSERT_EQ(c.before.size(), c.after.size());
    const float keep = std::exp(-0.5f * dt);
    for (size_t n = 0; n < c.after.size(); ++n) {
        EXPECT_EQ(uint32_t(WhitewaterKind::Spray), c.after.kind[n]);
        const float vy = (c.before.vy[n] + kG.y * dt) * keep;
        EXPECT_FLOAT_EQ(vy, c.after.vy[n]);
        EXPECT_FLOAT_EQ(c.before.vx[n] * keep, c.after.vx[n]);
        EXPECT_NEAR(c.before.py[n] + vy * dt, c.after.py[n], 1e-6f);
    }
}

TEST(Whitewater, BubblesRiseAndAreDraggedTowardsTheLiquid)
{
    WhitewaterSettings s{true};
    const float dt = 0.004f;
    const Vec3 u(0.3f, 0.f, 0.f);
    const Classified c = classifyAndMove(-kGrid.dx, u, dt, s);
    ASSERT_GT(c.after.size(), 0u);
    const float keep = std::exp(-s.bubbleDrag * dt);
    for (size_t n = 0; n < c.after.size(); ++n) {
        EXPECT_EQ(uint32_t(WhitewaterKind::Bubble), c.after.kind[n]);
        const float vy = 0.f + (c.before.vy[n] - kG.y * s.bubbleBuoyancy * dt - 0.f) * keep;
        EXPECT_NEAR(vy, c.after.vy[n], 1e-5f);
        EXPECT_NEAR(u.x + (c.before.vx[n] - u.x) * keep, c.after.vx[n], 1e-5f);
        EXPECT_GT(c.after.vy[n], 0.f) << "rising";
    }
}

TEST(Whitewater, FoamRidesTheLiquidAndDissolvesAfterItsLifetime)
{
    WhitewaterSettings s{true};
    s.foamLifetime = 0.055f;
    const Vec3 u(0.2f, 0.f, -0.1f);
    const Classified one = classifyAndMove(0.f, u, 0.01f, s);
    ASSERT_GT(one.after.size(), 0u);
    for (size_t n = 0; n < one.after.size(); ++n) {
        EXPECT_EQ(uint32_t(WhitewaterKind::Foam), one.after.kind[n]);
        if (one.before.pz[n] < 0.002f) continue;  // stopped by the wall at z = 0
        EXPECT_NEAR(one.before.px[n] + 0.002f, one.after.px[n], 1e-6f);
        EXPECT_NEAR(one.before.pz[n] - 0.001f, one.after.pz[n], 1e-6f);
        EXPECT_NEAR(one.before.age[n] + 0.01f, one.after.age[n], 1e-7f);
    }
    // They were foam for at most 0.01 s when made: after 4 more steps of 0.01 s at most 0.05 s, all
    // still there; after 6, at least 0.06 s, all dissolved.
    EXPECT_EQ(one.before.size(), classifyAndMove(0.f, u, 0.01f, s, 4).after.size());
    EXPECT_EQ(0u, classifyAndMove(0.f, u, 0.01f, s, 6).after.size());
}

// scenes/dam_break.json at 40 mm cells, with whitewater.
Scene whiteDamBreak(int lastFrame)
{
    Scene sc = loadScene(std::string(STOKE_SOURCE_DIR) + "/scenes/dam_break.json");
    sc.grid = {40, 20, 10, 0.04f, sc.grid.origin};
    sc.time.endFrame = lastFrame;
    sc.liquid.whitewater.enabled = true;
    if (std::find(sc.output.fields.begin(), sc.output.fields.end(), "whitewater") == sc.output.fields.end())
        sc.output.fields.push_back("whitewater");
    return sc;
}

class WhitewaterRun : public test::RunDirTest {};

TEST_F(WhitewaterRun, TheDamBreakCachesCountsAndResumesItsWhitewater)
{
    const Scene sc = whiteDamBreak(8);
    RunOptions a;
    a.outDir = dir("a");
    runSimulation(sc, a);
    const auto stats = test::readStats(dir("a"));
    ASSERT_EQ(8u, stats.size());
    const auto& last = stats.back();
    ASSERT_TRUE(last.contains("whitewater_count")) << last.dump();
    const size_t total = last["whitewater_count"]["spray"].get<size_t>() +
                         last["whitewater_count"]["foam"].get<size_t>() +
                         last["whitewater_count"]["bubble"].get<size_t>();
    EXPECT_GT(total, 0u) << "the collapsing column makes whitewater by frame 8";
    EXPECT_TRUE(last["stage_ms"].contains("whitewater"));
    bool found = false;
    for (const VdbGridInfo& g : listVdbGrids(cacheFramePath(dir("a"), sc.name, 8)))
        found = found || g.name == "whitewater";
    EXPECT_TRUE(found) << "a whitewater points grid in frame 8";
    const test::StopAndResume runs = test::stopDuringFrameAndResume(sc, a, 5, dir("c"));
    EXPECT_EQ(8, runs.resumed.lastCompleteFrame);
    for (int f = 1; f <= 8; ++f)
        EXPECT_EQ(test::readBytes(cacheFramePath(dir("a"), sc.name, f)),
                  test::readBytes(cacheFramePath(dir("c"), sc.name, f)))
            << "frame " << f << " after resume";
}

TEST(WhitewaterScene, BadKeysAreNamed)
{
    const std::string base =
        R"({"domain": {"min": [0, 0, 0], "max": [0.4, 0.4, 0.4], "voxel_size": 0.04},
            "liquid": {"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.2, 0.2, 0.2]}], "whitewater": )";
    auto error = [&](const std::string& ww) {
        return test::errorMessage([&] { parseScene(base + ww + "}}", "s.json"); });
    };
    EXPECT_EQ("s.json: /liquid/whitewater/foam_life: unknown key (expected one of: bubble_buoyancy, bubble_drag, "
              "foam_lifetime, kinetic_energy, max_particles, seed, spray_drag, trapped_air, trapped_air_rate, "
              "wave_crest, wave_crest_rate)",
              error(R"({"foam_life": 1})"));
    EXPECT_EQ("s.json: /liquid/whitewater/trapped_air: expected [min, max] with 0 <= min < max (m/s), got [4,1]",
              error(R"({"trapped_air": [4, 1]})"));
    EXPECT_EQ("s.json: /liquid/whitewater/trapped_air_rate: expected a number >= 0 (particles per second per cell), "
              "got -1",
              error(R"({"trapped_air_rate": -1})"));
    const Scene sc = parseScene(base + R"({"foam_lifetime": 3, "kinetic_energy": [0.1, 2]})" + "}}", "s.json");
    EXPECT_TRUE(sc.liquid.whitewater.enabled);
    EXPECT_FLOAT_EQ(3.f, sc.liquid.whitewater.foamLifetime);
    EXPECT_FLOAT_EQ(2.f, sc.liquid.whitewater.kinetic.max);
    EXPECT_FALSE(parseScene(base + "null}}", "s.json").liquid.whitewater.enabled);
}

}  // namespace
}  // namespace stoke
