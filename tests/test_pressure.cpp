// Tests of the pressure projection (Bridson, "Fluid Simulation for Computer Graphics", ch. 5) and
// of its two solvers, MGPCG (McAdams, Sifakis and Teran 2010) and PCG with MIC(0): divergence after
// projection, prescribed faces, resolution-independent multigrid convergence, agreement of the two
// solvers, singular (closed) systems, determinism across thread counts, and fields that must not
// change.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "solver/core/errors.h"
#include "solver/step/pressure.h"

namespace stoke {
namespace {

constexpr float kFloatEps = 1.1920929e-7f;

GridSpec makeGrid(int nx, int ny, int nz, float dx)
{
    GridSpec g;
    g.nx = nx;
    g.ny = ny;
    g.nz = nz;
    g.dx = dx;
    return g;
}

FlagGrid fluidFlags(const GridSpec& g)
{
    return FlagGrid(g.nx, g.ny, g.nz, kCellFluid);
}

// Marks cells whose centre lies within radius (in cells) of centre (in cell-index space) as solid.
void addSolidSphere(FlagGrid* flags, float ci, float cj, float ck, float radius)
{
    for (int k = 0; k < flags->nz(); ++k)
        for (int j = 0; j < flags->ny(); ++j)
            for (int i = 0; i < flags->nx(); ++i) {
                const float dx = i - ci, dy = j - cj, dz = k - ck;
                if (dx * dx + dy * dy + dz * dz <= radius * radius) (*flags)(i, j, k) = kCellSolid;
            }
}

MacVelocity randomVelocity(const GridSpec& g, uint32_t seed, float amplitude)
{
    MacVelocity v(g);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(-amplitude, amplitude);
    for (int a = 0; a < 3; ++a) {
        Array3f& c = v.component(a);
        for (size_t n = 0; n < c.size(); ++n) c[n] = dist(rng);
    }
    return v;
}

MacVelocity uniformVelocity(const GridSpec& g, const Vec3& value)
{
    MacVelocity v(g);
    v.u.fill(value.x);
    v.v.fill(value.y);
    v.w.fill(value.z);
    return v;
}

PressureSettings settings(PressureSolverType solver, double tolerance, int maxIterations)
{
    PressureSettings s;
    s.solver = solver;
    s.tolerance = tolerance;
    s.maxIterations = maxIterations;
    return s;
}

const char* solverName(PressureSolverType t)
{
    return t == PressureSolverType::Mgpcg ? "MGPCG" : "PCG-MIC(0)";
}

// sqrt of the sum over fluid cells of div^2, 1/s: |b|_2 / dx of the scaled system.
double divergenceNorm(const GridSpec& g, const FlagGrid& flags, const MacVelocity& vel)
{
    Array3f div;
    computeDivergence(g, flags, vel, &div);
    double s = 0.0;
    for (size_t n = 0; n < div.size(); ++n) s += double(div[n]) * double(div[n]);
    return std::sqrt(s);
}

double maxAbs(const Array3f& a)
{
    double m = 0.0;
    for (size_t n = 0; n < a.size(); ++n) m = std::max(m, double(std::abs(a[n])));
    return m;
}

double maxAbsDifference(const Array3f& a, const Array3f& b)
{
    double m = 0.0;
    for (size_t n = 0; n < a.size(); ++n) m = std::max(m, double(std::abs(a[n] - b[n])));
    return m;
}

double maxVelocityDifference(const MacVelocity& a, const MacVelocity& b)
{
    return std::max(
        {maxAbsDifference(a.u, b.u), maxAbsDifference(a.v, b.v), maxAbsDifference(a.w, b.w)});
}

double maxSpeed(const MacVelocity& v)
{
    return std::max({maxAbs(v.u), maxAbs(v.v), maxAbs(v.w)});
}

bool sameBytes(const Array3f& a, const Array3f& b)
{
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

bool sameBytes(const MacVelocity& a, const MacVelocity& b)
{
    return sameBytes(a.u, b.u) && sameBytes(a.v, b.v) && sameBytes(a.w, b.w);
}

// After a converged projection, div = -r / dx cell by cell, and |r|_inf <= |r|_2 <= tol |b|_2, so
// max |div| <= tol |div*|_2. Storing the updated velocity in float rounds each of the six faces by
// up to an ulp of the speed, and the divergence sums them in float: 16 ulps of the speed / dx
// covers both.
double divergenceBound(double tolerance, double divNormBefore, double speed, float dx)
{
    return tolerance * divNormBefore + 16.0 * kFloatEps * speed / dx;
}

struct Problem {
    GridSpec grid;
    FlagGrid flags;
    DomainBoundary boundary;
    MacVelocity solid;
    MacVelocity vel;
};

// The mixed problem: x- wall sliding tangentially (its normal velocity is 0), y- wall blowing in at
// 0.3 m/s, x+ open (which keeps the system compatible), the other faces static walls, and a solid
// sphere translating at (0.2, -0.1, 0.05) m/s inside a random velocity field.
Problem mixedProblem(int nx, int ny, int nz, uint32_t seed)
{
    Problem p;
    p.grid = makeGrid(nx, ny, nz, 0.1f);
    p.flags = fluidFlags(p.grid);
    addSolidSphere(&p.flags, 0.45f * nx, 0.5f * ny, 0.5f * nz, 0.2f * std::min({nx, ny, nz}));
    p.boundary.faces[kXMinus].velocity = Vec3(0.f, 0.5f, 0.f);
    p.boundary.faces[kYMinus].velocity = Vec3(0.f, 0.3f, 0.f);
    p.boundary.faces[kXPlus].type = BoundaryType::Open;
    p.solid = uniformVelocity(p.grid, Vec3(0.2f, -0.1f, 0.05f));
    p.vel = randomVelocity(p.grid, seed, 1.f);
    return p;
}

// --- the projection ------------------------------------------------------------------------------

class MixedBoundaries : public ::testing::TestWithParam<PressureSolverType> {};

TEST_P(MixedBoundaries, DivergenceWithinToleranceAndPrescribedFacesExact)
{
    const PressureSolverType type = GetParam();
    Problem p = mixedProblem(33, 30, 29, 7);  // odd sizes: coarse levels round up
    MacVelocity enforced = p.vel;
    enforceBoundaryVelocity(p.flags, p.boundary, p.solid, &enforced);
    const double divBefore = divergenceNorm(p.grid, p.flags, enforced);

    const double tol = 1e-6;
    PressureSolver solver(p.grid);
    Array3f pressure;
    const SolveStats stats = solver.project(settings(type, tol, 1000), p.flags, p.boundary, p.solid,
                                            0.02f, &p.vel, &pressure);
    std::printf("[ mixed    ] %s: %d iterations, relative residual %.3g\n", solverName(type),
                stats.iterations, stats.relativeResidual);
    ASSERT_TRUE(stats.converged);
    EXPECT_LE(stats.relativeResidual, tol);

    const double maxDiv = maxDivergence(p.grid, p.flags, p.vel);
    const double bound = divergenceBound(tol, divBefore, maxSpeed(p.vel), p.grid.dx);
    std::printf("[ mixed    ] %s: max |div| %.3g 1/s (before: |div|_2 %.3g), bound %.3g\n",
                solverName(type), maxDiv, divBefore, bound);
    EXPECT_LE(maxDiv, bound) << "max |div u| after projection must be below tol |div u*|_2";

    // Prescribed faces hold exactly the wall, inflow or solid velocity (bitwise).
    const int nx = p.grid.nx, ny = p.grid.ny, nz = p.grid.nz;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) EXPECT_EQ(p.vel.u(0, j, k), 0.f) << "x- wall, normal part 0";
    for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
            EXPECT_EQ(p.vel.v(i, 0, k), 0.3f) << "y- wall blows in at 0.3 m/s";
            EXPECT_EQ(p.vel.v(i, ny, k), 0.f) << "y+ wall";
        }
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            EXPECT_EQ(p.vel.w(i, j, 0), 0.f);
            EXPECT_EQ(p.vel.w(i, j, nz), 0.f);
        }
    int solidFaces = 0;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 1; i < nx; ++i)
                if (isSolid(p.flags(i - 1, j, k)) || isSolid(p.flags(i, j, k))) {
                    EXPECT_EQ(p.vel.u(i, j, k), 0.2f);
                    ++solidFaces;
                }
    for (int k = 0; k < nz; ++k)
        for (int j = 1; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                if (isSolid(p.flags(i, j - 1, k)) || isSolid(p.flags(i, j, k))) {
                    EXPECT_EQ(p.vel.v(i, j, k), -0.1f);
                }
    for (int k = 1; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                if (isSolid(p.flags(i, j, k - 1)) || isSolid(p.flags(i, j, k))) {
                    EXPECT_EQ(p.vel.w(i, j, k), 0.05f);
                }
    EXPECT_GT(solidFaces, 100) << "the sphere must be resolved by the grid";
}

INSTANTIATE_TEST_SUITE_P(BothSolvers, MixedBoundaries,
                         ::testing::Values(PressureSolverType::Mgpcg, PressureSolverType::Pcg),
                         [](const auto& info) {
                             return std::string(info.param == PressureSolverType::Mgpcg ? "Mgpcg"
                                                                                        : "Pcg");
                         });

// --- multigrid convergence -----------------------------------------------------------------------

struct CubeRun {
    SolveStats stats;
    double seconds = 0.0;
};

// A cube with x+ and y+ open, the other faces walls, and a random divergent velocity field.
CubeRun solveCube(int n, double tol, PressureSolver* solver, uint32_t seed)
{
    const GridSpec g = makeGrid(n, n, n, 1.f / float(n));
    const FlagGrid flags = fluidFlags(g);
    DomainBoundary boundary;
    boundary.faces[kXPlus].type = BoundaryType::Open;
    boundary.faces[kYPlus].type = BoundaryType::Open;
    const MacVelocity solid(g);
    MacVelocity vel = randomVelocity(g, seed, 1.f);
    Array3f pressure(n, n, n, 0.f);
    const auto t0 = std::chrono::steady_clock::now();
    CubeRun run;
    run.stats = solver->project(settings(PressureSolverType::Mgpcg, tol, 200), flags, boundary,
                                solid, 0.01f, &vel, &pressure);
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return run;
}

TEST(Mgpcg, IterationsDoNotGrowWithResolution)
{
    const double tol = 1e-6;
    int lo = 1 << 30, hi = 0;
    for (int n : {32, 64, 128}) {
        PressureSolver solver(makeGrid(n, n, n, 1.f / float(n)));
        const CubeRun run = solveCube(n, tol, &solver, 11);
        std::printf(
            "[ mgpcg    ] %d^3 to %.0e: %d iterations, relative residual %.3g, %.1f ms "
            "(first call, with setup)\n",
            n, tol, run.stats.iterations, run.stats.relativeResidual, 1e3 * run.seconds);
        ::testing::Test::RecordProperty("iterations_" + std::to_string(n), run.stats.iterations);
        EXPECT_TRUE(run.stats.converged) << n << "^3";
        EXPECT_LE(run.stats.relativeResidual, tol);
        lo = std::min(lo, run.stats.iterations);
        hi = std::max(hi, run.stats.iterations);
        if (n == 128) {
            // Timing only, no assertion: the same topology again (set-up cached), zero initial
            // guess, the default tolerance.
            const CubeRun timed = solveCube(n, 1e-5, &solver, 12);
            std::printf(
                "[ mgpcg    ] 128^3 to 1e-5: %d iterations, %.1f ms (projection, set-up "
                "cached, zero initial guess)\n",
                timed.stats.iterations, 1e3 * timed.seconds);
            EXPECT_TRUE(timed.stats.converged);
        }
    }
    EXPECT_LE(hi - lo, 3) << "MGPCG iterations must stay within +-3 from 32^3 to 128^3";
}

// --- the two solvers agree -----------------------------------------------------------------------

TEST(Solvers, MgpcgAgreesWithPcgMic0)
{
    Problem a = mixedProblem(32, 32, 32, 3);
    Problem b = a;
    Array3f pa, pb;
    PressureSolver sa(a.grid), sb(b.grid);
    const double tol = 1e-8;
    const SolveStats st1 = sa.project(settings(PressureSolverType::Mgpcg, tol, 1000), a.flags,
                                      a.boundary, a.solid, 0.02f, &a.vel, &pa);
    const SolveStats st2 = sb.project(settings(PressureSolverType::Pcg, tol, 2000), b.flags,
                                      b.boundary, b.solid, 0.02f, &b.vel, &pb);
    ASSERT_TRUE(st1.converged);
    ASSERT_TRUE(st2.converged);
    const double dp = maxAbsDifference(pa, pb) / maxAbs(pa);
    const double du = maxVelocityDifference(a.vel, b.vel);
    std::printf(
        "[ agree    ] 32^3 to 1e-8: MGPCG %d iterations, PCG-MIC(0) %d iterations; "
        "max |dp| / max |p| = %.3g, max |du| = %.3g m/s\n",
        st1.iterations, st2.iterations, dp, du);
    EXPECT_LT(dp, 1e-4) << "both solve the same system to 1e-8";
    EXPECT_LT(du, 1e-4 * maxSpeed(a.vel));
    EXPECT_LT(st1.iterations, st2.iterations) << "multigrid must beat MIC(0) at equal tolerance";
}

// --- singular systems ----------------------------------------------------------------------------

TEST(ClosedBox, RandomFieldConvergesAndIsDivergenceFree)
{
    for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        Problem p = mixedProblem(30, 28, 26, 5);
        p.boundary = DomainBoundary();  // all static walls: no Dirichlet condition anywhere
        p.boundary.faces[kZMinus].velocity = Vec3(0.4f, -0.2f, 0.f);  // tangential: no flux
        MacVelocity enforced = p.vel;
        enforceBoundaryVelocity(p.flags, p.boundary, p.solid, &enforced);
        const double divBefore = divergenceNorm(p.grid, p.flags, enforced);
        PressureSolver solver(p.grid);
        Array3f pressure;
        const double tol = 1e-6;
        const SolveStats stats = solver.project(settings(type, tol, 1000), p.flags, p.boundary,
                                                p.solid, 0.02f, &p.vel, &pressure);
        const double maxDiv = maxDivergence(p.grid, p.flags, p.vel);
        double mean = 0.0, count = 0.0;
        for (size_t n = 0; n < pressure.size(); ++n)
            if (isFluid(p.flags[n])) {
                mean += pressure[n];
                count += 1.0;
            }
        mean /= count;
        std::printf(
            "[ closed   ] %s: %d iterations, residual %.3g, max |div| %.3g 1/s, mean p "
            "%.3g (max |p| %.3g) m^2/s^2\n",
            solverName(type), stats.iterations, stats.relativeResidual, maxDiv, mean,
            maxAbs(pressure));
        EXPECT_TRUE(stats.converged) << solverName(type);
        EXPECT_LE(maxDiv, divergenceBound(tol, divBefore, maxSpeed(p.vel), p.grid.dx));
        EXPECT_LT(std::abs(mean), 1e-5 * maxAbs(pressure)) << "the pressure is kept mean-free";
    }
}

