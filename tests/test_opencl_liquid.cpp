// The FLIP liquid on the OpenCL backend against the CPU's: the particle sort, the seeded particles,
// a dam break (FLIP and APIC), a pour from a source, a static sphere, a keyframed paddle, a skinned
// walker wading, an open face, two runs' bytes, and a cached run resumed through `runSimulation`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

#include "solver/cl/cl_backend.h"
#include "solver/cl/cl_liquid_particles.h"
#include "solver/cl/cl_liquid_solver.h"
#include "solver/core/errors.h"
#include "solver/io/vdb_cache.h"
#include "solver/liquid/liquid_solver.h"
#include "solver/liquid/whitewater.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

// A 1 m tank of n^3 cells with walls; `liquid` and `extra` are JSON members, `domain` members of
// the domain.
Scene tank(const std::string& liquid, int n = 16, const std::string& extra = "", const std::string& domain = "")
{
    return parseScene(R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [)" + std::to_string(n) + "," +
                          std::to_string(n) + "," + std::to_string(n) + "]" + domain + R"(},
                          "time": {"fps": 24, "end_frame": 48, "cfl": 1.0, "max_substeps": 12},
                          "gravity": [0, -9.81, 0], "liquid": )" +
                          liquid + extra + "}",
                      "tank.json");
}

const char* kDam = R"({"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.4, 0.7, 1]}]})";

// Particles by id: position and velocity.
struct Particle {
    float x[3], v[3];
};
std::map<uint32_t, Particle> byId(const LiquidParticles& p)
{
    std::map<uint32_t, Particle> m;
    for (size_t n = 0; n < p.size(); ++n)
        m[p.id[n]] = Particle{{p.px[n], p.py[n], p.pz[n]}, {p.vx[n], p.vy[n], p.vz[n]}};
    return m;
}

struct Parity {
    size_t cpuCount = 0, clCount = 0, matched = 0;
    uint32_t clMaxId = 0;
    float maxPosition = 0.f;  // m, over the particles both hold
    float maxVelocity = 0.f;  // m/s, the grid's faces
    float maxSpeed = 0.f;     // m/s, the CPU grid's largest |u|
    double cpuVolume = 0.0, clVolume = 0.0;
    int cpuIterations = 0, clIterations = 0;
};

// `substeps` substeps of dt on both backends, then the differences.
Parity runBoth(const Scene& scene, int substeps, float dt)
{
    LiquidSolver cpu(scene);
    ClLiquidSolver cl(scene);
    Parity r;
    double t = 0.0;
    for (int s = 0; s < substeps; ++s) {
        t += dt;
        const int frame = 1 + int(t * scene.time.fps - 1e-9);
        r.cpuIterations += cpu.step(dt, t, frame).pressure.iterations;
        const SubstepReport rep = cl.step(dt, t, frame);
        EXPECT_TRUE(rep.pressure.converged) << "substep " << s;
        r.clIterations += rep.pressure.iterations;
    }
    const auto a = byId(*cpu.liquidParticles()), b = byId(*cl.liquidParticles());
    r.cpuCount = a.size();
    r.clCount = b.size();
    for (const auto& [id, p] : a) {
        const auto it = b.find(id);
        if (it == b.end()) continue;
        ++r.matched;
        r.clMaxId = std::max(r.clMaxId, id);
        for (int c = 0; c < 3; ++c) r.maxPosition = std::max(r.maxPosition, std::fabs(p.x[c] - it->second.x[c]));
    }
    const MacVelocity& u = cpu.velocity();
    const MacVelocity& v = cl.velocity();
    for (int c = 0; c < 3; ++c) {
        r.maxVelocity = std::max(r.maxVelocity, test::maxDiff(u.component(c), v.component(c)));
        r.maxSpeed = std::max(r.maxSpeed, test::maxAbs(u.component(c)));
    }
    r.cpuVolume = cpu.liquidVolume();
    r.clVolume = cl.liquidVolume();
    std::printf("particles cpu %zu opencl %zu matched %zu; max position diff %.3g m; max face velocity diff %.3g m/s "
                "of %.3g; volume cpu %.6g opencl %.6g m^3; CG iterations cpu %d opencl %d\n",
                r.cpuCount, r.clCount, r.matched, r.maxPosition, r.maxVelocity, r.maxSpeed, r.cpuVolume, r.clVolume,
                r.cpuIterations, r.clIterations);
    return r;
}

