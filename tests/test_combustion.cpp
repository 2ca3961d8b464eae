// Combustion bookkeeping, ignition, cooling laws, and fire scenes through the whole solver.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/core/errors.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/smoke_solver.h"
#include "solver/step/combustion.h"
#include "solver/step/pressure.h"
#include "tests/sim_test_scenes.h"

namespace stoke {
namespace {

struct Cells {
    GridSpec g{8, 8, 8, 0.1f, Vec3()};
    FlagGrid flags{8, 8, 8, kCellFluid};
    Array3f fuel{8, 8, 8, 0.f}, flame{8, 8, 8, 0.f}, density{8, 8, 8, 0.f}, temperature{8, 8, 8, 300.f},
        burned{8, 8, 8, 0.f};
};

double sum(const Array3f& a)
{
    double s = 0.0;
    for (size_t n = 0; n < a.size(); ++n) s += a[n];
    return s;
}

TEST(Combustion, BurnedFuelMatchesTheIntegratedBurnRate)
{
    Cells c;
    FireSettings fire;
    fire.enabled = true;
    for (int k = 2; k < 6; ++k)
        for (int j = 2; j < 6; ++j)
            for (int i = 2; i < 6; ++i) {
                c.fuel(i, j, k) = 0.5f + 0.1f * float(i + j - k);
                c.temperature(i, j, k) = 900.f;
            }
    const double before = sum(c.fuel);
    const float dt = 0.02f;
    const CombustionReport r =
        burnFuel(c.g, c.flags, fire, dt, &c.fuel, &c.flame, &c.density, &c.temperature, &c.burned);
    const double after = sum(c.fuel);
    const double volume = 1e-3;  // dx^3
    // dF/dt = -k F integrated over dt: F0 (1 - exp(-k dt)); the forward-Euler estimate k F0 dt is
    // within 1% of it for k dt = 0.08.
    const double exact = before * (1.0 - std::exp(-double(fire.burnRate) * dt));
    EXPECT_NEAR(r.fuelBurned / volume, exact, 1e-5 * exact);
    EXPECT_NEAR(before - after, exact, 1e-5 * exact) << "fuel lost equals fuel burned";
    EXPECT_NEAR(fire.burnRate * dt * before, exact, 0.05 * exact);
    EXPECT_NEAR(sum(c.density), fire.smokeYield * exact, 1e-5 * exact) << "smoke in proportion to fuel burned";
    EXPECT_EQ(64u, r.burningCells);
}

TEST(Combustion, FuelBelowIgnitionDoesNotBurnAboveItDoes)
{
    Cells c;
    FireSettings fire;
    c.fuel.fill(1.f);
    c.temperature(1, 1, 1) = fire.ignitionTemperatureK - 1.f;
    c.temperature(5, 5, 5) = fire.ignitionTemperatureK + 1.f;
    burnFuel(c.g, c.flags, fire, 0.01f, &c.fuel, &c.flame, &c.density, &c.temperature, &c.burned);
    EXPECT_EQ(1.f, c.fuel(1, 1, 1));
    EXPECT_EQ(0.f, c.flame(1, 1, 1));
    EXPECT_LT(c.fuel(5, 5, 5), 1.f);
    EXPECT_GT(c.flame(5, 5, 5), 0.f);
    EXPECT_GT(c.temperature(5, 5, 5), fire.ignitionTemperatureK + 1.f) << "burning releases heat";
    EXPECT_LE(c.temperature(5, 5, 5), fire.maxTemperatureK);
}

TEST(Combustion, FlameFadesWithItsLifetime)
{
    Cells c;
    FireSettings fire;
    c.flame.fill(1.f);
    const float dt = 0.01f;
    for (int n = 0; n < 10; ++n)
        burnFuel(c.g, c.flags, fire, dt, &c.fuel, &c.flame, &c.density, &c.temperature, &c.burned);
    EXPECT_NEAR(std::exp(-0.1 / fire.flameLifetime), c.flame(3, 3, 3), 1e-5);
}

TEST(Combustion, CoolingFollowsTheRadiativeAndNewtonianLaws)
{
    FireSettings fire;
    fire.coolingRate = 3.f;
    const float ambient = 300.f, t0 = 1500.f;
    for (CoolingModel model : {CoolingModel::Radiative, CoolingModel::Newtonian}) {
        fire.cooling = model;
        Cells c;
        c.temperature.fill(t0);
        // 20 steps of 0.05 s must equal the analytic solution at t = 1 s (the update is exact, so
        // the step size does not matter beyond float rounding).
        for (int n = 0; n < 20; ++n) coolGas(c.g, fire, ambient, 0.05f, &c.temperature);
        const double span = fire.maxTemperatureK - ambient, th0 = (t0 - ambient) / span;
        const double th = model == CoolingModel::Radiative
                              ? th0 / std::cbrt(1.0 + 3.0 * fire.coolingRate * th0 * th0 * th0)
                              : th0 * std::exp(-double(fire.coolingRate));
        EXPECT_NEAR(ambient + span * th, c.temperature(4, 4, 4), 1e-4 * t0);
        // Gas at ambient, or colder, does not cool further.
        Cells cold;
        cold.temperature.fill(ambient - 10.f);
        coolGas(cold.g, fire, ambient, 0.05f, &cold.temperature);
        EXPECT_EQ(ambient - 10.f, cold.temperature(0, 0, 0));
    }
}

Scene smallFire()
{
    Scene sc = test::smallPlume(16);
    sc.fire.enabled = true;
    sc.sources[0].fuel = 3.f;
    sc.sources[0].density = 0.f;
    sc.sources[0].temperature = 1000.f;
    return sc;
}

TEST(Combustion, WithoutSourcesTotalFuelNeverIncreases)
{
    Scene sc = smallFire();
    sc.sources.clear();  // a blob of hot fuel left to burn out
    SmokeSolver s(sc);
    const GridSpec& g = s.grid();
    for (int k = 4; k < 12; ++k)
        for (int j = 4; j < 12; ++j)
            for (int i = 4; i < 12; ++i) {
                s.fuel()(i, j, k) = 1.f;
                s.temperature()(i, j, k) = 1000.f;
            }
    double previous = s.totalFuel();
    const double initial = previous;
    for (int step = 0; step < 12; ++step) {
        s.step(0.01f, 0.01 * (step + 1), 1);
        const double now = s.totalFuel();
        EXPECT_LE(now, previous) << "step " << step;
        previous = now;
    }
    EXPECT_LT(previous, 0.8 * initial) << "the fuel burns";
    EXPECT_GT(s.flame()(g.nx / 2, 8, g.nz / 2) + s.flame()(g.nx / 2, 10, g.nz / 2), 0.f);
}

TEST(Combustion, TemperatureBelowAbsoluteZeroStopsTheRunNamingFrameAndStage)
{
    SmokeSolver s(smallFire());
    s.temperature()(2, 3, 4) = -5.f;
    try {
        s.step(0.01f, 0.01, 3);
        FAIL() << "expected a SimulationError";
    } catch (const SimulationError& e) {
        EXPECT_STREQ("frame 3, stage sources: field \"temperature\" holds -5 K, below 0 K, at sample (2, 3, 4)",
                     e.what());
    }
}

TEST(Combustion, ExpansionGivesThePrescribedDivergenceInBurningCellsOnly)
{
    // A burning blob in a box open at the top: after the projection the divergence equals
    // expansion * burned / dt in burning cells and vanishes elsewhere, to within the solver's
    // tolerance (relative residual 1e-8: a few 1e-5 1/s against a target of order 1/s).
    Scene sc = smallFire();
    sc.sources.clear();
    sc.fire.expansion = 0.8f;
    sc.pressure.tolerance = 1e-8;
    SmokeSolver s(sc);
    for (int k = 5; k < 11; ++k)
        for (int j = 5; j < 11; ++j)
            for (int i = 5; i < 11; ++i) {
                s.fuel()(i, j, k) = 1.f;
                s.temperature()(i, j, k) = 1000.f;
            }
    const float dt = 0.01f;
    const SubstepReport r = s.step(dt, dt, 1);
    ASSERT_GT(r.combustion.burningCells, 100u);
    Array3f div;
    computeDivergence(s.grid(), s.flags(), s.velocity(), &div);
    // Expected: burned = fuel (1 - exp(-k dt)) of the post-advection fuel, i.e. the burn of the
    // step; reconstruct it from the fuel left: burned = left * (exp(k dt) - 1).
    const float grow = std::expm1(sc.fire.burnRate * dt);
    double worstBurning = 0.0, worstElsewhere = 0.0, peak = 0.0;
    const GridSpec& g = s.grid();
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const bool burning = s.temperature()(i, j, k) > sc.fire.ignitionTemperatureK && s.fuel()(i, j, k) > 0.f;
                const double target = burning ? sc.fire.expansion * s.fuel()(i, j, k) * grow / dt : 0.0;
                peak = std::max(peak, target);
                const double err = std::fabs(div(i, j, k) - target);
                (burning ? worstBurning : worstElsewhere) = std::max(burning ? worstBurning : worstElsewhere, err);
            }
    EXPECT_GT(peak, 1.0) << "a target of several 1/s";
    EXPECT_LT(worstBurning, 1e-3 * peak);
    EXPECT_LT(worstElsewhere, 1e-3 * peak);
    EXPECT_LT(s.maxDivergence(), 1e-3 * peak) << "the reported divergence is the error from the target";
}

const char* kFireDomain = R"("domain": {"min": [0,0,0], "max": [1,1,1], "voxel_size": 0.125})";

std::string sceneError(const std::string& text)
{
    try {
        parseScene(text, "scenes/fire.json");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "no error";
}

TEST(FireScene, FireWithoutFuelIsRejected)
{
    EXPECT_EQ(
        "scenes/fire.json: /fire: a fire needs fuel: give at least one source or collider \"emit\" a \"fuel\" rate > 0",
        sceneError(std::string("{") + kFireDomain + R"(, "fire": {},
                 "sources": [{"shape": {"type": "sphere", "center": [0.5,0.5,0.5], "radius": 0.2}, "density": 1}]})"));
    EXPECT_EQ("scenes/fire.json: /fire/max_temperature: must be above ignition_temperature (900 K)",
              sceneError(std::string("{") + kFireDomain +
                         R"(, "fire": {"ignition_temperature": 900, "max_temperature": 800}})"));
    EXPECT_EQ("scenes/fire.json: /fire/cooling/model: expected one of \"radiative\", \"newtonian\", got \"fast\"",
              sceneError(std::string("{") + kFireDomain + R"(, "fire": {"cooling": {"model": "fast"}}})"));
}

TEST(FireScene, FireBlockFillsTheSettingsAndAddsFuelAndFlameFields)
{
    const Scene sc = parseScene(std::string("{") + kFireDomain + R"(, "fire": {"burn_rate": 6, "expansion": 0,
        "cooling": {"model": "newtonian", "rate": 1.5}},
        "sources": [{"shape": {"type": "sphere", "center": [0.5,0.2,0.5], "radius": 0.2}, "fuel": 2,
                     "temperature": 1000, "emit": "surface"}]})",
                                "scenes/fire.json");
    EXPECT_TRUE(sc.fire.enabled);
    EXPECT_EQ(6.f, sc.fire.burnRate);
    EXPECT_EQ(0.f, sc.fire.expansion);
    EXPECT_EQ(CoolingModel::Newtonian, sc.fire.cooling);
    EXPECT_EQ(1.5f, sc.fire.coolingRate);
    EXPECT_EQ(2.f, sc.sources[0].fuel);
    EXPECT_EQ(EmitRegion::Surface, sc.sources[0].emit);
    EXPECT_EQ((std::vector<std::string>{"density", "temperature", "vel", "fuel", "flame"}), sc.output.fields);
}

