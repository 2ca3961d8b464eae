// Moving and emitting colliders on the OpenCL device against the CPU backend: the collider
// kernels bit for bit, the pressure solve's topology rebuilt when the flags change, a keyframed box
// swept through smoke at 32^3, an emitting collider, a skinned glTF character, and the same bytes
// for two device runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "solver/anim/keyframes.h"
#include "solver/cl/cl_colliders.h"
#include "solver/cl/cl_pressure.h"
#include "solver/cl/cl_smoke_solver.h"
#include "solver/core/errors.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/smoke_solver.h"
#include "tests/sim_test_scenes.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

using test::maxAbs;
using test::maxDiff;
using test::sameBytes;

// A 1 m box of 32^3 cells open at the top, a layer of smoke at mid height and a warm source below;
// a 0.2 x 0.12 x 0.2 m box sweeps through the layer along x at 0.6 m/s (0.4 cells a substep of
// 1/48 s) turning 30 degrees a second about z.
Scene sweptBox()
{
    Scene s = test::closedBox(32, 32, 32, 1e-5);
    s.name = "swept_box";
    s.boundary.faces[kYPlus].type = BoundaryType::Open;
    s.gas.vorticity = 0.3f;
    Source src;
    src.name = "warm";
    src.shape.type = ShapeType::Sphere;
    src.shape.center = Vec3(0.5f, 0.15f, 0.5f);
    src.shape.radius = 0.1f;
    src.density = 2.f;
    src.temperature = 400.f;
    s.sources.push_back(src);
    ColliderSpec c;
    c.name = "box";
    c.shape.type = ShapeType::Box;
    c.shape.min = Vec3(-0.1f, -0.06f, -0.1f);
    c.shape.max = Vec3(0.1f, 0.06f, 0.1f);
    c.animation.keys = {test::transformKey(0.0, Vec3(0.25f, 0.5f, 0.5f)),
                        test::transformKey(1.0, Vec3(0.85f, 0.5f, 0.5f), 30.0)};
    s.colliders.push_back(c);
    s.output.dir = "";
    return s;
}

// The layer of smoke both solvers start from: density 1 for 0.4 m < y < 0.6 m.
Array3f smokeLayer(const GridSpec& g)
{
    Array3f d(g.nx, g.ny, g.nz, 0.f);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const float y = g.cellCentreWorld(i, j, k).y;
                if (y > 0.4f && y < 0.6f) d(i, j, k) = 1.f;
            }
    return d;
}

struct Parity {
    float density = 0.f, temperature = 0.f, velocity = 0.f;  // max |cpu - cl| over each field's scale
    float speed = 0.f;
};

Parity compare(const Scene& scene, const SmokeSolver& cpu, const ClSmokeSolver& cl)
{
    Parity p;
    for (const Array3f* a : {&cpu.velocity().u, &cpu.velocity().v, &cpu.velocity().w})
        p.speed = std::max(p.speed, maxAbs(*a));
    const MacVelocity& vc = cpu.velocity();
    const MacVelocity& vg = cl.velocity();
    p.velocity = std::max({maxDiff(vc.u, vg.u), maxDiff(vc.v, vg.v), maxDiff(vc.w, vg.w)}) / p.speed;
    p.density = maxDiff(cpu.density(), cl.density()) / maxAbs(cpu.density());
    Array3f tc = cpu.temperature(), tg = cl.temperature();
    for (size_t n = 0; n < tc.size(); ++n) {
        tc[n] -= scene.gas.ambientTemperature;
        tg[n] -= scene.gas.ambientTemperature;
    }
    p.temperature = maxDiff(tc, tg) / std::max(maxAbs(tc), 1e-6f);
    return p;
}

size_t solidCellsHolding(const FlagGrid& flags, const Array3f& density, const Array3f& temperature, float ambient)
{
    size_t bad = 0;
    for (size_t n = 0; n < flags.size(); ++n)
        if (isSolid(flags[n]) && (density[n] != 0.f || temperature[n] != ambient)) ++bad;
    return bad;
}