TEST(ClosedBox, IncompatibleInflowLeavesOnlyTheMeanDivergence)
{
    // A closed box whose y- wall blows in at 0.3 m/s: no divergence-free field exists. The
    // projection removes everything but the mean, so div u = -inflow / volume = -0.3 / (ny dx)
    // in every cell (net outflow is negative), to the solver's tolerance.
    const GridSpec g = makeGrid(24, 20, 16, 0.05f);
    const FlagGrid flags = fluidFlags(g);
    DomainBoundary boundary;
    boundary.faces[kYMinus].velocity = Vec3(0.f, 0.3f, 0.f);
    MacVelocity vel = randomVelocity(g, 9, 0.5f);
    const MacVelocity solid(g);
    MacVelocity enforced = vel;
    enforceBoundaryVelocity(flags, boundary, solid, &enforced);
    const double divBefore = divergenceNorm(g, flags, enforced);
    PressureSolver solver(g);
    Array3f pressure;
    const double tol = 1e-8;
    const SolveStats stats = solver.project(settings(PressureSolverType::Mgpcg, tol, 200), flags,
                                            boundary, solid, 0.02f, &vel, &pressure);
    EXPECT_TRUE(stats.converged);
    const double expected = -0.3 / (g.ny * double(g.dx));
    Array3f div;
    computeDivergence(g, flags, vel, &div);
    double worst = 0.0;
    for (size_t n = 0; n < div.size(); ++n) worst = std::max(worst, std::abs(div[n] - expected));
    const double bound = divergenceBound(tol, divBefore, maxSpeed(vel), g.dx);
    std::printf(
        "[ closed   ] incompatible inflow: %d iterations, div %.6g 1/s expected "
        "everywhere, worst deviation %.3g (bound %.3g)\n",
        stats.iterations, expected, worst, bound);
    EXPECT_LE(worst, bound) << "div u must equal the uniform inflow per volume";
}

