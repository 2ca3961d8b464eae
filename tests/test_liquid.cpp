// The FLIP liquid: transfers keep a uniform velocity exactly, a still pool stays still, a dam
// break keeps its volume, no particle ends inside a solid or outside the domain, runs are
// deterministic and resume to the same bytes, and the loader's liquid messages.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>

#include "solver/core/errors.h"
#include "solver/io/level_set_mesh.h"
#include "solver/io/vdb_cache.h"
#include "solver/liquid/flip_transfer.h"
#include "solver/liquid/liquid_solver.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/simulation.h"
#include "tests/run_test_support.h"

namespace stoke {
namespace {

Scene tank(const std::string& extra, int n = 16)
{
    return parseScene(R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [)" + std::to_string(n) + "," +
                          std::to_string(n) + "," + std::to_string(n) + R"(]},
                          "time": {"fps": 24, "end_frame": 48, "cfl": 1.0, "max_substeps": 12},)" +
                          extra + "}",
                      "tank.json");
}

TEST(FlipTransfer, UniformVelocityRoundTripsExactly)
{
    const Scene sc =
        tank(R"("liquid": {"regions": [{"type": "box", "min": [0.1, 0.1, 0.1], "max": [0.9, 0.6, 0.9]}]})");
    LiquidSolver solver(sc);
    LiquidParticles p = *solver.liquidParticles();
    ASSERT_GT(p.size(), 1000u);
    for (size_t n = 0; n < p.size(); ++n) p.vx[n] = 1.f, p.vy[n] = -2.f, p.vz[n] = 0.5f;
    MacVelocity grid(sc.grid), weights(sc.grid);
    particlesToGrid(sc.grid, p, &grid, &weights);
    for (float ratio : {0.f, 0.95f, 1.f}) {
        LiquidParticles q = p;
        gridToParticles(sc.grid, grid, grid, ratio, &q);
        for (size_t n = 0; n < q.size(); ++n) {
            // Only faces some particle reached hold the velocity; every particle's stencil is such.
            ASSERT_NEAR(1.f, q.vx[n], 1e-5f) << "particle " << n << ", FLIP ratio " << ratio;
            ASSERT_NEAR(-2.f, q.vy[n], 1e-5f);
            ASSERT_NEAR(0.5f, q.vz[n], 1e-5f);
        }
    }
}

TEST(FlipTransfer, ApicKeepsARigidRotation)
{
    // v = omega x (x - c) about z: linear in x, so P2G with the affine term and APIC's G2P give it
    // back, velocity and gradient, for every particle whose stencil the liquid covers.
    const Scene sc =
        tank(R"("liquid": {"method": "apic", "regions": [{"type": "box", "min": [0, 0, 0], "max": [1, 1, 1]}]})");
    LiquidSolver solver(sc);
    LiquidParticles p = *solver.liquidParticles();
    const float omega = 2.f;
    for (size_t n = 0; n < p.size(); ++n) {
        p.vx[n] = -omega * (p.py[n] - 0.5f);
        p.vy[n] = omega * (p.px[n] - 0.5f);
        p.vz[n] = 0.f;
        for (auto& c : p.c) c[n] = 0.f;
        p.c[1][n] = -omega;  // d vx / dy
        p.c[3][n] = omega;   // d vy / dx
    }
    MacVelocity grid(sc.grid);
    particlesToGrid(sc.grid, p, &grid, nullptr, true);
    LiquidParticles q = p;
    gridToParticlesApic(sc.grid, grid, &q);
    const float h = sc.grid.dx;
    int checked = 0;
    for (size_t n = 0; n < q.size(); ++n) {
        bool interior = true;  // a cell away from the walls, where every face has particles on both sides
        for (float x : {p.px[n], p.py[n], p.pz[n]}) interior = interior && x > 2.f * h && x < 1.f - 2.f * h;
        if (!interior) continue;
        ++checked;
        ASSERT_NEAR(p.vx[n], q.vx[n], 1e-4f) << "particle " << n;
        ASSERT_NEAR(p.vy[n], q.vy[n], 1e-4f);
        ASSERT_NEAR(0.f, q.vz[n], 1e-4f);
        ASSERT_NEAR(-omega, q.c[1][n], 1e-3f);
        ASSERT_NEAR(omega, q.c[3][n], 1e-3f);
    }
    EXPECT_GT(checked, 10000);
}

TEST(LiquidSolverTest, StillPoolStaysStill)
{
    // Water 0.375 m deep (6 whole cells) at rest under gravity, walls all round, for 2 s.
    const Scene sc = tank(R"("liquid": {"regions": [{"type": "box", "min": [0, 0, 0], "max": [1, 0.375, 1]}]})");
    LiquidSolver solver(sc);
    const float dt = 1.f / 24.f;
    double t = 0.0;
    for (int f = 1; f <= 48; ++f) solver.step(dt, t += dt, f);
    const LiquidParticles& p = *solver.liquidParticles();
    float fastest = 0.f;
    for (size_t n = 0; n < p.size(); ++n)
        fastest = std::max(fastest, std::sqrt(p.vx[n] * p.vx[n] + p.vy[n] * p.vy[n] + p.vz[n] * p.vz[n]));
    EXPECT_LT(fastest, 1e-3f) << "largest particle speed after 2 s, m/s";
}

TEST(LiquidSolverTest, ParticlesStayInTheDomainAndOutOfSolids)
{
    // A dam break onto a sphere.
    const Scene sc = tank(R"("liquid": {"regions": [{"type": "box", "min": [0, 0, 0], "max": [0.35, 0.8, 1]}]},
                             "colliders": [{"shape": {"type": "sphere", "center": [0.65, 0.15, 0.5],
                                                       "radius": 0.15}}])");
    LiquidSolver solver(sc);
    double t = 0.0;
    int steps = 0;
    for (int f = 1; f <= 12; ++f) {
        const double end = double(f) / 24.0;
        while (t < end - 1e-12) {
            const double dt =
                std::min(end - t, double(sc.time.cfl) * sc.grid.dx / std::max(1e-3f, solver.speedBound(f)));
            solver.step(float(dt), t += dt, f);
            ++steps;
            const LiquidParticles& p = *solver.liquidParticles();
            for (size_t n = 0; n < p.size(); ++n) {
                const Vec3 x(p.px[n], p.py[n], p.pz[n]);
                for (int a = 0; a < 3; ++a) {
                    ASSERT_GE(x[a], 0.f) << "particle " << p.id[n] << " after substep " << steps;
                    ASSERT_LE(x[a], 1.f) << "particle " << p.id[n] << " after substep " << steps;
                }
                ASSERT_GE(solver.colliders()[0]->signedDistance(x), 0.f) << "particle " << p.id[n] << " in the sphere";
            }
        }
    }
    EXPECT_GT(steps, 12);
    // Reseeding keeps every cell at most twice the seeding density.
    const GridSpec& g = sc.grid;
    const LiquidParticles& p = *solver.liquidParticles();
    std::vector<int> count(g.cellCount(), 0);
    for (size_t n = 0; n < p.size(); ++n) {
        int c[3];
        p.cellOf(g, n, c);
        ++count[solver.flags().index(c[0], c[1], c[2])];
    }
    for (int c : count) EXPECT_LE(c, 2 * sc.liquid.particlesPerCell);
}

// scenes/dam_break.json at 40 mm cells.
Scene coarseDamBreak(int lastFrame)
{
    Scene sc = loadScene(std::string(STOKE_SOURCE_DIR) + "/scenes/dam_break.json");
    sc.grid = {40, 20, 10, 0.04f, sc.grid.origin};
    sc.time.endFrame = lastFrame;
    return sc;
}

class LiquidRun : public test::RunDirTest {};

TEST_F(LiquidRun, DamBreakKeepsItsVolumeWithinTwoPercent)
{
    const Scene sc = coarseDamBreak(36);
    RunOptions run;
    run.outDir = dir("dam");
    runSimulation(sc, run);
    const auto stats = test::readStats(dir("dam"));
    ASSERT_EQ(36u, stats.size());
    const double v0 = stats.front()["liquid_volume_m3"].get<double>();
    // The surface lies about a third of a 40 mm cell outside the outermost particles: 6% more.
    EXPECT_NEAR(0.4 * 0.6 * 0.4, v0, 0.08 * 0.096) << "the column's volume, m^3";
    for (const auto& st : stats) {
        // The liquid's stages under their own names, none of the gas's (whose slots it once borrowed).
        for (const char* stage : {"sources", "p2g", "classify", "extrapolate", "gravity", "surface", "project", "g2p",
                                  "advect_particles", "reseed"})
            EXPECT_TRUE(st["stage_ms"].contains(stage)) << stage;
        for (const char* stage : {"advection", "pressure", "particles", "forces"})
            EXPECT_FALSE(st["stage_ms"].contains(stage)) << stage;
        EXPECT_NEAR(1.0, st["liquid_volume_m3"].get<double>() / v0, 0.02) << "frame " << st["frame"];
        EXPECT_LT(st["divergence_max"].get<double>(), 0.05) << "frame " << st["frame"];
    }
    // The front has moved: the surface reaches beyond the column by the end.
    const Array3f phi = readVdbFloatGrid(cacheFramePath(dir("dam"), sc.name, 36), "surface", sc.grid);
    bool reached = false;
    for (int k = 0; k < sc.grid.nz; ++k)
        for (int i = 0; i < sc.grid.nx; ++i) reached |= sc.grid.cellCentreWorld(i, 0, k).x > 0.8f && phi(i, 0, k) < 0.f;
    EXPECT_TRUE(reached) << "the water spread along the floor past x = 0.8 m";
    EXPECT_TRUE(std::filesystem::exists(meshFramePath(dir("dam"), "dam_break", 36))) << "the meshed surface";
}

// Every liquid stage runs in parallel (the particles binned by cell, scatters in fixed passes):
// one thread and two give the same bytes, and so does a run stopped and resumed.
TEST_F(LiquidRun, SameBytesForOneThreadOrTwoAndAfterAResume)
{
    const Scene sc = coarseDamBreak(8);
    RunOptions a;
    a.outDir = dir("a");
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        runSimulation(sc, a);
    }
    RunOptions b = a;
    b.outDir = dir("b");
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        runSimulation(sc, b);
    }
    const test::StopAndResume runs = test::stopDuringFrameAndResume(sc, a, 5, dir("c"));
    EXPECT_TRUE(runs.stopped.cancelled);
    EXPECT_EQ(8, runs.resumed.lastCompleteFrame);
    for (int f = 1; f <= 8; ++f) {
        const std::string bytes = test::readBytes(cacheFramePath(dir("a"), sc.name, f));
        ASSERT_FALSE(bytes.empty());
        EXPECT_EQ(bytes, test::readBytes(cacheFramePath(dir("b"), sc.name, f))) << "frame " << f << ", one thread";
        EXPECT_EQ(bytes, test::readBytes(cacheFramePath(dir("c"), sc.name, f))) << "frame " << f << " after resume";
    }
    // The checksum covers the particles, the checkpoint's last part: one flipped bit there is refused.
    const std::string ckpt = checkpointPath(dir("c"), sc.name);
    test::flipByte(ckpt, std::streamoff(std::filesystem::file_size(ckpt)) - 20);
    EXPECT_EQ(ckpt + ": the checkpoint is damaged (its checksum does not match its content)",
              test::errorMessage([&] { readCheckpointHeader(ckpt); }));
}