TEST(OpenClColliders, ClearAndEmitKernelsRepeatTheCpuBits)
{
    STOKE_REQUIRE_OPENCL();
    Scene scene = sweptBox();
    scene.colliders[0].emit = ColliderEmit{4.f, 0.f, 450.f, 1, 100, std::nullopt};
    ColliderEmit fuelled{0.f, 7.f, std::nullopt, 1, 100, std::nullopt};
    ColliderSpec sphere;
    sphere.name = "ball";
    sphere.shape.type = ShapeType::Sphere;
    sphere.shape.center = Vec3(0.6f, 0.7f, 0.4f);
    sphere.shape.radius = 0.13f;
    sphere.emit = fuelled;
    scene.colliders.push_back(sphere);
    const GridSpec& g = scene.grid;
    const auto colliders = makeColliders(scene);
    for (const auto& c : colliders) c->update(0.3, 1.0 / 48.0);
    FlagGrid flags;
    MacVelocity solid;
    voxelizeColliders(g, colliders, &flags, &solid);

    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.f, 2.f);
    Array3f density(g.nx, g.ny, g.nz), temperature(g.nx, g.ny, g.nz), fuel(g.nx, g.ny, g.nz), flame(g.nx, g.ny, g.nz);
    for (size_t n = 0; n < density.size(); ++n) {
        density[n] = u(rng);
        temperature[n] = 250.f + 200.f * u(rng);
        fuel[n] = u(rng);
        flame[n] = 0.5f * u(rng);
    }
    ClRuntime rt;
    ClColliders dev(rt, g);
    ClBytes flagsDev(rt, g.cellCount());
    ClMac solidDev(rt, g);
    FlagGrid posedFlags;
    MacVelocity posedSolid;
    auto fresh = makeColliders(scene);
    dev.pose(fresh, 0.3, 1.0 / 48.0, &posedFlags, &posedSolid, &flagsDev, &solidDev);
    ASSERT_EQ(0, std::memcmp(flags.data(), posedFlags.data(), flags.size())) << "the host voxelisation";
    ClFloats d(rt, g.cellCount()), t(rt, g.cellCount()), f(rt, g.cellCount()), fl(rt, g.cellCount());
    d.upload(rt, density.data());
    t.upload(rt, temperature.data());
    f.upload(rt, fuel.data());
    fl.upload(rt, flame.data());
    dev.clearSolids(flagsDev, scene.gas.ambientTemperature, &d, &t, &f, &fl);
    dev.emit(scene, colliders, 3, 1.f / 48.f, &d, &t, &f);

    // The CPU twin: SmokeSolver::updateColliders' clearing, then applyColliderEmission.
    for (size_t n = 0; n < density.size(); ++n)
        if (isSolid(flags[n])) {
            density[n] = fuel[n] = flame[n] = 0.f;
            temperature[n] = scene.gas.ambientTemperature;
        }
    applyColliderEmission(scene, colliders, 3, 1.f / 48.f, &density, &temperature, &fuel);
    Array3f dg(g.nx, g.ny, g.nz), tg(g.nx, g.ny, g.nz), fg(g.nx, g.ny, g.nz), flg(g.nx, g.ny, g.nz);
    d.download(rt, dg.data());
    t.download(rt, tg.data());
    f.download(rt, fg.data());
    fl.download(rt, flg.data());
    EXPECT_TRUE(sameBytes(density, dg));
    EXPECT_TRUE(sameBytes(temperature, tg));
    EXPECT_TRUE(sameBytes(fuel, fg));
    EXPECT_TRUE(sameBytes(flame, flg));
    size_t solidCells = 0;
    for (size_t n = 0; n < flags.size(); ++n) solidCells += isSolid(flags[n]);
    EXPECT_GT(solidCells, 200u);
}

TEST(OpenClColliders, PressureRebuiltFromNewFlagsMatchesAFreshSolver)
{
    STOKE_REQUIRE_OPENCL();
    // A closed box (one sealed region) whose collider moves so that it seals off a pocket: the
    // rebuilt levels and regions must give the bytes of a solver built for the new flags.
    Scene scene = test::closedBox(24, 24, 24, 1e-6);
    const GridSpec& g = scene.grid;
    FlagGrid before(g.nx, g.ny, g.nz, kCellFluid), after(g.nx, g.ny, g.nz, kCellFluid);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j) {
            before(10, j, k) = j < 20 ? kCellSolid : kCellFluid;  // a wall with a gap at the top
            after(12, j, k) = kCellSolid;                         // moved and closed: two regions
        }
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    MacVelocity vel(g), solid(g);
    solid.fill(0.f);
    for (Array3f* a : {&vel.u, &vel.v, &vel.w})
        for (size_t n = 0; n < a->size(); ++n) (*a)[n] = u(rng);
    ClRuntime rt;
    ClReducer red(rt);
    ClPressure moved(rt, red, g, before, scene.boundary);
    EXPECT_FALSE(moved.setFlags(before));
    EXPECT_TRUE(moved.setFlags(after));
    ClPressure fresh(rt, red, g, after, scene.boundary);
    auto solve = [&](ClPressure& p, MacVelocity* out, Array3f* pressure) {
        *out = vel;
        const SolveStats st = test::projectOnDevice(rt, p, g, scene.pressure, after, solid, 0.02f, out, pressure);
        EXPECT_TRUE(st.converged);
        return st.iterations;
    };
    MacVelocity v1, v2;
    Array3f p1, p2;
    const int it1 = solve(moved, &v1, &p1), it2 = solve(fresh, &v2, &p2);
    EXPECT_EQ(it1, it2);
    EXPECT_TRUE(sameBytes(v1.u, v2.u) && sameBytes(v1.v, v2.v) && sameBytes(v1.w, v2.w));
    EXPECT_TRUE(sameBytes(p1, p2));
    const double initial = maxDivergence(g, after, vel, nullptr), left = maxDivergence(g, after, v1, nullptr);
    EXPECT_LT(left, 1e-5 * initial) << "max |div u| before the solve " << initial;
}