double shellRadius(int i, int j, int k, float c)
{
    return std::sqrt(double((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c)));
}

TEST(Pocket, SealedFluidInsideASolidShellIsHandled)
{
    // An open domain with a hollow solid shell whose velocity contracts towards its centre: the
    // pocket inside sees no Dirichlet face and an influx it cannot balance. The solve must still
    // converge; outside the shell the field is divergence-free, inside only the uniform mean
    // influx per volume is left.
    const int n = 32;
    const GridSpec g = makeGrid(n, n, n, 1.f / n);
    FlagGrid flags = fluidFlags(g);
    const float c = 15.5f;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double r = shellRadius(i, j, k, c);
                if (r >= 6.0 && r <= 9.0) flags(i, j, k) = kCellSolid;
            }
    DomainBoundary boundary;
    boundary.faces[kYPlus].type = BoundaryType::Open;
    MacVelocity solid(g);
    for (int a = 0; a < 3; ++a) {
        Array3f& s = solid.component(a);
        for (int k = 0; k < s.nz(); ++k)
            for (int j = 0; j < s.ny(); ++j)
                for (int i = 0; i < s.nx(); ++i) {
                    // Face position in cell units from the minimum corner; the centre is c + 1/2.
                    const Vec3 x(i + 0.5f * (a != 0), j + 0.5f * (a != 1), k + 0.5f * (a != 2));
                    s(i, j, k) = -0.05f * (x[a] - (c + 0.5f));
                }
    }
    const MacVelocity vel = randomVelocity(g, 21, 1.f);
    MacVelocity enforced = vel;
    enforceBoundaryVelocity(flags, boundary, solid, &enforced);
    const double divBefore = divergenceNorm(g, flags, enforced);
    const double tol = 1e-6;
    for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        MacVelocity v = vel;
        PressureSolver solver(g);
        Array3f pressure;
        const SolveStats stats =
            solver.project(settings(type, tol, 1000), flags, boundary, solid, 0.01f, &v, &pressure);
        EXPECT_TRUE(stats.converged) << solverName(type);
        Array3f div;
        computeDivergence(g, flags, v, &div);
        double outside = 0.0, insideMean = 0.0, insideCount = 0.0;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const double r = shellRadius(i, j, k, c);
                    if (r > 9.0) outside = std::max(outside, double(std::abs(div(i, j, k))));
                    if (r < 6.0) {
                        insideMean += div(i, j, k);
                        insideCount += 1.0;
                    }
                }
        insideMean /= insideCount;
        double insideSpread = 0.0;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i)
                    if (shellRadius(i, j, k, c) < 6.0)
                        insideSpread =
                            std::max(insideSpread, std::abs(double(div(i, j, k)) - insideMean));
        const double bound = divergenceBound(tol, divBefore, maxSpeed(v), g.dx);
        std::printf(
            "[ pocket   ] %s: %d iterations; outside max |div| %.3g, inside mean div %.4g "
            "spread %.3g 1/s (bound %.3g)\n",
            solverName(type), stats.iterations, outside, insideMean, insideSpread, bound);
        EXPECT_LE(outside, bound);
        // The linear solid velocity -0.05 (x - x0) m/s per cell has div -0.15 / dx = -4.8 1/s.
        EXPECT_NEAR(insideMean, -0.15 / g.dx, 1e-3) << "the shell's influx cannot be removed";
        EXPECT_LE(insideSpread, bound) << "inside, only the uniform mean is left";
    }
}

