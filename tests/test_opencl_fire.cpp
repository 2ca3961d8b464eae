// Fire on the OpenCL backend (issue 5): the combustion stage and the flame-boosted confinement
// against their CPU twins (solver/step/combustion.h, forces.h) to 1e-5 of each field's largest
// magnitude; 20 steps of the campfire coarsened to 20 x 30 x 20 cells against the CPU backend on
// every cached field and the embers; two device runs give the same bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

#include "solver/cl/cl_combustion.h"
#include "solver/cl/cl_forces.h"
#include "solver/cl/cl_smoke_solver.h"
#include "solver/sim/collider.h"
#include "solver/sim/scene_loader.h"
#include "solver/step/combustion.h"
#include "solver/step/forces.h"
#include "tests/sim_test_scenes.h"
#include "tests/test_opencl_common.h"

namespace stoke {
namespace {

using test::maxAbs;
using test::maxDiff;
using test::sameBytes;

void expectClose(const Array3f& cpu, const Array3f& cl, double relTol, const char* what)
{
    const float scale = std::max(maxAbs(cpu), 1e-30f);
    const float diff = maxDiff(cpu, cl);
    std::printf("  %s: max |cpu - cl| = %.3g (%.3g of max %.4g)\n", what, double(diff), double(diff / scale),
                double(scale));
    EXPECT_LE(diff, relTol * scale) << what;
}

Array3f field(const GridSpec& g, float base, float amplitude, float freq)
{
    Array3f a(g.nx, g.ny, g.nz);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                a(i, j, k) = base + amplitude * std::max(0.f, std::sin(freq * p.x + 2.f * p.y) * std::cos(3.f * p.z));
            }
    return a;
}

using test::coarseCampfire;

class OpenClFire : public ::testing::Test {
protected:
    void SetUp() override
    {
        if (!test::openClReady()) GTEST_SKIP() << "no OpenCL platform or device on this machine";
    }
};

TEST_F(OpenClFire, CombustionStageMatchesTheCpu)
{
    const GridSpec g{20, 17, 12, 0.05f, Vec3(-0.5f, 0.f, -0.3f)};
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
    FireSettings fire;
    fire.enabled = true;
    fire.ignitionTemperatureK = 550.f;
    fire.maxTemperatureK = 1600.f;
    fire.burnRate = 20.f;
    fire.heatRelease = 1400.f;
    fire.smokeYield = 0.35f;
    fire.flameLifetime = 0.1f;
    fire.expansion = 0.25f;
    const float dt = 0.02f, ambient = 293.15f;
    const Array3f fuel0 = field(g, 0.f, 2.f, 5.f), flame0 = field(g, 0.f, 0.8f, 3.f);
    const Array3f rho0 = field(g, 0.f, 1.f, 4.f), temp0 = field(g, ambient, 1000.f, 6.f);

    ClRuntime rt(0);
    ClReducer reducer(rt);
    ClCombustion comb(rt, reducer, g);
    ClBytes dFlags(rt, g.cellCount());
    dFlags.upload(rt, flags.data());
    for (CoolingModel model : {CoolingModel::Radiative, CoolingModel::Newtonian}) {
        fire.cooling = model;
        fire.coolingRate = model == CoolingModel::Radiative ? 8.f : 3.f;
        const char* name = model == CoolingModel::Radiative ? "radiative" : "newtonian";
        Array3f fuel = fuel0, flame = flame0, rho = rho0, temp = temp0, burned(g.nx, g.ny, g.nz);
        const CombustionReport cpu = burnFuel(g, flags, fire, dt, &fuel, &flame, &rho, &temp, &burned);
        coolGas(g, fire, ambient, dt, &temp);
        expansionDivergence(g, fire, dt, &burned);

        ClFloats dFuel(rt, g.cellCount()), dFlame(rt, g.cellCount()), dRho(rt, g.cellCount()),
            dTemp(rt, g.cellCount()), dBurned(rt, g.cellCount());
        dFuel.upload(rt, fuel0.data());
        dFlame.upload(rt, flame0.data());
        dRho.upload(rt, rho0.data());
        dTemp.upload(rt, temp0.data());
        const CombustionReport got = comb.burn(fire, dFlags, dt, &dFuel, &dFlame, &dRho, &dTemp, &dBurned);
        comb.cool(fire, ambient, dt, &dTemp);
        comb.expansionDivergence(fire, dt, &dBurned);
        Array3f f(g.nx, g.ny, g.nz), fl(g.nx, g.ny, g.nz), r(g.nx, g.ny, g.nz), t(g.nx, g.ny, g.nz),
            b(g.nx, g.ny, g.nz);
        dFuel.download(rt, f.data());
        dFlame.download(rt, fl.data());
        dRho.download(rt, r.data());
        dTemp.download(rt, t.data());
        dBurned.download(rt, b.data());
        std::printf(" %s cooling:\n", name);
        expectClose(fuel, f, 1e-5, "fuel");
        expectClose(flame, fl, 1e-5, "flame");
        expectClose(rho, r, 1e-5, "density");
        expectClose(temp, t, 1e-5, "temperature");
        expectClose(burned, b, 1e-5, "expansion divergence");
        EXPECT_GT(cpu.burningCells, 100u) << "the test fields must burn somewhere";
        EXPECT_EQ(cpu.burningCells, got.burningCells);
        EXPECT_NEAR(got.fuelBurned, cpu.fuelBurned, 1e-5 * cpu.fuelBurned);
    }
}

TEST_F(OpenClFire, FlameBoostedConfinementMatchesTheCpu)
{
    const GridSpec g{20, 17, 12, 0.05f, Vec3(-0.5f, 0.f, -0.3f)};
    FlagGrid flags;
    flags.resize(g.nx, g.ny, g.nz, uint8_t(kCellFluid));
    MacVelocity vel(g);
    for (int a = 0; a < 3; ++a) {
        Array3f& c = vel.component(a);
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i)
                    c(i, j, k) = std::sin(0.7f * float(i + 2 * a) + 0.3f * float(j)) * std::cos(0.5f * float(k));
    }
    const Array3f flame = field(g, 0.f, 1.f, 4.f);
    const float dt = 0.03f;
    MacVelocity expect = vel;
    VorticityConfinement conf(g);
    conf.apply(flags, 0.2f, dt, &expect, &flame, 1.5f);