// The parity bounds: the same particles (ids), positions within 1e-4 of a cell, face velocities
// within 1e-4 of the largest speed (issue 5's bound for velocities), volumes within 1e-5. Measured
// on PoCL: positions 2e-7 m (4e-6 of a 0.0625 m cell), velocities 1e-6 to 5e-6 of 2 m/s.
void expectParity(const Parity& r, const Scene& scene)
{
    EXPECT_EQ(r.cpuCount, r.clCount);
    EXPECT_EQ(r.matched, r.cpuCount);
    EXPECT_LT(r.maxPosition, 1e-4f * scene.grid.dx);
    EXPECT_LT(r.maxVelocity, 1e-4f * r.maxSpeed);
    EXPECT_NEAR(r.clVolume, r.cpuVolume, 1e-5 * r.cpuVolume);
    EXPECT_GT(r.maxSpeed, 0.5f) << "the liquid moved";
}

TEST(ClParticleBins, SortsByCellThenIdKeepsACapAndDropsTheGone)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(kDam, 4);
    ClRuntime rt;
    ClLiquidParticles bins(rt, sc.grid, false);
    // 40 particles in three cells, ids shuffled; every fifth is marked gone.
    LiquidParticles p;
    const float h = sc.grid.dx;
    const float centres[3][3] = {{0.5f, 0.5f, 0.5f}, {2.5f, 1.5f, 0.5f}, {3.5f, 3.5f, 3.5f}};
    for (uint32_t n = 0; n < 40; ++n) {
        const float* c = centres[n % 3];
        const uint32_t id = (n * 17u) % 40u;
        p.push(c[0] * h, c[1] * h, c[2] * h + 0.001f * float(n % 7), float(id), 0.f, 0.f, id);
    }
    bins.upload(p);
    std::vector<uint32_t> keys(bins.capacity(), 0);
    for (uint32_t n = 0; n < 40; n += 5) keys[n] = ClLiquidParticles::kGone;
    bins.keys().upload(rt, keys.data());
    const auto r = bins.sort(10);
    EXPECT_EQ(r.binned, 32u);
    EXPECT_EQ(r.kept, 30u);  // 11 in each of the first two cells, 10 in the third; capped at 10
    LiquidParticles out;
    bins.download(&out);
    ASSERT_EQ(out.size(), 30u);
    std::vector<uint32_t> count(sc.grid.cellCount()), start(sc.grid.cellCount());
    bins.cellCount().download(rt, count.data());
    bins.cellStart().download(rt, start.data());
    for (size_t n = 0; n < out.size(); ++n) {
        EXPECT_EQ(out.vx[n], float(out.id[n])) << "a particle's floats travel with its id";
        EXPECT_NE(out.id[n] % 5u, 99u);
        if (n > 0) {
            int a[3], b[3];
            out.cellOf(sc.grid, n - 1, a);
            out.cellOf(sc.grid, n, b);
            const size_t ca = size_t(a[0] + 4 * (a[1] + 4 * a[2])), cb = size_t(b[0] + 4 * (b[1] + 4 * b[2]));
            EXPECT_TRUE(ca < cb || (ca == cb && out.id[n - 1] < out.id[n])) << "slot " << n;
        }
    }
    // The gone particles (indices 0, 5, ...) are absent; each cell keeps its lowest ten ids.
    for (size_t n = 0; n < out.size(); ++n)
        for (uint32_t g = 0; g < 40; g += 5) EXPECT_NE(out.id[n], (g * 17u) % 40u);
    EXPECT_EQ(std::accumulate(count.begin(), count.end(), 0u), 30u);
    for (size_t c = 1; c < count.size(); ++c) EXPECT_EQ(start[c], start[c - 1] + count[c - 1]);
}