TEST(EmptyCells, ActAsDirichletAir)
{
    // Cells that are neither fluid nor solid are empty (air, p = 0: Bridson's liquid convention).
    // A closed box whose top quarter is empty is therefore not singular; the fluid below ends up
    // divergence-free, and faces between two empty cells are left alone.
    const GridSpec g = makeGrid(28, 32, 24, 0.05f);
    FlagGrid flags = fluidFlags(g);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 24; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) flags(i, j, k) = 0;
    addSolidSphere(&flags, 14.f, 12.f, 12.f, 5.f);
    const DomainBoundary walls;
    const MacVelocity solid(g);
    for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        MacVelocity vel = randomVelocity(g, 41, 1.f);
        MacVelocity enforced = vel;
        enforceBoundaryVelocity(flags, walls, solid, &enforced);
        const double divBefore = divergenceNorm(g, flags, enforced);
        PressureSolver solver(g);
        Array3f pressure;
        const double tol = 1e-6;
        const SolveStats stats =
            solver.project(settings(type, tol, 1000), flags, walls, solid, 0.02f, &vel, &pressure);
        const double maxDiv = maxDivergence(g, flags, vel);
        std::printf("[ empty    ] %s: %d iterations, max |div| %.3g 1/s\n", solverName(type),
                    stats.iterations, maxDiv);
        EXPECT_TRUE(stats.converged) << solverName(type);
        EXPECT_LE(maxDiv, divergenceBound(tol, divBefore, maxSpeed(vel), g.dx));
        bool airUntouched = true;
        for (int k = 0; k < g.nz; ++k)
            for (int j = 26; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i)
                    airUntouched = airUntouched && vel.v(i, j, k) == enforced.v(i, j, k);
        EXPECT_TRUE(airUntouched) << "faces between two empty cells keep their velocity";
        EXPECT_EQ(pressure(3, 28, 3), 0.f) << "p = 0 in the air";
    }
}