TEST(OpenClColliders, KeyframedBoxThroughSmokeAgreesWithTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    const Scene scene = sweptBox();
    SmokeSolver cpu(scene);
    ClSmokeSolver cl(scene);
    const Array3f layer = smokeLayer(scene.grid);
    cpu.density() = layer;
    cl.setDensity(layer);
    // The collider term is the same shared function: 0.6 m/s (plus the rotation's corner speed)
    // times the CFL number.
    EXPECT_EQ(cpu.speedBound(1), cl.speedBound(1));
    EXPECT_GT(cl.speedBound(1), scene.time.cfl * 0.6f);
    double t = 0.0;
    for (int s = 0; s < 10; ++s) {
        // As the planner: at most the CFL number of cells a substep at the CPU's bound.
        const int frame = 1 + s / 2;
        const float dt = std::min(1.f / 48.f, scene.time.cfl * scene.grid.dx / cpu.speedBound(frame));
        t += dt;
        cpu.step(dt, t, frame);
        const SubstepReport r = cl.step(dt, t, frame);
        ASSERT_TRUE(r.pressure.converged) << "step " << s;
        ASSERT_EQ(0, std::memcmp(cpu.flags().data(), cl.flags().data(), cpu.flags().size())) << "step " << s;
        EXPECT_EQ(0u, solidCellsHolding(cl.flags(), cl.density(), cl.temperature(), scene.gas.ambientTemperature))
            << "smoke or heat inside the solid after step " << s;
    }
    const FlagGrid start = SmokeSolver(scene).flags();
    EXPECT_NE(0, std::memcmp(start.data(), cl.flags().data(), start.size())) << "the box moved";
    const Parity p = compare(scene, cpu, cl);
    std::printf("  swept box, 10 substeps at 32^3: density %.3g, temperature %.3g, velocity %.3g (of %.3g m/s)\n",
                double(p.density), double(p.temperature), double(p.velocity), double(p.speed));
    // The host voxelises for both, so only the pressure solves' different paths to the same
    // residual differ. Measured on PoCL: density 1.0e-6, temperature 1.1e-6, velocity 6.1e-7 of
    // the field's scale; the bounds are more than ten times the largest.
    EXPECT_LE(p.density, 5e-5f);
    EXPECT_LE(p.temperature, 5e-5f);
    EXPECT_LE(p.velocity, 5e-5f);
    const double mc = cpu.totalDensity(), mg = cl.totalDensity();
    std::printf("  total density: cpu %.9g, opencl %.9g\n", mc, mg);
    EXPECT_NEAR(mg, mc, 1e-5 * mc);
    EXPECT_LT(cl.maxDivergence(), 1e-3 * p.speed / scene.grid.dx);
}

TEST(OpenClColliders, EmittingColliderAgreesOnTotalDensity)
{
    STOKE_REQUIRE_OPENCL();
    // The swept box emits smoke and heat from its surface as it moves; no smoke layer.
    Scene scene = sweptBox();
    scene.sources.clear();
    scene.colliders[0].emit = ColliderEmit{6.f, 0.f, 420.f, 1, 100, std::nullopt};
    SmokeSolver cpu(scene);
    ClSmokeSolver cl(scene);
    const float dt = 1.f / 48.f;
    double t = 0.0;
    for (int s = 0; s < 10; ++s) {
        t += dt;
        cpu.step(dt, t, 1 + s / 2);
        ASSERT_TRUE(cl.step(dt, t, 1 + s / 2).pressure.converged) << "step " << s;
    }
    const double mc = cpu.totalDensity(), mg = cl.totalDensity();
    const Parity p = compare(scene, cpu, cl);
    std::printf("  emitting box: total density cpu %.9g, opencl %.9g (relative %.3g); fields %.3g, %.3g, %.3g\n", mc,
                mg, std::fabs(mg - mc) / mc, double(p.density), double(p.temperature), double(p.velocity));
    // 6 units/s for 10 substeps of 1/48 s into a shell one cell thick round the box (0.176 m^2),
    // less what the moving solid takes back: within a third of that.
    const double shell = 0.176 * scene.grid.dx * 6.0 * 10.0 / 48.0;
    EXPECT_NEAR(mc, shell, shell / 3.0);
    // Measured on PoCL: 1.3e-8 relative on the total, 1.3e-6 on density.
    EXPECT_NEAR(mg, mc, 1e-4 * mc);
    EXPECT_LE(p.density, 5e-5f);
    EXPECT_EQ(0u, solidCellsHolding(cl.flags(), cl.density(), cl.temperature(), scene.gas.ambientTemperature));
}