// Max error of the pressure inside a ball of liquid of radius R = 0.3 m with p = 0 outside, for
// Laplacian(p) = 6 (prescribed through the divergence), whose solution is p = r^2 - R^2.
double ballPressureError(int n, bool ghost, PressureSolverType solver, int* iterations = nullptr)
{
    const GridSpec g{n, n, n, 1.f / float(n), Vec3(0.f, 0.f, 0.f)};
    const double R = 0.3, dt = 0.01;
    FlagGrid flags(n, n, n, 0);
    Array3f phi(n, n, n), target(n, n, n, 0.f);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double r = length(g.cellCentreWorld(i, j, k) - Vec3(0.5f, 0.5f, 0.5f));
                phi(i, j, k) = float(r - R);
                if (r < R) {
                    flags(i, j, k) = kCellFluid;
                    target(i, j, k) = float(-6.0 * dt);
                }
            }
    DomainBoundary walls;
    MacVelocity vel(g), solid(g);
    vel.fill(0.f);
    solid.fill(0.f);
    PressureSettings ps;
    ps.solver = solver;
    ps.tolerance = 1e-6f;
    ps.maxIterations = 1000;
    Array3f p;
    PressureSolver projection(g);
    const SolveStats st =
        projection.project(ps, flags, walls, solid, float(dt), &vel, &p, &target, ghost ? &phi : nullptr);
    EXPECT_TRUE(st.converged) << n << (ghost ? " ghost" : " stair");
    if (iterations) *iterations = st.iterations;
    double worst = 0.0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                if (isFluid(flags(i, j, k))) {
                    const double r = length(g.cellCentreWorld(i, j, k) - Vec3(0.5f, 0.5f, 0.5f));
                    worst = std::max(worst, std::fabs(double(p(i, j, k)) - (r * r - R * R)));
                }
    return worst;
}