TEST(Pocket, ManySealedPocketsEachKeepOnlyTheirMean)
{
    // 24 pockets of 2 x 2 x 2 fluid cells sealed in a solid slab whose velocity contracts: more
    // pockets than the solver sums by slices, so most take the run-by-run path. In each pocket
    // only its own mean divergence may remain.
    const GridSpec g = makeGrid(32, 16, 16, 1.f / 32);
    FlagGrid flags = fluidFlags(g);
    for (int k = 2; k < 14; ++k)
        for (int j = 2; j < 14; ++j)
            for (int i = 2; i < 30; ++i) flags(i, j, k) = kCellSolid;
    std::vector<std::array<int, 3>> corners;
    for (int pk = 4; pk <= 8; pk += 4)
        for (int pj = 4; pj <= 8; pj += 4)
            for (int pi = 4; pi <= 24; pi += 4) {
                corners.push_back({pi, pj, pk});
                for (int k = pk; k < pk + 2; ++k)
                    for (int j = pj; j < pj + 2; ++j)
                        for (int i = pi; i < pi + 2; ++i) flags(i, j, k) = kCellFluid;
            }
    DomainBoundary boundary;
    boundary.faces[kXPlus].type = BoundaryType::Open;
    MacVelocity solid(g);
    for (int a = 0; a < 3; ++a) {
        Array3f& sv = solid.component(a);
        for (int k = 0; k < sv.nz(); ++k)
            for (int j = 0; j < sv.ny(); ++j)
                for (int i = 0; i < sv.nx(); ++i) {
                    const Vec3 x{float(i), float(j), float(k)};
                    sv(i, j, k) = -0.02f * x[a] * (1.f + 0.1f * float(a));
                }
    }
    const MacVelocity vel = randomVelocity(g, 51, 1.f);
    MacVelocity enforced = vel;
    enforceBoundaryVelocity(flags, boundary, solid, &enforced);
    const double divBefore = divergenceNorm(g, flags, enforced);
    const double tol = 1e-6;
    for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        MacVelocity v = vel;
        PressureSolver solver(g);
        Array3f pressure;
        const SolveStats stats = solver.project(settings(type, tol, 1000), flags, boundary, solid,
                                                0.01f, &v, &pressure);
        EXPECT_TRUE(stats.converged) << solverName(type);
        Array3f div;
        computeDivergence(g, flags, v, &div);
        const double bound = divergenceBound(tol, divBefore, maxSpeed(v), g.dx);
        // The solid's velocity -0.02 (1, 1.1, 1.2) * (i, j, k) m/s has div -0.066 / dx 1/s.
        const double expectedMean = -0.02 * 3.3 / g.dx;
        double worstSpread = 0.0, worstMean = 0.0;
        for (const auto& c : corners) {
            double mean = 0.0;
            for (int k = c[2]; k < c[2] + 2; ++k)
                for (int j = c[1]; j < c[1] + 2; ++j)
                    for (int i = c[0]; i < c[0] + 2; ++i) mean += div(i, j, k) / 8.0;
            worstMean = std::max(worstMean, std::abs(mean - expectedMean));
            for (int k = c[2]; k < c[2] + 2; ++k)
                for (int j = c[1]; j < c[1] + 2; ++j)
                    for (int i = c[0]; i < c[0] + 2; ++i)
                        worstSpread = std::max(worstSpread, std::abs(div(i, j, k) - mean));
        }
        double outside = 0.0;
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i)
                    if (i < 2 || i >= 30 || j < 2 || j >= 14 || k < 2 || k >= 14)
                        outside = std::max(outside, double(std::abs(div(i, j, k))));
        std::printf(
            "[ pockets  ] %s: %d iterations; 24 pockets: worst spread %.3g, worst |mean - "
            "%.4g| %.3g; outside max |div| %.3g 1/s (bound %.3g)\n",
            solverName(type), stats.iterations, worstSpread, expectedMean, worstMean, outside,
            bound);
        EXPECT_LE(worstSpread, bound) << "inside a pocket, only its mean divergence is left";
        EXPECT_LE(worstMean, 1e-4 * std::abs(expectedMean))
            << "each pocket keeps the influx its walls impose";
        EXPECT_LE(outside, bound);
    }
}

