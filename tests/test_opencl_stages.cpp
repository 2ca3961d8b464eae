// Per-stage parity of the OpenCL kernels with the CPU backend (issue 5): advection, forces and
// sources to 1e-5 of the field's largest magnitude (they repeat the CPU's arithmetic, so they are
// in fact expected to match bit for bit), the pressure projection to the same relative residual
// with velocities within 1e-4 of the largest speed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/cl/cl_advection.h"
#include "solver/cl/cl_forces.h"
#include "solver/cl/cl_pressure.h"
#include "solver/cl/cl_sources.h"
#include "solver/sim/collider.h"
#include "solver/sim/emitter.h"
#include "solver/step/advection.h"
#include "solver/step/forces.h"
#include "solver/step/pressure.h"
#include "tests/sim_test_scenes.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

using test::maxAbs;
using test::maxDiff;
using test::sameBytes;

// An odd-sized grid (every axis different, one odd) so that index mistakes show.
GridSpec testGrid() { return {20, 17, 12, 0.05f, Vec3(-0.5f, 0.f, -0.3f)}; }

// A smooth swirling velocity of a few cells per step, and smooth scalars with sharp features.
MacVelocity swirl(const GridSpec& g, float speed)
{
    MacVelocity v(g);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = v.component(axis);
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i) {
                    const Vec3 p = g.faceCentreWorld(axis, i, j, k);
                    const float s = axis == 0 ? std::sin(3.f * p.y + 1.f) * std::cos(2.f * p.z)
                                              : axis == 1 ? std::cos(4.f * p.x) + 0.3f * std::sin(5.f * p.z)
                                                          : std::sin(2.f * p.x + 3.f * p.y);
                    c(i, j, k) = speed * s;
                }
    }
    return v;
}

// The swirl plus a compressive part, so that the projection has divergence to remove.
MacVelocity divergent(const GridSpec& g)
{
    MacVelocity v = swirl(g, 1.f);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = v.component(axis);
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i) {
                    const Vec3 p = g.faceCentreWorld(axis, i, j, k);
                    c(i, j, k) += 0.5f * std::sin(4.f * p[axis] + float(axis));
                }
    }
    return v;
}

Array3f blob(const GridSpec& g, float base, float amplitude)
{
    Array3f a(g.nx, g.ny, g.nz);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                const float r = length(p - Vec3(0.f, 0.4f, 0.f));
                a(i, j, k) = base + amplitude * (r < 0.25f ? 1.f : 0.f) + 0.1f * amplitude * std::sin(7.f * p.x);
            }
    return a;
}

void expectClose(const Array3f& cpu, const Array3f& cl, double relTol, const char* what)
{
    const float scale = std::max(maxAbs(cpu), 1e-30f);
    const float diff = maxDiff(cpu, cl);
    std::printf("  %s: max |cpu - cl| = %.3g (%.3g of max %.4g)\n", what, double(diff), double(diff / scale),
                double(scale));
    EXPECT_LE(diff, relTol * scale) << what;
}

class OpenClStages : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!test::openClReady()) GTEST_SKIP() << "no OpenCL platform or device on this machine";
        rt = std::make_unique<ClRuntime>(0);
    }
    std::unique_ptr<ClRuntime> rt;
};

TEST_F(OpenClStages, AdvectionMatchesTheCpu)
{
    const GridSpec g = testGrid();
    const MacVelocity vel = swirl(g, 2.f);
    const Array3f src = blob(g, 293.f, 400.f);
    const float dt = 0.04f;  // up to ~2 cells
    ClAdvection adv(*rt, g);
    ClMac dVel(*rt, g), dOut(*rt, g);
    dVel.upload(*rt, vel);
    ClFloats dSrc(*rt, g.cellCount()), dDst(*rt, g.cellCount());
    dSrc.upload(*rt, src.data());
    for (AdvectionScheme scheme : {AdvectionScheme::SemiLagrangian, AdvectionScheme::MacCormack}) {
        const char* name = scheme == AdvectionScheme::MacCormack ? "maccormack" : "semi-lagrangian";
        Advector cpu(g);
        Array3f expect;
        cpu.advectScalar(scheme, vel, dt, src, &expect);
        adv.advectScalar(scheme, dVel, dt, dSrc, &dDst);
        Array3f got(g.nx, g.ny, g.nz);
        dDst.download(*rt, got.data());
        expectClose(expect, got, 1e-5, (std::string(name) + " scalar").c_str());

        MacVelocity expectVel(g), gotVel(g);
        cpu.advectVelocity(scheme, vel, dt, &expectVel);
        adv.advectVelocity(scheme, dVel, dt, &dOut);
        dOut.download(*rt, &gotVel);
        for (int a = 0; a < 3; ++a)
            expectClose(expectVel.component(a), gotVel.component(a), 1e-5,
                        (std::string(name) + " velocity " + "uvw"[a]).c_str());
    }
}