TEST(ClLiquid, SeedsTheCpuParticles)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(kDam);
    LiquidSolver cpu(sc);
    ClLiquidSolver cl(sc);
    const auto a = byId(*cpu.liquidParticles()), b = byId(*cl.liquidParticles());
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 5000u);
    for (const auto& [id, p] : a) {
        const auto it = b.find(id);
        ASSERT_NE(it, b.end()) << id;
        for (int c = 0; c < 3; ++c) ASSERT_EQ(p.x[c], it->second.x[c]) << "particle " << id;
    }
}

TEST(ClLiquid, DamBreakMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(kDam);
    expectParity(runBoth(sc, 12, 1.f / 96.f), sc);
}

// Whitewater runs on the host from the device's velocity, flags and level set read back: the same
// particles as the CPU's from fields that agree to 1e-4 of a cell (a draw can flip where a cell's
// mean count sits on a rounding edge: the counts within 2%, most positions within 1e-3 of a cell).
TEST(ClLiquid, DamBreakWhitewaterMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    Scene sc = tank(kDam);
    sc.liquid.whitewater.enabled = true;
    LiquidSolver cpu(sc);
    ClLiquidSolver cl(sc);
    const float dt = 1.f / 96.f;
    double t = 0.0;
    for (int s = 0; s < 16; ++s) {
        t += dt;
        cpu.step(dt, t, 1 + int(t * 24 - 1e-9));
        cl.step(dt, t, 1 + int(t * 24 - 1e-9));
    }
    ASSERT_TRUE(cpu.whitewater() && cl.whitewater());
    const WhitewaterParticles& a = cpu.whitewater()->particles();
    const WhitewaterParticles& b = cl.whitewater()->particles();
    std::printf("whitewater cpu %zu opencl %zu\n", a.size(), b.size());
    ASSERT_GT(a.size(), 20u) << "the collapsing dam makes whitewater";
    EXPECT_NEAR(double(a.size()), double(b.size()), 0.02 * double(a.size()));
    if (a.size() == b.size()) {
        size_t close = 0;
        for (size_t n = 0; n < a.size(); ++n)
            close += std::fabs(a.px[n] - b.px[n]) + std::fabs(a.py[n] - b.py[n]) < 1e-3f * sc.grid.dx ? 1 : 0;
        EXPECT_GT(double(close), 0.9 * double(a.size()));
    }
}

TEST(ClLiquid, ApicDamBreakMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc =
        tank(R"({"method": "apic", "regions": [{"type": "box", "min": [0, 0, 0], "max": [0.4, 0.7, 1]}]})");
    expectParity(runBoth(sc, 12, 1.f / 96.f), sc);
}

TEST(ClLiquid, PourEmitsTheCpuParticles)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(R"({"regions": [{"type": "box", "min": [0, 0, 0], "max": [1, 0.15, 1]}],
        "sources": [{"shape": {"type": "sphere", "center": [0.3, 0.7, 0.5], "radius": 0.12},
                      "velocity": [1, -0.5, 0]}]})");
    LiquidSolver seeded(sc);
    const Parity r = runBoth(sc, 12, 1.f / 96.f);
    expectParity(r, sc);
    EXPECT_GT(r.clMaxId, seeded.liquidParticles()->size() + 200) << "the source emitted";
}

// A keyframed sphere pouring liquid (colliders[].emit.liquid) over a pool: the same particles
// (made on the host by both) and the same flow on the device.
TEST(ClLiquid, PouringColliderEmitsTheCpuParticles)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(R"({"regions": [{"type": "box", "min": [0, 0, 0], "max": [1, 0.15, 1]}]})", 16,
                          R"(, "colliders": [{"shape": {"type": "sphere", "center": [0, 0, 0], "radius": 0.1},
                               "animation": {"keys": [{"time": 0, "translate": [0.3, 0.7, 0.5]},
                                                      {"time": 1, "translate": [0.7, 0.7, 0.5]}]},
                               "emit": {"liquid": {"rate": 0.02, "velocity": [0, -1, 0]}}}])");
    LiquidSolver seeded(sc);
    const Parity r = runBoth(sc, 12, 1.f / 96.f);
    expectParity(r, sc);
    // 12 substeps of 1/96 s at 0.02 m^3/s, at (1/16)^3 / 8 m^3 a particle.
    const double poured = 0.02 * 12.0 / 96.0 / (std::pow(1.0 / 16.0, 3) / 8.0);
    EXPECT_NEAR(double(r.clCount - seeded.liquidParticles()->size()), poured, 1.0) << "the collider poured";
}