TEST(OpenClColliders, TwoRunsWithAMovingEmittingColliderGiveTheSameBytes)
{
    STOKE_REQUIRE_OPENCL();
    Scene scene = sweptBox();
    scene.grid = {16, 16, 16, 1.f / 16.f, Vec3(0.f, 0.f, 0.f)};
    scene.colliders[0].emit = ColliderEmit{6.f, 0.f, 420.f, 1, 100, std::nullopt};
    EXPECT_GT(test::expectTwoOpenClRunsSameBytes(scene), 0.f);
}

TEST(OpenClColliders, SkinnedWalkerEmittingSmokeAgreesWithTheCpu)
{
    STOKE_REQUIRE_OPENCL();
    // scenes/assets/walker.gltf walking by its "Walk" clip through a closed room at 5 cm cells,
    // giving off warm smoke from its surface, over frames 10 and 11 of the walk.
    const Scene scene = parseScene(R"({
      "name": "walker_smoke",
      "domain": {"min": [-0.4, 0.0, -0.4], "max": [1.2, 1.0, 0.4], "voxel_size": 0.05,
                 "boundary": {"default": {"type": "wall"}, "y+": {"type": "open"}}},
      "time": {"fps": 24, "start_frame": 10, "end_frame": 11, "cfl": 2.0},
      "gas": {"vorticity": 0.2},
      "pressure": {"tolerance": 1e-05, "max_iterations": 200},
      "colliders": [{"name": "walker", "shape": {"type": "mesh", "file": "assets/walker.gltf"},
                     "clip": {"name": "Walk"}, "emit": {"density": 8, "temperature": 360}}]
    })", std::string(STOKE_SOURCE_DIR) + "/scenes/walker_smoke_test.json");
    SmokeSolver cpu(scene);
    ClSmokeSolver cl(scene);
    const float cpuBound = cpu.speedBound(10), clBound = cl.speedBound(10);
    EXPECT_EQ(cpuBound, clBound);
    // As the planner does: the CFL number of cells a substep at the bound, at most half a frame.
    const float dt = std::min(float(scene.frameSeconds() / 2.0), scene.time.cfl * scene.grid.dx / clBound);
    double t = 9.0 / 24.0;
    size_t solid = 0;
    for (int s = 0; s < 4; ++s) {
        t += dt;
        cpu.step(dt, t, 10);
        ASSERT_TRUE(cl.step(dt, t, 10).pressure.converged) << "step " << s;
        ASSERT_EQ(0, std::memcmp(cpu.flags().data(), cl.flags().data(), cpu.flags().size())) << "step " << s;
        EXPECT_EQ(0u, solidCellsHolding(cl.flags(), cl.density(), cl.temperature(), scene.gas.ambientTemperature));
    }
    for (size_t n = 0; n < cl.flags().size(); ++n) solid += isSolid(cl.flags()[n]);
    EXPECT_GT(solid, 20u) << "the walker is in the grid";
    const Parity p = compare(scene, cpu, cl);
    const double mc = cpu.totalDensity(), mg = cl.totalDensity();
    std::printf("  walker, 4 substeps of %.4g s: density %.3g, temperature %.3g, velocity %.3g (of %.3g m/s); total "
                "density relative %.3g\n",
                double(dt), double(p.density), double(p.temperature), double(p.velocity), double(p.speed),
                std::fabs(mg - mc) / mc);
    // Measured on PoCL: density 6.6e-7, temperature 1.9e-6, velocity 1.4e-6; total 2.2e-9.
    EXPECT_LE(p.density, 5e-5f);
    EXPECT_LE(p.temperature, 5e-5f);
    EXPECT_LE(p.velocity, 5e-5f);
    EXPECT_NEAR(mg, mc, 1e-4 * mc);
}

}  // namespace
}  // namespace stoke
