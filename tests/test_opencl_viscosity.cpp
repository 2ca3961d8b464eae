// The device viscosity solve (solver/cl/cl_viscosity.h) against its CPU twin, ViscositySolver:
// one diffuse call at 32^3 with every kind of boundary and a solid sphere, the decay of shear
// modes at the analytic rate exp(-nu k^2 t) on the device, and a viscous plume run on both
// backends plus the same bytes for two device runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "solver/cl/cl_smoke_solver.h"
#include "solver/cl/cl_viscosity.h"
#include "solver/sim/collider.h"
#include "solver/sim/smoke_solver.h"
#include "solver/step/viscosity.h"
#include "tests/shear_mode.h"
#include "tests/sim_test_scenes.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

using test::maxAbs;
using test::maxDiff;
using test::sameBytes;

const double kPi = 3.14159265358979323846;

class OpenClViscosity : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!test::openClReady()) GTEST_SKIP() << "no OpenCL platform or device on this machine";
        rt = std::make_unique<ClRuntime>(0);
        reducer = std::make_unique<ClReducer>(*rt);
    }
    std::unique_ptr<ClRuntime> rt;
    std::unique_ptr<ClReducer> reducer;
};

// 32^3 over 1 m with every kind of domain face: a no-slip wall sliding tangentially (x-), an open
// face (x+), an inflow (y-), a free-slip wall (y+), a no-slip wall at rest (z-) and a moving
// free-slip wall (z+); a solid sphere inside; seeded random velocities everywhere, the prescribed
// faces included (the solve must hold them as they are).
struct ParityCase {
    GridSpec g{32, 32, 32, 1.f / 32.f, Vec3(-0.5f, 0.f, -0.5f)};
    DomainBoundary b;
    FlagGrid flags;
    MacVelocity vel;

    ParityCase()
    {
        b.faces[kXMinus].noSlip = true;
        b.faces[kXMinus].velocity = Vec3(0.f, 0.4f, -0.2f);
        b.faces[kXPlus].type = BoundaryType::Open;
        b.faces[kYMinus].type = BoundaryType::Inflow;
        b.faces[kYMinus].velocity = Vec3(0.1f, 0.6f, 0.f);
        b.faces[kZMinus].noSlip = true;
        b.faces[kZPlus].velocity = Vec3(0.3f, 0.f, 0.f);
        Scene scene;
        scene.grid = g;
        ColliderSpec sphere;
        sphere.shape.type = ShapeType::Sphere;
        sphere.shape.center = Vec3(0.05f, 0.55f, -0.02f);
        sphere.shape.radius = 0.2f;
        scene.colliders.push_back(sphere);
        MacVelocity solid;
        voxelizeColliders(g, makeColliders(scene), &flags, &solid);
        vel = MacVelocity(g);
        std::mt19937 rng(2024);
        std::uniform_real_distribution<float> uni(-1.f, 1.f);
        for (int a = 0; a < 3; ++a) {
            Array3f& c = vel.component(a);
            for (int k = 0; k < c.nz(); ++k)
                for (int j = 0; j < c.ny(); ++j)
                    for (int i = 0; i < c.nx(); ++i) {
                        // A smooth part (what a step diffuses) plus noise (what CG works hardest on).
                        const Vec3 p = g.faceCentreWorld(a, i, j, k);
                        c(i, j, k) = std::sin(4.f * p.y + float(a)) * std::cos(3.f * p.z) + 0.5f * uni(rng);
                    }
        }
    }
};