TEST_F(OpenClStages, BuoyancyAndConfinementMatchTheCpu)
{
    const GridSpec g = testGrid();
    Scene scene;
    scene.grid = g;
    ColliderSpec c;
    c.shape.type = ShapeType::Sphere;
    c.shape.center = Vec3(0.1f, 0.3f, 0.f);
    c.shape.radius = 0.12f;
    scene.colliders.push_back(c);
    FlagGrid flags;
    MacVelocity solid;
    voxelizeColliders(g, makeColliders(scene), &flags, &solid);
    const MacVelocity vel = swirl(g, 1.5f);
    const Array3f density = blob(g, 0.f, 2.f), temp = blob(g, 293.15f, 300.f);
    const float dt = 0.03f, ambient = 293.15f;
    const Vec3 up = normalize(Vec3(0.2f, 1.f, 0.1f));  // every component non-zero

    MacVelocity expect = vel;
    addBuoyancy(g, flags, density, temp, ambient, 0.08f, 0.12f, up, dt, &expect);
    VorticityConfinement conf(g);
    conf.apply(flags, 0.3f, dt, &expect);

    ClForces forces(*rt, g);
    ClMac dVel(*rt, g);
    dVel.upload(*rt, vel);
    ClBytes dFlags(*rt, g.cellCount());
    dFlags.upload(*rt, flags.data());
    ClFloats dRho(*rt, g.cellCount()), dT(*rt, g.cellCount());
    dRho.upload(*rt, density.data());
    dT.upload(*rt, temp.data());
    forces.addBuoyancy(dFlags, dRho, dT, ambient, 0.08f, 0.12f, up, dt, &dVel);
    forces.confineVorticity(dFlags, 0.3f, dt, &dVel);
    MacVelocity got(g);
    dVel.download(*rt, &got);
    for (int a = 0; a < 3; ++a)
        expectClose(expect.component(a), got.component(a), 1e-5, (std::string("forces ") + "uvw"[a]).c_str());
}

TEST_F(OpenClStages, SourcesMatchTheCpu)
{
    Scene scene = test::smallPlume(20);
    Source box;
    box.name = "box";
    box.shape.type = ShapeType::Box;
    box.shape.min = Vec3(0.2f, 0.5f, 0.3f);
    box.shape.max = Vec3(0.55f, 0.8f, 0.6f);
    box.emit = EmitRegion::Surface;
    box.density = 1.5f;
    box.temperature = 500.f;
    box.velocity = Vec3(0.3f, -0.2f, 0.1f);
    scene.sources.push_back(box);
    const GridSpec& g = scene.grid;
    Array3f density(g.nx, g.ny, g.nz, 0.1f), temp(g.nx, g.ny, g.nz, scene.gas.ambientTemperature);
    MacVelocity vel = swirl(g, 0.5f);
    ClSources sources(*rt, g);
    ClFloats dRho(*rt, g.cellCount()), dT(*rt, g.cellCount());
    dRho.upload(*rt, density.data());
    dT.upload(*rt, temp.data());
    ClMac dVel(*rt, g);
    dVel.upload(*rt, vel);
    for (int frame = 1; frame <= 3; ++frame) {
        const double t = frame / 24.0;
        applySources(scene, g, frame, t, 1.f / 48.f, &density, &temp, nullptr, &vel);
        sources.apply(scene, frame, t, 1.f / 48.f, &dRho, &dT, nullptr, &dVel);
    }
    Array3f gotRho(g.nx, g.ny, g.nz), gotT(g.nx, g.ny, g.nz);
    MacVelocity gotVel(g);
    dRho.download(*rt, gotRho.data());
    dT.download(*rt, gotT.data());
    dVel.download(*rt, &gotVel);
    expectClose(density, gotRho, 1e-5, "sources density");
    expectClose(temp, gotT, 1e-5, "sources temperature");
    for (int a = 0; a < 3; ++a)
        expectClose(vel.component(a), gotVel.component(a), 1e-5, (std::string("sources vel ") + "uvw"[a]).c_str());
}