// The liquid's projection is the gas's PressureSolver with the ghost-fluid terms; pressure.solver
// picks its preconditioner for liquids as for gases.
TEST(FreeSurfacePressure, GhostFluidIsSecondOrderAtTheSurfaceAndStairStepsFirst)
{
    for (PressureSolverType solver : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        const char* name = solver == PressureSolverType::Mgpcg ? "mgpcg" : "pcg";
        SCOPED_TRACE(name);
        const double g16 = ballPressureError(16, true, solver), g32 = ballPressureError(32, true, solver),
                     g64 = ballPressureError(64, true, solver);
        const double s16 = ballPressureError(16, false, solver), s32 = ballPressureError(32, false, solver),
                     s64 = ballPressureError(64, false, solver);
        // Orders over the two halvings from 16 to 64 cells, in the max norm (which the surface's
        // changing position relative to the cells makes noisier than an average).
        const double ghostOrder = std::log2(g16 / g64) / 2.0, stairOrder = std::log2(s16 / s64) / 2.0;
        std::printf("%s: ball pressure error, ghost fluid: %.3g %.3g %.3g (order %.2f); stair-step: %.3g %.3g %.3g "
                    "(order %.2f)\n",
                    name, g16, g32, g64, ghostOrder, s16, s32, s64, stairOrder);
        EXPECT_GT(ghostOrder, 1.5);
        EXPECT_LT(stairOrder, 1.3);
        EXPECT_LT(g64, 0.1 * s64) << "ghost fluid is far more accurate at the same resolution";
    }
}