TEST_F(OpenClViscosity, OneDiffuseMatchesTheCpu)
{
    ParityCase pc;
    const GridSpec& g = pc.g;
    const float nu = 0.02f, dt = 0.025f;  // nu dt / dx^2 = 0.512
    MacVelocity cpu = pc.vel;
    ViscositySolver cpuSolver(g);
    const SolveStats cs = cpuSolver.diffuse(pc.flags, pc.b, nu, dt, 1e-6, 200, &cpu);

    ClViscosity solver(*rt, *reducer, g, pc.b);
    ClMac dVel(*rt, g);
    dVel.upload(*rt, pc.vel);
    ClBytes dFlags(*rt, g.cellCount());
    dFlags.upload(*rt, pc.flags.data());
    const SolveStats ds = solver.diffuse(dFlags, nu, dt, 1e-6, 200, &dVel);
    MacVelocity got(g);
    dVel.download(*rt, &got);

    std::printf("  CG: cpu %d iterations (residual %.2e), opencl %d iterations (residual %.2e)\n", cs.iterations,
                cs.relativeResidual, ds.iterations, ds.relativeResidual);
    EXPECT_TRUE(cs.converged);
    EXPECT_TRUE(ds.converged);
    // The same operator and loop; only the dot products are summed in another order, so the
    // iteration counts may differ by one where the residual crosses the tolerance near a step.
    EXPECT_LE(std::abs(cs.iterations - ds.iterations), 1);
    float scale = 0.f;
    for (int a = 0; a < 3; ++a) scale = std::max(scale, maxAbs(pc.vel.component(a)));
    for (int a = 0; a < 3; ++a) {
        const float d = maxDiff(cpu.component(a), got.component(a));
        std::printf("  %c: max |cpu - cl| = %.3g (%.3g of max |u0| %.4g)\n", "uvw"[a], double(d), double(d / scale),
                    double(scale));
        // Tolerance 1.2e-6 of the largest speed, 10x the worst measured on PoCL (1.2e-7 of it,
        // u and v 8.0e-8, one or two float ulps; both solves took 17 iterations): the same
        // operator bits, only the dot products' summation order differs.
        EXPECT_LE(d, 1.2e-6f * scale) << "component " << "uvw"[a];
    }
    // Prescribed faces are held bit for bit: the walls and the inflow normal to their axis.
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j) ASSERT_EQ(got.u(0, j, k), pc.vel.u(0, j, k)) << "x- wall";
    for (int k = 0; k < g.nz; ++k)
        for (int i = 0; i < g.nx; ++i) {
            ASSERT_EQ(got.v(i, 0, k), pc.vel.v(i, 0, k)) << "inflow";
            ASSERT_EQ(got.v(i, g.ny, k), pc.vel.v(i, g.ny, k)) << "y+ wall";
        }
    int solidFaces = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 1; i < g.nx; ++i)
                if (isSolid(pc.flags(i - 1, j, k)) || isSolid(pc.flags(i, j, k))) {
                    ASSERT_EQ(got.u(i, j, k), pc.vel.u(i, j, k)) << "solid face " << i << " " << j << " " << k;
                    ++solidFaces;
                }
    EXPECT_GT(solidFaces, 100);  // the sphere is in the grid
}

// Decays the shear mode (tests/shear_mode.h) on the device, as tests/test_viscosity.cpp does on
// the CPU. Returns A(t) / A(0) by projection on the mode.
double deviceDecayRatio(ClRuntime& rt, ClReducer& reducer, bool noSlip, double nu, float dt, int steps,
                        SolveStats* worst)
{
    const test::ShearMode shear(noSlip);
    const GridSpec& g = shear.grid;
    MacVelocity vel = shear.initial();
    const FlagGrid flags(g.nx, g.ny, g.nz, kCellFluid);
    ClBytes dFlags(rt, g.cellCount());
    dFlags.upload(rt, flags.data());
    ClMac dVel(rt, g);
    dVel.upload(rt, vel);
    ClViscosity solver(rt, reducer, g, shear.boundary());
    auto amplitude = [&](const MacVelocity& v) { return shear.amplitude(v); };
    const double a0 = amplitude(vel);
    for (int s = 0; s < steps; ++s) {
        const SolveStats st = solver.diffuse(dFlags, float(nu), dt, 1e-7, 500, &dVel);
        EXPECT_TRUE(st.converged);
        if (s == 0 || st.iterations > worst->iterations) *worst = st;
    }
    dVel.download(rt, &vel);
    return amplitude(vel) / a0;
}

TEST_F(OpenClViscosity, ShearModeDecaysAtTheAnalyticRate)
{
    const double nu = 0.05, k = kPi;
    const float dt = 0.1f;
    const int steps = 10;
    const double exact = std::exp(-nu * k * k * dt * steps);
    for (bool noSlip : {true, false}) {
        SolveStats st;
        const double ratio = deviceDecayRatio(*rt, *reducer, noSlip, nu, dt, steps, &st);
        std::printf("  %s: A/A0 %.5f, exact %.5f (%.2f%%), CG %d iterations, residual %.1e\n",
                    noSlip ? "no-slip sin mode" : "free-slip cos mode", ratio, exact, 100.0 * (ratio / exact - 1.0),
                    st.iterations, st.relativeResidual);
        // Tolerance 3% relative, as on the CPU (backward Euler's own error here is about 1.2%).
        EXPECT_NEAR(ratio, exact, 0.03 * exact) << (noSlip ? "no slip" : "free slip");
    }
}

