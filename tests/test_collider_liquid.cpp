// Colliders that pour liquid (colliders[].emit.liquid, solver/liquid/collider_liquid_emission.h):
// the volume they add follows rate x time, the particles leave the surface at its own velocity
// plus the emitter's, a resumed run pours what a straight one does, and bad keys are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "solver/core/errors.h"
#include "solver/io/vdb_cache.h"
#include "solver/liquid/collider_liquid_emission.h"
#include "solver/liquid/liquid_solver.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "tests/run_test_support.h"

namespace stoke {
namespace {

// A closed tank 0.5 x 0.8 x 0.5 m of 25 mm cells, no liquid at the start, one collider as given.
Scene pouringTank(const std::string& collider, float voxel = 0.025f)
{
    return parseScene(R"({"domain": {"min": [0, 0, 0], "max": [0.5, 0.8, 0.5], "voxel_size": )" +
                          std::to_string(voxel) + R"(},
        "time": {"fps": 24, "end_frame": 30, "cfl": 1.0, "max_substeps": 8},
        "liquid": {"particles_per_cell": 8},
        "colliders": [)" + collider + "]}",
                      "pour.json");
}

const char* kStaticSphere = R"({"shape": {"type": "sphere", "center": [0.25, 0.6, 0.25], "radius": 0.08},
                                "emit": {"liquid": {"rate": 0.05, "velocity": [0, -0.5, 0], "frames": [1, 12]}}})";

// 12 frames at 0.05 m^3/s pour 0.025 m^3 (a pool 0.1 m, four cells, deep). Frame 1 pours
// rate / fps in particles of dx^3 / particles_per_cell; later the reseeding thins the particles
// that crowd on the sphere's top (they leave it downwards), and the volume control holds the
// volume they stand for: the pooled liquid's surface holds 0.025 m^3 within 5% at frame 30
// (measured: 3.5% over).
TEST(ColliderLiquid, PouredVolumeIsRateTimesTime)
{
    const Scene sc = pouringTank(kStaticSphere);
    LiquidSolver solver(sc);
    const double perParticle = std::pow(0.025, 3) / 8.0;
    double t = 0.0;
    size_t poured = 0;
    for (int f = 1; f <= 30; ++f) {
        const double end = f / 24.0;
        while (t < end - 1e-12) {
            const double dt = std::min(end - t, 0.025 / std::max(1e-3, double(solver.speedBound(f))));
            solver.step(float(dt), t += dt, f);
        }
        if (f == 1) poured = solver.liquidParticles()->size();
    }
    const double volume = solver.liquidVolume();
    std::printf("poured 0.025 m^3: %zu particles in frame 1, %zu at frame 30, surface volume %.5f m^3\n", poured,
                solver.liquidParticles()->size(), volume);
    // Within 1%: the reseeding may already thin a cell or two where the jitter crowded particles.
    EXPECT_NEAR(0.05 / 24.0 / perParticle, double(poured), 0.01 * 0.05 / 24.0 / perParticle) << "frame 1's particles";
    EXPECT_NEAR(0.025, volume, 0.05 * 0.025) << "the pooled liquid's surface volume at frame 30";
}