// --- determinism ---------------------------------------------------------------------------------

struct Result {
    MacVelocity vel;
    Array3f pressure;
    SolveStats stats;
};

Result solveOnce(PressureSolverType type)
{
    Problem p = mixedProblem(40, 36, 34, 17);
    PressureSolver solver(p.grid);
    Result r;
    r.stats = solver.project(settings(type, 1e-6, 1000), p.flags, p.boundary, p.solid, 0.02f,
                             &p.vel, &r.pressure);
    r.vel = p.vel;
    return r;
}

TEST(Determinism, SameBytesTwiceAndForOneOrTwoThreads)
{
    for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
        const Result a = solveOnce(type);
        const Result b = solveOnce(type);
        EXPECT_TRUE(sameBytes(a.vel, b.vel)) << solverName(type);
        EXPECT_TRUE(sameBytes(a.pressure, b.pressure)) << solverName(type);
        Result one, two;
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
            one = solveOnce(type);
        }
        {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
            two = solveOnce(type);
        }
        EXPECT_TRUE(sameBytes(one.vel, two.vel)) << solverName(type) << ": 1 vs 2 threads";
        EXPECT_TRUE(sameBytes(one.pressure, two.pressure))
            << solverName(type) << ": 1 vs 2 threads";
        EXPECT_TRUE(sameBytes(one.pressure, a.pressure)) << solverName(type);
        EXPECT_EQ(one.stats.iterations, two.stats.iterations);
    }
}