// The small plume at 32 x 48 x 32 with a viscosity that matters (nu dt / dx^2 about 0.4 per
// substep) and no-slip side walls, so the ghost terms are in play.
Scene viscousPlume()
{
    Scene s = test::smallPlume(32);
    s.name = "viscous_plume";
    s.gas.viscosity = 0.02f;
    for (int f : {kXMinus, kXPlus, kZMinus, kZPlus}) s.boundary.faces[size_t(f)].noSlip = true;
    return s;
}

constexpr int kPlumeSteps = 10;
constexpr float kPlumeDt = 1.f / 48.f;

TEST(OpenClViscousPlume, TenStepsAgreeWithTheCpuAndRepeatTheirBytes)
{
    STOKE_REQUIRE_OPENCL();
    const Scene scene = viscousPlume();
    SmokeSolver cpu(scene);
    ClSmokeSolver cl(scene), again(scene);
    double t = 0.0;
    int cpuIterations = 0, clIterations = 0;
    for (int s = 0; s < kPlumeSteps; ++s) {
        t += kPlumeDt;
        const int frame = 1 + s / 2;
        const SubstepReport rc = cpu.step(kPlumeDt, t, frame);
        const SubstepReport rg = cl.step(kPlumeDt, t, frame);
        again.step(kPlumeDt, t, frame);
        ASSERT_TRUE(rc.viscosity.converged) << "cpu step " << s;
        ASSERT_TRUE(rg.viscosity.converged) << "opencl step " << s;
        cpuIterations += rc.viscosity.iterations;
        clIterations += rg.viscosity.iterations;
    }
    std::printf("  viscosity CG iterations over %d steps: cpu %d, opencl %d\n", kPlumeSteps, cpuIterations,
                clIterations);
    EXPECT_GT(clIterations, kPlumeSteps);  // the solve did run
    EXPECT_LE(std::abs(clIterations - cpuIterations), kPlumeSteps);  // within one a step

    // Tolerances: advection, sources and forces repeat the CPU's bits; the viscosity and pressure
    // solves stop at the same relative residuals by different summation orders, and MacCormack
    // carries the differences along. Measured on PoCL, relative to each field's largest value:
    // temperature 1.05e-6, density 5.1e-7, velocity 1.1e-7 to 2.4e-7 (of the largest speed),
    // 151 CG iterations on both; the bound 1e-5 is 10x the worst of them.
    Array3f tc = cpu.temperature(), tg = cl.temperature();
    for (size_t n = 0; n < tc.size(); ++n) {
        tc[n] -= scene.gas.ambientTemperature;
        tg[n] -= scene.gas.ambientTemperature;
    }
    const MacVelocity vc = cpu.velocity(), vg = cl.velocity();
    float speed = 0.f;
    for (int a = 0; a < 3; ++a) speed = std::max(speed, maxAbs(vc.component(a)));
    const struct {
        const char* name;
        const Array3f *a, *b;
        float scale;
        double tol;
    } fields[] = {{"density", &cpu.density(), &cl.density(), maxAbs(cpu.density()), 1e-5},
                  {"temperature (minus ambient)", &tc, &tg, maxAbs(tc), 1e-5},
                  {"vel.x", &vc.u, &vg.u, speed, 1e-5},
                  {"vel.y", &vc.v, &vg.v, speed, 1e-5},
                  {"vel.z", &vc.w, &vg.w, speed, 1e-5}};
    for (const auto& f : fields) {
        const float d = maxDiff(*f.a, *f.b);
        std::printf("  %s: max |cpu - cl| = %.3g, %.3g of %.4g\n", f.name, double(d), double(d / f.scale),
                    double(f.scale));
        EXPECT_LE(d, f.tol * f.scale) << f.name;
    }

    // Two device runs of the same scene: the same bytes.
    const MacVelocity va = again.velocity();
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(sameBytes(vg.component(a), va.component(a))) << "vel " << "uvw"[a];
    EXPECT_TRUE(sameBytes(cl.density(), again.density()));
    EXPECT_TRUE(sameBytes(cl.temperature(), again.temperature()));
    EXPECT_TRUE(sameBytes(cl.pressure(), again.pressure()));
    EXPECT_GT(maxAbs(cl.density()), 0.f);  // the source did inject something
}

}  // namespace
}  // namespace stoke