    ClRuntime rt(0);
    ClForces forces(rt, g);
    ClMac dVel(rt, g);
    dVel.upload(rt, vel);
    ClBytes dFlags(rt, g.cellCount());
    dFlags.upload(rt, flags.data());
    ClFloats dFlame(rt, g.cellCount());
    dFlame.upload(rt, flame.data());
    forces.confineVorticity(dFlags, 0.2f, dt, &dVel, &dFlame, 1.5f);
    MacVelocity got(g);
    dVel.download(rt, &got);
    for (int a = 0; a < 3; ++a)
        expectClose(expect.component(a), got.component(a), 1e-5,
                    (std::string("boosted confinement ") + "uvw"[a]).c_str());
}

// Steps both backends 20 substeps of dt = half a frame.
template <typename Solver>
void run(Solver* s, const Scene& sc, int steps)
{
    const float dt = float(sc.frameSeconds() / 2.0);
    double t = 0.0;
    for (int n = 0; n < steps; ++n) {
        t += dt;
        s->step(dt, t, sc.time.startFrame + n / 2);
    }
}

TEST_F(OpenClFire, CampfireTwentyStepsAgreeWithTheCpu)
{
    const Scene sc = coarseCampfire();
    SmokeSolver cpu(sc);
    ClSmokeSolver cl(sc);
    run(&cpu, sc, 20);
    run(&cl, sc, 20);
    // Tolerances: every stage but the pressure solve repeats the CPU's arithmetic (cbrt to the
    // device's last bit); the two MGPCG solves stop at the same relative residual by different
    // paths, and 20 steps carry that along. Measured on PoCL: about 1e-6 of each field's largest
    // value and 5e-6 cells for the embers; the bounds (1e-3, 1e-2 cells) leave room for a GPU's
    // own rounding of cbrt and the solve.
    float speed = 0.f;
    for (const Array3f* a : {&cpu.velocity().u, &cpu.velocity().v, &cpu.velocity().w})
        speed = std::max(speed, maxAbs(*a));
    Array3f tc = cpu.temperature(), tg = cl.temperature();
    for (size_t n = 0; n < tc.size(); ++n) {
        tc[n] -= sc.gas.ambientTemperature;
        tg[n] -= sc.gas.ambientTemperature;
    }
    const struct {
        const char* name;
        Array3f a, b;
        float scale;
    } fields[] = {{"density", cpu.density(), cl.density(), 0.f},
                  {"temperature (minus ambient)", tc, tg, 0.f},
                  {"fuel", cpu.fuel(), cl.fuel(), 0.f},
                  {"flame", cpu.flame(), cl.flame(), 0.f},
                  {"vel.x", cpu.velocity().u, cl.velocity().u, speed},
                  {"vel.y", cpu.velocity().v, cl.velocity().v, speed},
                  {"vel.z", cpu.velocity().w, cl.velocity().w, speed}};
    for (const auto& f : fields) {
        const float scale = f.scale > 0.f ? f.scale : maxAbs(f.a);
        ASSERT_GT(scale, 0.f) << f.name << " is empty: the campfire must burn";
        const float d = maxDiff(f.a, f.b);
        std::printf("  %s: max |cpu - cl| = %.3g, %.3g of %.4g\n", f.name, double(d), double(d / scale), double(scale));
        EXPECT_LE(d, 1e-3 * scale) << f.name;
    }
    const ParticleSoA& pc = cpu.embers()->particles();
    const ParticleSoA& pg = cl.embers()->particles();
    std::printf("  embers: cpu %zu, opencl %zu\n", pc.size(), pg.size());
    ASSERT_GT(pc.size(), 10u);
    ASSERT_EQ(pc.size(), pg.size());
    float worst = 0.f;
    for (size_t n = 0; n < pc.size(); ++n) {
        ASSERT_EQ(pc.id[n], pg.id[n]) << "particle " << n;
        worst = std::max({worst, std::fabs(pc.px[n] - pg.px[n]), std::fabs(pc.py[n] - pg.py[n]),
                          std::fabs(pc.pz[n] - pg.pz[n])});
    }
    std::printf("  ember positions: max |cpu - cl| = %.3g m (%.3g cells)\n", double(worst), double(worst / sc.grid.dx));
    EXPECT_LE(worst, 0.01f * sc.grid.dx) << "ember positions, within 1% of a cell";
    // The device embers (kernels/embers.cl) cool and age as the host's: temperatures within 1e-3
    // of the largest excess over ambient, ages equal (a sum of the same dt), velocities within
    // 1e-3 of the fluid's largest speed, and the same next id.
    float worstT = 0.f, worstV = 0.f, maxExcess = 0.f;
    for (size_t n = 0; n < pc.size(); ++n) {
        maxExcess = std::max(maxExcess, pc.temperatureK[n] - sc.gas.ambientTemperature);
        worstT = std::max(worstT, std::fabs(pc.temperatureK[n] - pg.temperatureK[n]));
        worstV = std::max({worstV, std::fabs(pc.vx[n] - pg.vx[n]), std::fabs(pc.vy[n] - pg.vy[n]),
                           std::fabs(pc.vz[n] - pg.vz[n])});
        ASSERT_EQ(pc.age[n], pg.age[n]) << "particle " << n;
    }
    std::printf("  ember temperature: max |cpu - cl| = %.3g K of %.4g; velocity %.3g m/s of %.4g\n", double(worstT),
                double(maxExcess), double(worstV), double(speed));
    EXPECT_LE(worstT, 1e-3f * maxExcess);
    EXPECT_LE(worstV, 1e-3f * speed);
    EXPECT_EQ(cpu.embers()->nextId(), cl.embers()->nextId());
    EXPECT_NEAR(cl.totalFuel(), cpu.totalFuel(), 1e-2 * cpu.totalFuel());
}