TEST(ClLiquid, StaticSphereColliderMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(
        kDam, 16, R"(, "colliders": [{"shape": {"type": "sphere", "center": [0.55, 0.15, 0.5], "radius": 0.15}}])");
    expectParity(runBoth(sc, 24, 1.f / 96.f), sc);
    // No particle is left inside the sphere.
    ClLiquidSolver cl(sc);
    double t = 0.0;
    for (int s = 0; s < 24; ++s) cl.step(1.f / 96.f, t += 1.0 / 96.0, 1 + s / 4);
    const LiquidParticles& p = *cl.liquidParticles();
    float deepest = 1.f;
    for (size_t n = 0; n < p.size(); ++n)
        deepest = std::min(deepest, cl.colliders()[0]->signedDistance(Vec3(p.px[n], p.py[n], p.pz[n])));
    EXPECT_GE(deepest, 0.f);
}

TEST(ClLiquid, OpenFaceLetsTheLiquidGoAsTheCpuDoes)
{
    STOKE_REQUIRE_OPENCL();
    // The dam against an open x+ face: particles that cross it are removed on both backends.
    const Scene sc = tank(R"({"regions": [{"type": "box", "min": [0.6, 0, 0], "max": [1, 0.7, 1]}]})", 16, "",
                          R"(, "boundary": {"x+": {"type": "open"}})");
    LiquidSolver seeded(sc);
    const Parity r = runBoth(sc, 24, 1.f / 96.f);
    expectParity(r, sc);
    EXPECT_LT(r.clCount, seeded.liquidParticles()->size()) << "some particles left";
}

TEST(ClLiquid, TwoRunsGiveTheSameBytes)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(R"({"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.4, 0.7, 1]}],
        "sources": [{"shape": {"type": "sphere", "center": [0.7, 0.7, 0.5], "radius": 0.1},
                      "velocity": [-1, 0, 0]}]})");
    auto run = [&] {
        ClLiquidSolver cl(sc);
        double t = 0.0;
        for (int s = 0; s < 8; ++s) cl.step(1.f / 96.f, t += 1.0 / 96.0, 1 + s / 4);
        return std::make_pair(*cl.liquidParticles(), cl.velocity());
    };
    const auto a = run(), b = run();
    ASSERT_EQ(a.first.size(), b.first.size());
    for (size_t k = 0; k < a.first.floatArrays().size(); ++k)
        EXPECT_EQ(0, std::memcmp(a.first.floatArrays()[k]->data(), b.first.floatArrays()[k]->data(),
                                 a.first.size() * sizeof(float)))
            << "array " << k;
    EXPECT_EQ(a.first.id, b.first.id);
    test::expectSameBytes(a.second, b.second, {});
}

TEST(ClLiquid, KeyframedPaddleMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    // A box paddle sweeping through the dam at 1.2 m/s and turning 40 degrees about y: the device
    // takes the pose and measures the distance in the box's frame, as the CPU does.
    const Scene sc = tank(
        kDam, 16,
        R"(, "colliders": [{"name": "paddle",
             "shape": {"type": "box", "min": [-0.05, 0, -0.15], "max": [0.05, 0.5, 0.15]},
        "animation": {"keys": [{"time": 0, "translate": [0.1, 0, 0.5]},
                               {"time": 0.5, "translate": [0.7, 0, 0.5],
                                 "rotate": {"axis": [0, 1, 0], "angle_deg": 40}}]}}])");
    expectParity(runBoth(sc, 12, 1.f / 96.f), sc);
}