// The ghost-fluid diagonal on the finest level does not cost the multigrid preconditioner its
// reach (coarse levels keep the stair-step operator): it takes at most one iteration more than on
// the stair-step system, and its count grows far slower with resolution than MIC(0)'s. Measured to
// 1e-6: multigrid 5, 7, 9, 10 at 16, 32, 64, 128 cells across; MIC(0) 10, 15, 20, 32.
TEST(FreeSurfacePressure, GhostFluidKeepsMultigridIterationsLow)
{
    int ghost[2] = {}, stair[2] = {}, mic0[2] = {};
    const int sizes[2] = {16, 64};
    for (int s = 0; s < 2; ++s) {
        ballPressureError(sizes[s], true, PressureSolverType::Mgpcg, &ghost[s]);
        ballPressureError(sizes[s], false, PressureSolverType::Mgpcg, &stair[s]);
        ballPressureError(sizes[s], true, PressureSolverType::Pcg, &mic0[s]);
        std::printf("%d cells across: multigrid %d (stair-step %d), MIC(0) %d iterations\n", sizes[s], ghost[s],
                    stair[s], mic0[s]);
        EXPECT_LE(ghost[s], stair[s] + 1) << sizes[s];
    }
    EXPECT_LT(double(ghost[1]), 0.6 * double(mic0[1]));
    EXPECT_LT(double(ghost[1]) / double(ghost[0]), double(mic0[1]) / double(mic0[0]));
}