// --- fields that must not change -----------------------------------------------------------------

// u = curl (0, 0, psi) on the MAC grid, psi on the z-edges and zero on the x and y walls: the
// discrete divergence vanishes identically and the normal velocity is 0 on every wall.
MacVelocity streamFunctionField(const GridSpec& g)
{
    MacVelocity v(g);
    const double pi = 3.14159265358979323846;
    auto psi = [&](int i, int j, int k) {
        return (g.ny / pi) * std::sin(pi * i / g.nx) * std::sin(pi * j / g.ny) *
               (1.0 + 0.5 * std::sin(2.0 * pi * (k + 0.5) / g.nz));
    };
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i <= g.nx; ++i) v.u(i, j, k) = float(psi(i, j + 1, k) - psi(i, j, k));
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j <= g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v.v(i, j, k) = float(-(psi(i + 1, j, k) - psi(i, j, k)));
    return v;
}

TEST(Unchanged, DivergenceFreeAndZeroFields)
{
    const GridSpec g = makeGrid(32, 24, 20, 0.05f);
    const FlagGrid flags = fluidFlags(g);
    const MacVelocity solid(g);
    DomainBoundary open;
    open.faces[kZPlus].type = BoundaryType::Open;
    for (int b = 0; b < 2; ++b) {
        const DomainBoundary boundary = b == 0 ? DomainBoundary() : open;
        for (PressureSolverType type : {PressureSolverType::Mgpcg, PressureSolverType::Pcg}) {
            const MacVelocity original = streamFunctionField(g);
            MacVelocity vel = original;
            PressureSolver solver(g);
            Array3f pressure;
            const SolveStats stats = solver.project(settings(type, 1e-5, 500), flags, boundary,
                                                    solid, 0.02f, &vel, &pressure);
            const double change = maxVelocityDifference(vel, original);
            std::printf("[ unchanged] %s, %s: max speed %.3g m/s, max change %.3g m/s\n",
                        solverName(type), b == 1 ? "z+ open" : "closed", maxSpeed(original),
                        change);
            EXPECT_TRUE(stats.converged);
            EXPECT_LE(change, 1e-6) << "a divergence-free field is left unchanged within 1e-6 m/s";

            MacVelocity zero(g);
            Array3f p0;
            const SolveStats zs = solver.project(settings(type, 1e-5, 500), flags, boundary, solid,
                                                 0.02f, &zero, &p0);
            EXPECT_TRUE(zs.converged);
            EXPECT_EQ(zs.iterations, 0);
            EXPECT_LE(maxSpeed(zero), 1e-6) << "a zero field stays zero";
            EXPECT_EQ(maxAbs(p0), 0.0);
        }
    }
}