TEST(ClLiquid, SkinnedWalkerWadesAsOnTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    // scenes/assets/walker.gltf walking by its "Walk" clip through a pool 0.3 m deep, 5 cm cells.
    const Scene sc = parseScene(R"({
      "name": "walker_pool",
      "domain": {"min": [-0.4, 0.0, -0.4], "max": [1.2, 1.0, 0.4], "voxel_size": 0.05},
      "time": {"fps": 24, "start_frame": 10, "end_frame": 11, "cfl": 1.0},
      "gravity": [0, -9.81, 0],
      "liquid": {"regions": [{"type": "box", "min": [-0.4, 0, -0.4], "max": [1.2, 0.3, 0.4]}]},
      "colliders": [{"name": "walker", "shape": {"type": "mesh", "file": "assets/walker.gltf"},
                      "clip": {"name": "Walk"}}]
    })",
                                std::string(STOKE_SOURCE_DIR) + "/scenes/walker_pool_test.json");
    LiquidSolver cpu(sc);
    ClLiquidSolver cl(sc);
    EXPECT_EQ(cpu.speedBound(10), cl.speedBound(10));
    const float dt = 1.f / 96.f;
    double t = 9.0 / 24.0;
    for (int s = 0; s < 4; ++s) {
        t += dt;
        cpu.step(dt, t, 10);
        ASSERT_TRUE(cl.step(dt, t, 10).pressure.converged) << "substep " << s;
        ASSERT_EQ(0, std::memcmp(cpu.flags().data(), cl.flags().data(), cpu.flags().size())) << "substep " << s;
    }
    size_t solid = 0;
    for (size_t n = 0; n < cl.flags().size(); ++n) solid += isSolid(cl.flags()[n]);
    EXPECT_GT(solid, 20u) << "the walker is in the grid";
    // The walker's distance reaches the device sampled at cell centres: no particle is deeper in it
    // than a tenth of a cell (measured: 2.7 mm of a 5 cm cell).
    const LiquidParticles& p = *cl.liquidParticles();
    float deepest = 1.f;
    for (size_t n = 0; n < p.size(); ++n)
        deepest = std::min(deepest, cl.colliders()[0]->signedDistance(Vec3(p.px[n], p.py[n], p.pz[n])));
    EXPECT_GT(deepest, -0.1f * sc.grid.dx);
    float diff = 0.f, speed = 0.f;
    for (int c = 0; c < 3; ++c) {
        diff = std::max(diff, test::maxDiff(cpu.velocity().component(c), cl.velocity().component(c)));
        speed = std::max(speed, test::maxAbs(cpu.velocity().component(c)));
    }
    std::printf(
        "walker: deepest particle %.3g m inside, %zu particles (cpu %zu); face velocity diff %.3g of %.3g m/s\n",
        -double(deepest), p.size(), cpu.liquidParticles()->size(), double(diff), double(speed));
    // Measured on PoCL: the same 24,400 particles, face velocities within 2.2e-6 of 0.96 m/s.
    EXPECT_EQ(p.size(), cpu.liquidParticles()->size());
    EXPECT_GT(speed, 0.3f);
    EXPECT_LT(diff, 1e-4f * speed);
}

TEST(ClLiquid, OneCellThickTankMatchesTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    // A 16 x 16 x 1 tank: the z stencil has one sample, which the transfers must not step past.
    const Scene sc = parseScene(R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 0.0625], "voxel_size": 0.0625},
        "time": {"fps": 24, "end_frame": 48, "cfl": 1.0, "max_substeps": 12}, "gravity": [0, -9.81, 0],
        "liquid": {"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.4, 0.7, 1]}]}})",
                                "slab.json");
    expectParity(runBoth(sc, 12, 1.f / 96.f), sc);
}

