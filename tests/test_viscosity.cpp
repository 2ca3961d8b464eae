// Implicit viscosity tests: decay of shear modes at the analytic rate exp(-nu k^2 t) under
// free-slip and no-slip walls, plane Couette flow as the steady state against a moving wall,
// stability far beyond the explicit limit, fixed faces, and thread-count determinism.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "solver/step/viscosity.h"
#include "tests/shear_mode.h"

using namespace stoke;

namespace {

const double kPi = 3.14159265358979323846;

GridSpec makeGrid(int nx, int ny, int nz, float dx)
{
    GridSpec g;
    g.nx = nx;
    g.ny = ny;
    g.nz = nz;
    g.dx = dx;
    return g;
}

using test::shearBoundary;

// Decays u_x = mode(y) over `steps` steps of dt; returns A(t) / A(0) by projection on the mode.
double decayRatio(bool noSlip, double nu, float dt, int steps, SolveStats* worst)
{
    const test::ShearMode shear(noSlip);
    const GridSpec& g = shear.grid;
    MacVelocity vel = shear.initial();
    const FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    const DomainBoundary b = shear.boundary();
    ViscositySolver solver(g);
    auto amplitude = [&]() { return shear.amplitude(vel); };
    const double a0 = amplitude();
    for (int s = 0; s < steps; ++s) {
        const SolveStats st = solver.diffuse(flags, b, float(nu), dt, 1e-7, 500, &vel);
        EXPECT_TRUE(st.converged);
        if (s == 0 || st.iterations > worst->iterations) *worst = st;
    }
    return amplitude() / a0;
}

}  // namespace

TEST(Viscosity, ShearModeDecaysAtTheAnalyticRate)
{
    const double nu = 0.05, k = kPi;
    const float dt = 0.1f;
    const int steps = 10;
    const double exact = std::exp(-nu * k * k * dt * steps);
    for (bool noSlip : {false, true}) {
        SolveStats st;
        const double ratio = decayRatio(noSlip, nu, dt, steps, &st);
        std::printf(
            "[ figures  ] %s: A/A0 %.5f, exact %.5f (%.2f%%), CG %d iterations, residual %.1e\n",
            noSlip ? "no-slip sin mode" : "free-slip cos mode", ratio, exact,
            100.0 * (ratio / exact - 1.0), st.iterations, st.relativeResidual);
        // Tolerance 3% relative (backward Euler's own error here is about 1.2%).
        EXPECT_NEAR(ratio, exact, 0.03 * exact) << (noSlip ? "no slip" : "free slip");
    }
}

TEST(Viscosity, CouetteFlowIsTheSteadyStateAgainstAMovingWall)
{
    const int ny = 16;
    const GridSpec g = makeGrid(4, ny, 4, 1.f / ny);
    DomainBoundary b = shearBoundary(true);
    const float wallSpeed = 2.f;
    b.faces[kYPlus].velocity = Vec3(wallSpeed, 0.f, 0.f);
    MacVelocity vel(g);
    const FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    ViscositySolver solver(g);
    // nu dt / L^2 = 1e3: one implicit step lands within 1e-4 of the steady state.
    const SolveStats st = solver.diffuse(flags, b, 1.f, 1000.f, 1e-7, 500, &vel);
    EXPECT_TRUE(st.converged);
    double worst = 0.0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i <= g.nx; ++i) {
                const double exact =
                    wallSpeed * (j + 0.5) * g.dx;  // u = U y / L, exact on the stencil
                worst = std::max(worst, std::abs(vel.u(i, j, k) - exact) / wallSpeed);
            }
    std::printf("[ figures  ] Couette: max error %.2e of the wall speed, CG %d iterations\n", worst,
                st.iterations);
    EXPECT_LE(worst, 1e-3) << "tolerance 1e-3 of the wall speed";
}

namespace {

struct RandomCase {
    GridSpec g = makeGrid(16, 16, 16, 0.01f);
    FlagGrid flags{16, 16, 16, kCellFluid};
    DomainBoundary b;
    MacVelocity vel{g};

    RandomCase()
    {
        b.faces[kXMinus].noSlip = true;
        b.faces[kXPlus].type = BoundaryType::Open;
        b.faces[kYMinus].type = BoundaryType::Inflow;
        b.faces[kYMinus].velocity = Vec3(0.f, 0.5f, 0.f);
        b.faces[kZPlus].noSlip = true;
        for (int k = 6; k < 9; ++k)
            for (int j = 5; j < 8; ++j)
                for (int i = 7; i < 10; ++i) flags(i, j, k) = kCellSolid;
        std::mt19937 rng(42);
        std::uniform_real_distribution<float> uni(-1.f, 1.f);
        for (int a = 0; a < 3; ++a)
            for (size_t n = 0; n < vel.component(a).size(); ++n) vel.component(a)[n] = uni(rng);
    }