// --- divergence, warm start, errors --------------------------------------------------------------

TEST(Divergence, LinearFieldHasItsAnalyticDivergence)
{
    // u = (a x, b y, c z) has div = a + b + c; solid cells report 0.
    const GridSpec g = makeGrid(12, 10, 8, 0.1f);
    FlagGrid flags = fluidFlags(g);
    flags(3, 4, 5) = kCellSolid;
    MacVelocity v(g);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i <= g.nx; ++i) v.u(i, j, k) = 0.5f * i * g.dx;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j <= g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v.v(i, j, k) = -2.f * j * g.dx;
    for (int k = 0; k <= g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) v.w(i, j, k) = 0.25f * k * g.dx;
    Array3f div;
    computeDivergence(g, flags, v, &div);
    for (size_t n = 0; n < div.size(); ++n) {
        if (isSolid(flags[n])) {
            EXPECT_EQ(div[n], 0.f);
        } else {
            EXPECT_NEAR(div[n], -1.25, 1e-5) << "float face values, 1e-5 1/s";
        }
    }
    EXPECT_NEAR(maxDivergence(g, flags, v), 1.25, 1e-5);
}

TEST(WarmStart, PreviousPressureCutsTheIterations)
{
    Problem p = mixedProblem(32, 32, 32, 31);
    const MacVelocity input = p.vel;
    PressureSolver solver(p.grid);
    Array3f pressure;
    const PressureSettings s = settings(PressureSolverType::Mgpcg, 1e-6, 200);
    const SolveStats cold =
        solver.project(s, p.flags, p.boundary, p.solid, 0.02f, &p.vel, &pressure);
    // The same input again: the previous pressure is the answer but for its rounding to float.
    MacVelocity again = input;
    const SolveStats warm =
        solver.project(s, p.flags, p.boundary, p.solid, 0.02f, &again, &pressure);
    std::printf("[ warm     ] cold start %d iterations, warm start %d iterations\n",
                cold.iterations, warm.iterations);
    EXPECT_TRUE(warm.converged);
    EXPECT_LE(warm.iterations, cold.iterations / 2);
    EXPECT_LE(maxVelocityDifference(again, p.vel), 1e-4 * maxSpeed(p.vel));
}

TEST(Errors, BadInputsAreRejected)
{
    const GridSpec g = makeGrid(8, 8, 8, 0.1f);
    PressureSolver solver(g);
    const FlagGrid flags = fluidFlags(g);
    MacVelocity vel(g);
    Array3f pressure;
    const PressureSettings s;
    try {
        solver.project(s, FlagGrid(8, 8, 7), DomainBoundary(), MacVelocity(g), 0.01f, &vel,
                       &pressure);
        FAIL() << "mismatched flags accepted";
    } catch (const SimulationError& e) {
        EXPECT_STREQ(e.what(), "pressure projection: flags is 8x8x7, expected 8x8x8");
    }
    try {
        solver.project(s, flags, DomainBoundary(), MacVelocity(g), 0.f, &vel, &pressure);
        FAIL() << "dt = 0 accepted";
    } catch (const SimulationError& e) {
        EXPECT_STREQ(e.what(),
                     "pressure projection: dt must be a positive number of seconds, got "
                     "0.000000");
    }
    vel.u(3, 3, 3) = std::nanf("");
    EXPECT_THROW(solver.project(s, flags, DomainBoundary(), MacVelocity(g), 0.01f, &vel, &pressure),
                 SimulationError);
}

}  // namespace
}  // namespace stoke