// restore() uploads the embers to the device and embers() reads back exactly those particles.
TEST_F(OpenClFire, RestoredEmbersComeBackUnchanged)
{
    const Scene sc = coarseCampfire();
    SmokeSolver cpu(sc);
    run(&cpu, sc, 6);
    const ParticleSoA& pc = cpu.embers()->particles();
    ASSERT_GT(pc.size(), 0u);
    ClSmokeSolver cl(sc);
    SolverState st;
    st.velocity = cpu.velocity();
    st.density = cpu.density();
    st.temperature = cpu.temperature();
    st.pressure = cpu.pressure();
    st.fuel = cpu.fuel();
    st.flame = cpu.flame();
    st.stepIndex = cpu.stepIndex();
    cl.restore(st, cpu.embers());
    const ParticleSoA& pg = cl.embers()->particles();
    ASSERT_EQ(pc.size(), pg.size());
    EXPECT_EQ(0, std::memcmp(pc.px.data(), pg.px.data(), pc.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(pc.vz.data(), pg.vz.data(), pc.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(pc.lifetime.data(), pg.lifetime.data(), pc.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(pc.id.data(), pg.id.data(), pc.size() * sizeof(uint32_t)));
    EXPECT_EQ(cpu.embers()->nextId(), cl.embers()->nextId());
}

TEST_F(OpenClFire, TwoCampfireRunsGiveTheSameBytes)
{
    const Scene sc = coarseCampfire();
    ClSmokeSolver a(sc), b(sc);
    run(&a, sc, 10);
    run(&b, sc, 10);
    auto same = [](const Array3f& x, const Array3f& y) {
        return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
    };
    EXPECT_TRUE(same(a.density(), b.density()));
    EXPECT_TRUE(same(a.temperature(), b.temperature()));
    EXPECT_TRUE(same(a.fuel(), b.fuel()));
    EXPECT_TRUE(same(a.flame(), b.flame()));
    EXPECT_TRUE(same(a.pressure(), b.pressure()));
    EXPECT_TRUE(same(a.velocity().u, b.velocity().u));
    EXPECT_TRUE(same(a.velocity().v, b.velocity().v));
    EXPECT_TRUE(same(a.velocity().w, b.velocity().w));
    const ParticleSoA &pa = a.embers()->particles(), &pb = b.embers()->particles();
    ASSERT_EQ(pa.size(), pb.size());
    ASSERT_GT(pa.size(), 0u);
    EXPECT_EQ(0, std::memcmp(pa.px.data(), pb.px.data(), pa.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(pa.vy.data(), pb.vy.data(), pa.size() * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(pa.id.data(), pb.id.data(), pa.size() * sizeof(uint32_t)));
}

}  // namespace
}  // namespace stoke