TEST(LevelSetMesh, SphereMeshIsOnTheSurfaceFacesOutAndEnclosesItsVolume)
{
    const GridSpec g{32, 32, 32, 1.f / 32.f, Vec3(0.f, 0.f, 0.f)};
    const float r = 0.3f, band = 3.f * g.dx;
    Array3f phi(g.nx, g.ny, g.nz);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                phi(i, j, k) = std::clamp(length(g.cellCentreWorld(i, j, k) - Vec3(0.5f, 0.5f, 0.5f)) - r, -band, band);
    std::vector<Vec3> normals;
    const TriangleMesh m = levelSetToMesh(g, phi, band, &normals);
    ASSERT_GT(m.triangles.size(), 1000u);
    double volume = 0.0, worst = 0.0, leastAlign = 1.0;
    for (size_t v = 0; v < m.positions.size(); ++v) {
        const Vec3 p(float(m.positions[v].x), float(m.positions[v].y), float(m.positions[v].z));
        const Vec3 radial = p - Vec3(0.5f, 0.5f, 0.5f);
        worst = std::max(worst, double(std::fabs(length(radial) - r)));
        leastAlign = std::min(leastAlign, double(dot(normals[v], radial / length(radial))));
    }
    for (const auto& t : m.triangles) {
        const Vec3d& a = m.positions[t[0]];
        const Vec3d& b = m.positions[t[1]];
        const Vec3d& c = m.positions[t[2]];
        volume += (a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x)) / 6.0;
    }
    EXPECT_LT(worst, 0.05 * g.dx) << "largest distance of a vertex from the sphere, m";
    EXPECT_GT(leastAlign, 0.98) << "normals point out";
    // Counter-clockwise from outside: the divergence theorem gives the volume with a + sign.
    EXPECT_NEAR(4.0 / 3.0 * 3.14159265 * r * r * r, volume, 0.02 * 4.0 / 3.0 * 3.14159265 * r * r * r);
}

std::string loadError(const std::string& text)
{
    try {
        parseScene(text, "water.json");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "no error";
}

TEST(LiquidScene, MessagesNameTheKey)
{
    const std::string d = R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [8, 8, 8]}, )";
    EXPECT_EQ("water.json: /liquid: a liquid needs at least one of \"regions\" or \"sources\", or a collider that "
              "emits \"liquid\"",
              loadError(d + R"("liquid": {}})"));
    EXPECT_EQ(
        "water.json: /liquid/flip_ratio: expected a FLIP fraction from 0 (PIC) to 1 (FLIP), got 1.5",
        loadError(
            d +
            R"("liquid": {"flip_ratio": 1.5, "regions": [{"type": "box", "min": [0, 0, 0], "max": [1, 0.5, 1]}]}})"));
    EXPECT_EQ("water.json: /liquid/regions/0: the shape lies entirely outside the domain",
              loadError(d + R"("liquid": {"regions": [{"type": "sphere", "center": [5, 5, 5], "radius": 0.5}]}})"));
}

}  // namespace
}  // namespace stoke