TEST(ClLiquid, TheCpuResumesADeviceCheckpoint)
{
    STOKE_REQUIRE_OPENCL();
    // Six substeps on the device, its checkpoint read by the CPU solver, six more on both.
    const Scene sc = tank(R"({"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.4, 0.7, 1]}],
        "sources": [{"shape": {"type": "sphere", "center": [0.7, 0.7, 0.5], "radius": 0.1},
                      "velocity": [-1, 0, 0]}]})");
    const float dt = 1.f / 96.f;
    ClLiquidSolver cl(sc);
    double t = 0.0;
    for (int s = 0; s < 6; ++s) cl.step(dt, t += dt, 1 + s / 4);
    std::stringstream extra;
    cl.writeExtra(extra);
    LiquidSolver cpu(sc);
    SolverState state;
    state.velocity = cl.velocity();
    state.pressure = cl.pressure();
    state.stepIndex = cl.stepIndex();
    cpu.restore(state, nullptr);
    cpu.readExtra(extra, "memory");
    const LiquidParticles& resumed = *cpu.liquidParticles();
    EXPECT_TRUE(std::is_sorted(resumed.id.begin(), resumed.id.end())) << "the checkpoint is in id order";
    for (int s = 6; s < 12; ++s) {
        t += dt;
        cpu.step(dt, t, 1 + s / 4);
        cl.step(dt, t, 1 + s / 4);
    }
    const auto a = byId(*cpu.liquidParticles()), b = byId(*cl.liquidParticles());
    ASSERT_EQ(a.size(), b.size());
    float worst = 0.f;
    for (const auto& [id, p] : a) {
        const auto it = b.find(id);
        ASSERT_NE(it, b.end()) << "particle " << id;
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(p.x[c] - it->second.x[c]));
    }
    EXPECT_LT(worst, 1e-4f * sc.grid.dx);
}

TEST(ClLiquid, RestoreRejectsAnotherGrid)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(kDam, 8);
    ClLiquidSolver cl(sc);
    SolverState state;
    const Scene other = tank(kDam, 10);
    state.velocity.resize(other.grid);
    state.pressure.resize(10, 10, 10);
    try {
        cl.restore(state, nullptr);
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        EXPECT_STREQ(e.what(), "restore: the state's grid does not match the solver's");
    }
}

TEST(ClLiquid, RunSimulationCachesTheDeviceParticlesAndResumes)
{
    STOKE_REQUIRE_OPENCL();
    const Scene sc = tank(kDam, 12);
    // Per process: ctest runs this suite in both kernel forms at once.
    const std::string dir =
        (std::filesystem::temp_directory_path() / ("stoke_cl_liquid_run_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(dir);
    RunOptions opt;
    opt.outDir = dir;
    opt.lastFrame = 2;
    opt.makeSolver = [](const Scene& s) { return makeClGasSolver(s, 0); };
    runSimulation(sc, opt);
    // Frame 3 resumed from frame 2's checkpoint against frame 3 run straight through.
    RunOptions resumed = opt;
    resumed.firstFrame = 3;
    resumed.lastFrame = 3;
    resumed.resume = true;
    runSimulation(sc, resumed);
    const std::string straight = dir + "_straight";
    std::filesystem::remove_all(straight);
    RunOptions through = opt;
    through.outDir = straight;
    through.lastFrame = 3;
    runSimulation(sc, through);
    const Array3f a = readVdbFloatGrid(dir + "/cache/tank.0003.vdb", "surface", sc.grid);
    const Array3f b = readVdbFloatGrid(straight + "/cache/tank.0003.vdb", "surface", sc.grid);
    EXPECT_LT(test::maxAbs(a), 1.f);
    EXPECT_TRUE(test::sameBytes(a, b)) << "the resumed frame 3 differs from the straight run's";
    bool points = false;
    for (const VdbGridInfo& g : listVdbGrids(dir + "/cache/tank.0003.vdb"))
        points = points || (g.name == "liquid" && g.activeVoxels > 100);
    EXPECT_TRUE(points) << "frame 3 caches the liquid's points";
    std::filesystem::remove_all(dir);
    std::filesystem::remove_all(straight);
}

}  // namespace
}  // namespace stoke