TEST(FireScene, EmbersBlockFillsTheSettingsAndAddsThePointsGrid)
{
    const std::string fuelled = R"("sources": [{"shape": {"type": "sphere", "center": [0.5,0.2,0.5], "radius": 0.2},
                                    "fuel": 2, "temperature": 1000}])";
    const Scene sc = parseScene(std::string("{") + kFireDomain + R"(, "fire": {"embers": {"rate": 300,
        "lifetime": 1.5, "integrator": "rk2", "seed": 9, "max_particles": 1000}}, )" + fuelled + "}",
                                "scenes/fire.json");
    EXPECT_TRUE(sc.fire.embers.enabled);
    EXPECT_EQ(300.f, sc.fire.embers.rate);
    EXPECT_EQ(1.5f, sc.fire.embers.lifetime);
    EXPECT_EQ(ParticleIntegrator::Rk2, sc.fire.embers.integrator);
    EXPECT_EQ(9u, sc.fire.embers.seed);
    EXPECT_EQ(1000u, sc.fire.embers.maxParticles);
    EXPECT_EQ((std::vector<std::string>{"density", "temperature", "vel", "fuel", "flame", "embers"}), sc.output.fields);

    EXPECT_EQ("scenes/fire.json: /fire/embers/integrator: expected one of \"rk2\", \"rk3\", got \"euler\"",
              sceneError(std::string("{") + kFireDomain + R"(, "fire": {"embers": {"integrator": "euler"}}, )" +
                         fuelled + "}"));
    EXPECT_EQ("scenes/fire.json: /fire/embers/lifetime: expected a time > 0 (s), got 0",
              sceneError(std::string("{") + kFireDomain + R"(, "fire": {"embers": {"lifetime": 0}}, )" + fuelled +
                         "}"));
}

}  // namespace
}  // namespace stoke