// One projection on the CPU and on the device from the same state.
void compareProjection(ClRuntime& rt, const Scene& scene, const MacVelocity& start)
{
    const GridSpec& g = scene.grid;
    FlagGrid flags;
    MacVelocity solid;
    voxelizeColliders(g, makeColliders(scene), &flags, &solid);
    const float dt = 0.02f;
    MacVelocity cpuVel = start;
    Array3f cpuP(g.nx, g.ny, g.nz, 0.f);
    PressureSolver cpu(g);
    const SolveStats cs = cpu.project(scene.pressure, flags, scene.boundary, solid, dt, &cpuVel, &cpuP);

    ClReducer red(rt);
    ClPressure dev(rt, red, g, flags, scene.boundary);
    MacVelocity clVel = start;
    Array3f clP;
    const SolveStats ds = test::projectOnDevice(rt, dev, g, scene.pressure, flags, solid, dt, &clVel, &clP);
    std::printf("  cpu: %d iterations, residual %.3g; opencl: %d iterations (%d levels), residual %.3g\n",
                cs.iterations, cs.relativeResidual, ds.iterations, dev.levelCount(), ds.relativeResidual);
    EXPECT_TRUE(cs.converged);
    EXPECT_TRUE(ds.converged);
    EXPECT_LE(ds.relativeResidual, scene.pressure.tolerance);
    float speed = 0.f;
    for (int a = 0; a < 3; ++a) speed = std::max(speed, maxAbs(cpuVel.component(a)));
    for (int a = 0; a < 3; ++a) {
        const float diff = maxDiff(cpuVel.component(a), clVel.component(a));
        std::printf("  projected %c: max |cpu - cl| = %.3g (%.3g of max speed %.4g)\n", "uvw"[a], double(diff),
                    double(diff / speed), double(speed));
        EXPECT_LE(diff, 1e-4f * speed) << "component " << a;
    }
    MacVelocity enforced = start;
    enforceBoundaryVelocity(flags, scene.boundary, solid, &enforced);
    const double divCl = maxDivergence(g, flags, clVel), divIn = maxDivergence(g, flags, enforced);
    std::printf("  max |div u|: before %.3g, cpu after %.3g, opencl after %.3g (1/s)\n", divIn,
                maxDivergence(g, flags, cpuVel), divCl);
    EXPECT_LT(divCl, 1e-3 * divIn);
}

TEST_F(OpenClStages, ProjectionWithOpenTopAndColliderMatchesTheCpu)
{
    Scene scene = test::smallPlume(24);  // 24 x 36 x 24, open y+
    ColliderSpec c;
    c.shape.type = ShapeType::Box;
    c.shape.min = Vec3(0.3f, 0.6f, 0.3f);
    c.shape.max = Vec3(0.7f, 0.7f, 0.6f);
    scene.colliders.push_back(c);
    scene.boundary.faces[kXMinus].type = BoundaryType::Inflow;
    scene.boundary.faces[kXMinus].velocity = Vec3(0.4f, 0.f, 0.f);
    compareProjection(*rt, scene, divergent(scene.grid));
}

TEST_F(OpenClStages, ProjectionInAClosedBoxMatchesTheCpu)
{
    // Every face a wall: the system is singular, with one sealed region.
    Scene scene = test::closedBox(19, 16, 13, 1e-5);
    compareProjection(*rt, scene, divergent(scene.grid));
}

}  // namespace
}  // namespace stoke