    // Zeroes every prescribed face (wall and inflow normals, faces at solids), as a projection
    // with resting solids and walls would leave them.
    void zeroPrescribed()
    {
        for (int a = 0; a < 3; ++a) {
            Array3f& c = vel.component(a);
            for (int k = 0; k < c.nz(); ++k)
                for (int j = 0; j < c.ny(); ++j)
                    for (int i = 0; i < c.nx(); ++i) {
                        int idx[3] = {i, j, k};
                        const int n = g.count(a);
                        const bool wall = (idx[a] == 0 && b.isPrescribed(a, false)) ||
                            (idx[a] == n && b.isPrescribed(a, true));
                        int lo[3] = {i, j, k}, hi[3] = {i, j, k};
                        lo[a] = std::max(idx[a] - 1, 0);
                        hi[a] = std::min(idx[a], n - 1);
                        if (wall || isSolid(flags(lo[0], lo[1], lo[2])) ||
                            isSolid(flags(hi[0], hi[1], hi[2])))
                            c(i, j, k) = 0.f;
                    }
        }
    }
};

double maxAbs(const MacVelocity& v)
{
    double m = 0.0;
    for (int a = 0; a < 3; ++a)
        for (size_t n = 0; n < v.component(a).size(); ++n)
            m = std::max(m, double(std::abs(v.component(a)[n])));
    return m;
}

double energy(const MacVelocity& v)
{
    double e = 0.0;
    for (int a = 0; a < 3; ++a)
        for (size_t n = 0; n < v.component(a).size(); ++n)
            e += double(v.component(a)[n]) * v.component(a)[n];
    return e;
}

}  // namespace

TEST(Viscosity, StableFarBeyondTheExplicitLimit)
{
    RandomCase c;
    c.zeroPrescribed();
    const float nu = 1e-3f, dt = 10.f;  // nu dt / dx^2 = 100
    ViscositySolver solver(c.g);
    double maxBefore = maxAbs(c.vel), eBefore = energy(c.vel);
    const double e0 = eBefore;
    for (int s = 0; s < 3; ++s) {
        const SolveStats st = solver.diffuse(c.flags, c.b, nu, dt, 1e-6, 500, &c.vel);
        const double maxAfter = maxAbs(c.vel), eAfter = energy(c.vel);
        std::printf("[ figures  ] nu dt/dx^2 = 100, step %d: CG %d iterations, residual %.1e, "
                    "max |u| %.4f, energy / initial %.2e\n",
                    s, st.iterations, st.relativeResidual, maxAfter, eAfter / e0);
        EXPECT_TRUE(st.converged);
        ASSERT_TRUE(std::isfinite(maxAfter) && std::isfinite(eAfter));
        // Backward Euler with an M-matrix obeys a maximum principle (no growth beyond a 1e-4
        // relative margin for the CG tolerance), and with zero boundary data
        // |(I - nu dt L)^-1| < 1, so the energy falls strictly.
        EXPECT_LE(maxAfter, maxBefore * (1.0 + 1e-4));
        EXPECT_LT(eAfter, eBefore);
        maxBefore = maxAfter;
        eBefore = eAfter;
    }
}

TEST(Viscosity, PrescribedFacesAreHeldAtTheirValues)
{
    RandomCase c;  // random values on the prescribed faces too: each must stay bit for bit
    ViscositySolver solver(c.g);
    const MacVelocity start = c.vel;
    const SolveStats st = solver.diffuse(c.flags, c.b, 1e-3f, 1.f, 1e-6, 500, &c.vel);
    EXPECT_TRUE(st.converged);
    for (int k = 0; k < c.g.nz; ++k)
        for (int j = 0; j < c.g.ny; ++j) EXPECT_EQ(c.vel.u(0, j, k), start.u(0, j, k)) << "x- wall";
    for (int k = 0; k < c.g.nz; ++k)
        for (int i = 0; i < c.g.nx; ++i) {
            EXPECT_EQ(c.vel.v(i, 0, k), start.v(i, 0, k)) << "inflow face";
            EXPECT_EQ(c.vel.v(i, c.g.ny, k), start.v(i, c.g.ny, k)) << "y+ wall";
        }
    for (int k = 6; k < 9; ++k)
        for (int j = 5; j < 8; ++j)
            for (int i = 7; i <= 10; ++i)
                EXPECT_EQ(c.vel.u(i, j, k), start.u(i, j, k)) << "solid face";
    EXPECT_NE(c.vel.u(c.g.nx, 3, 3), start.u(c.g.nx, 3, 3)) << "an open face is an unknown";
    EXPECT_NE(c.vel.u(6, 6, 7), start.u(6, 6, 7)) << "a fluid face beside the solid is an unknown";
}

TEST(Viscosity, BitIdenticalAcrossThreadCounts)
{
    auto run = [](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        RandomCase c;
        ViscositySolver solver(c.g);
        solver.diffuse(c.flags, c.b, 1e-3f, 0.5f, 1e-6, 500, &c.vel);
        return c.vel;
    };
    const MacVelocity a = run(1), b = run(2);
    for (int ax = 0; ax < 3; ++ax)
        EXPECT_EQ(0,
                  std::memcmp(a.component(ax).data(), b.component(ax).data(),
                              a.component(ax).size() * sizeof(float)))
            << "component " << ax;
}

TEST(Viscosity, ZeroViscosityIsTheIdentityAndBadArgumentsThrow)
{
    RandomCase c;
    const MacVelocity before = c.vel;
    ViscositySolver solver(c.g);
    const SolveStats st = solver.diffuse(c.flags, c.b, 0.f, 0.1f, 1e-6, 100, &c.vel);
    EXPECT_TRUE(st.converged);
    EXPECT_EQ(st.iterations, 0);
    EXPECT_EQ(0, std::memcmp(before.u.data(), c.vel.u.data(), before.u.size() * sizeof(float)));
    EXPECT_THROW(solver.diffuse(c.flags, c.b, -1.f, 0.1f, 1e-6, 100, &c.vel),
                 std::invalid_argument);
    EXPECT_THROW(solver.diffuse(c.flags, c.b, 1.f, NAN, 1e-6, 100, &c.vel), std::invalid_argument);
}