// A sphere keyframed at 1 m/s along x pours with velocity [0, -0.5, 0] relative to itself: its new
// particles move at (1, -0.5, 0) m/s, from the shell just outside it.
TEST(ColliderLiquid, ParticlesLeaveAtTheSurfacesVelocityPlusTheEmitters)
{
    const Scene sc = pouringTank(R"({"shape": {"type": "sphere", "center": [0, 0, 0], "radius": 0.08},
        "animation": {"keys": [{"time": 0, "translate": [0.15, 0.6, 0.25]},
                               {"time": 1, "translate": [1.15, 0.6, 0.25]}]},
        "emit": {"liquid": {"rate": 0.05, "velocity": [0, -0.5, 0]}}})");
    LiquidSolver solver(sc);
    const float dt = 1.f / 240.f;
    solver.step(dt, dt, 1);
    const LiquidParticles& p = *solver.liquidParticles();
    ASSERT_GT(p.size(), 0u);
    for (size_t n = 0; n < p.size(); ++n) {
        const Vec3 x(p.px[n], p.py[n], p.pz[n]);
        const float d = solver.colliders()[0]->signedDistance(x);
        EXPECT_GT(d, -1e-4f) << "particle " << n << " outside the sphere";
        EXPECT_LT(d, 2.f * sc.grid.dx) << "particle " << n << " in the shell";
    }
    // What the first substep emitted, before the transfers gave the particles the grid's velocity:
    // the emission is a function of the substep's time alone, so the call gives it again.
    LiquidParticles emitted;
    uint32_t next = 0;
    FlagGrid flags(sc.grid.nx, sc.grid.ny, sc.grid.nz, 0);
    ASSERT_GT(emitColliderLiquid(sc, solver.colliders(), flags, 1, dt, dt, &next, &emitted), 0u);
    for (size_t n = 0; n < emitted.size(); ++n) {
        EXPECT_NEAR(1.f, emitted.vx[n], 1e-3f);
        EXPECT_NEAR(-0.5f, emitted.vy[n], 1e-3f);
        EXPECT_NEAR(0.f, emitted.vz[n], 1e-3f);
    }
}

class ColliderLiquidRun : public test::RunDirTest {};

// The count poured by a substep is a function of time alone: a run stopped at frame 4 and resumed
// writes the same bytes as a straight one.
TEST_F(ColliderLiquidRun, ResumedRunPoursWhatAStraightOneDoes)
{
    Scene sc = pouringTank(kStaticSphere, 0.05f);
    sc.time.endFrame = 8;
    RunOptions a;
    a.outDir = dir("a");
    runSimulation(sc, a);
    const test::StopAndResume runs = test::stopDuringFrameAndResume(sc, RunOptions(), 5, dir("b"));
    EXPECT_TRUE(runs.stopped.cancelled);
    EXPECT_EQ(8, runs.resumed.lastCompleteFrame);
    for (int f = 1; f <= 8; ++f)
        EXPECT_EQ(test::readBytes(cacheFramePath(dir("a"), sc.name, f)),
                  test::readBytes(cacheFramePath(dir("b"), sc.name, f)))
            << "frame " << f;
}

std::string loadError(const std::string& text)
{
    return test::errorMessage([&] { parseScene(text, "pour.json"); });
}

TEST(ColliderLiquid, BadEmittersAreRefusedNamingTheKey)
{
    const std::string domain = R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [8, 8, 8]}, )";
    const std::string sphere = R"({"shape": {"type": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.2}, "emit": )";
    const std::string liquid = R"("liquid": {"particles_per_cell": 8}, )";
    EXPECT_EQ("pour.json: /colliders/0/emit/liquid: a liquid emitter needs a liquid scene (a \"liquid\" block); a gas "
              "scene's collider emits \"density\", \"fuel\" or \"temperature\"",
              loadError(domain + R"("colliders": [)" + sphere + R"({"liquid": {"rate": 0.01}}}]})"));
    EXPECT_EQ("pour.json: /colliders/0/emit/liquid/rate: expected a rate > 0 in m^3 per second, got -1",
              loadError(domain + liquid + R"("colliders": [)" + sphere + R"({"liquid": {"rate": -1}}}]})"));
    EXPECT_EQ("pour.json: /colliders/0/emit/density: a liquid scene's collider emits only \"liquid\" (its frames go "
              "inside it)",
              loadError(domain + liquid + R"("colliders": [)" + sphere +
                        R"({"liquid": {"rate": 0.01}, "density": 1}}]})"));
    EXPECT_EQ("pour.json: /colliders/0/emit: a liquid scene's collider emits \"liquid\": {\"rate\": m^3/s, "
              "\"velocity\", \"frames\"}",
              loadError(domain + liquid + R"("colliders": [)" + sphere + R"({"density": 1}}]})"));
    const std::string unknown = loadError(domain + liquid + R"("colliders": [)" + sphere +
                                          R"({"liquid": {"rate": 0.01, "speed": 2}}}]})");
    EXPECT_EQ(0u, unknown.rfind("pour.json: /colliders/0/emit/liquid/speed: unknown key", 0)) << unknown;
}

}  // namespace
}  // namespace stoke
