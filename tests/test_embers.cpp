// Tests of the ember and spark particles: RK2 and Ralston's RK3 carry a tracer around a solid-body
// rotation with exactly the error of their stability polynomials R(i w dt) (the MAC interpolation
// of a linear field is exact, so only the time integration errs) and converge at orders 2 and 3;
// slip, buoyancy and cooling follow their closed forms; no particle is ever alive outside the
// domain; emission counts have the expectation rate * burned * dx^3 and the same bits for any
// thread count; checkpoints round-trip; the `embers` OpenVDB PointDataGrid reads back through
// OpenVDB with its positions and attributes.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <complex>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <vector>
#include <sstream>
#include <string>

#include "solver/core/errors.h"
#include "solver/core/up_axis.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/embers.h"
#include "solver/step/advection.h"
#include "solver/step/sparse_grid.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

GridSpec makeGrid(int n, float dx, const Vec3& origin = Vec3())
{
    GridSpec g;
    g.nx = g.ny = g.nz = n;
    g.dx = dx;
    g.origin = origin;
    return g;
}

// Sets every face sample to the matching component of f(world position of the face).
void fillVelocity(const GridSpec& g, MacVelocity* vel, const std::function<Vec3(const Vec3&)>& f)
{
    vel->resize(g);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = vel->component(axis);
        for (int k = 0; k < c.nz(); ++k) {
            for (int j = 0; j < c.ny(); ++j) {
                for (int i = 0; i < c.nx(); ++i) c(i, j, k) = f(g.faceCentreWorld(axis, i, j, k))[axis];
            }
        }
    }
}

// A smooth swirling flow with a mean drift, for tests that need a non-trivial field.
Vec3 swirl(const Vec3& p)
{
    return Vec3(0.6f * std::sin(7.f * p.y) + 0.1f, 0.5f * std::cos(5.f * p.z + 1.f),
                0.4f * std::sin(6.f * p.x) + 0.3f);
}

void addParticle(ParticleSoA* p, const Vec3& x, const Vec3& v, float temperatureK, float lifetime,
                 uint32_t id)
{
    p->px.push_back(x.x);
    p->py.push_back(x.y);
    p->pz.push_back(x.z);
    p->vx.push_back(v.x);
    p->vy.push_back(v.y);
    p->vz.push_back(v.z);
    p->temperatureK.push_back(temperatureK);
    p->age.push_back(0.f);
    p->lifetime.push_back(lifetime);
    p->id.push_back(id);
}

Vec3 position(const ParticleSoA& p, size_t n) { return Vec3(p.px[n], p.py[n], p.pz[n]); }
Vec3 velocity(const ParticleSoA& p, size_t n) { return Vec3(p.vx[n], p.vy[n], p.vz[n]); }

// Settings for a particle that only moves with the fluid and never dies.
EmberSettings tracerSettings(ParticleIntegrator scheme)
{
    EmberSettings s;
    s.enabled = true;
    s.drag = 0.f;
    s.buoyancy = 0.f;
    s.coolingRate = 0.f;
    s.lifetime = 1e9f;
    s.deathTemperatureK = 0.f;
    s.integrator = scheme;
    return s;
}

bool sameBits(const ParticleSoA& a, const ParticleSoA& b)
{
    if (a.size() != b.size()) return false;
    auto eq = [](const auto& x, const auto& y) {
        return x.size() == y.size() &&
               (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
    };
    return eq(a.px, b.px) && eq(a.py, b.py) && eq(a.pz, b.pz) && eq(a.vx, b.vx) &&
           eq(a.vy, b.vy) && eq(a.vz, b.vz) && eq(a.temperatureK, b.temperatureK) &&
           eq(a.age, b.age) && eq(a.lifetime, b.lifetime) && eq(a.id, b.id);
}

// ---- advection in a solid-body rotation ------------------------------------------------------------

constexpr double kPi = 3.14159265358979323846;

struct RevolutionError {
    double position = 0.0;  // m: distance from the start after one period (exact: 0)
    double radius = 0.0;    // m: |final radius - initial radius|
    double predictedPosition = 0.0, predictedRadius = 0.0;  // from the stability polynomial
};

// A tracer at radius r from the axis (0.5, 0.5, z) of a rotation at w = 2 pi rad/s, after one
// revolution in `steps` steps. u = -w (y - c), v = w (x - c) is linear, so the trilinear MAC
// interpolation is exact and the method applied to z' = i w z gives z_N = R(i w dt)^N z_0 exactly.
RevolutionError oneRevolution(ParticleIntegrator scheme, int steps)
{
    const GridSpec g = makeGrid(16, 1.f / 16.f);
    const double w = 2.0 * kPi, c = 0.5, r = 0.25;
    MacVelocity vel;
    fillVelocity(g, &vel, [&](const Vec3& p) {
        return Vec3(float(-w * (p.y - c)), float(w * (p.x - c)), 0.f);
    });
    EmberSystem embers(g, tracerSettings(scheme));
    const Vec3 start(float(c + r), float(c), 0.4f);
    addParticle(&embers.particles(), start, sampleVelocity(g, vel, start), 1000.f, 1e9f, 0);

    const float dt = float(1.0 / steps);
    for (int n = 0; n < steps; ++n) embers.advance(vel, 293.f, Vec3(0.f, 0.f, 1.f), dt);

    RevolutionError e;
    const ParticleSoA& p = embers.particles();
    EXPECT_EQ(p.size(), 1u);
    if (p.size() != 1) return e;
    const double dxp = double(p.px[0]) - start.x, dyp = double(p.py[0]) - start.y;
    e.position = std::sqrt(dxp * dxp + dyp * dyp);
    e.radius = std::abs(std::hypot(double(p.px[0]) - c, double(p.py[0]) - c) - r);
    // The step in float: the rotation angle per step as the solver sees it.
    const std::complex<double> z(0.0, w * double(dt));
    const std::complex<double> R = scheme == ParticleIntegrator::Rk2
                                       ? 1.0 + z + z * z / 2.0
                                       : 1.0 + z + z * z / 2.0 + z * z * z / 6.0;
    const std::complex<double> RN = std::pow(R, steps);
    e.predictedPosition = r * std::abs(RN - 1.0);
    e.predictedRadius = r * std::abs(std::abs(RN) - 1.0);
    EXPECT_NEAR(p.pz[0], start.z, 1e-6f) << "no motion along the rotation axis";
    return e;
}

void checkRevolution(ParticleIntegrator scheme, const char* name, double radiusBound64,
                     double minOrder)
{
    const int steps[3] = {32, 64, 128};
    RevolutionError e[3];
    for (int n = 0; n < 3; ++n) {
        e[n] = oneRevolution(scheme, steps[n]);
        std::printf("[ %s ] %3d steps/rev: position error %.3e m (predicted %.3e), radius error "
                    "%.3e m (predicted %.3e)\n",
                    name, steps[n], e[n].position, e[n].predictedPosition, e[n].radius,
                    e[n].predictedRadius);
        // Float rounding of positions near 0.5 m over <= 128 steps stays below 1e-6 m.
        EXPECT_NEAR(e[n].position, e[n].predictedPosition, 0.02 * e[n].predictedPosition + 1e-6)
            << name << ", " << steps[n] << " steps: the error is the stability polynomial's";
        EXPECT_NEAR(e[n].radius, e[n].predictedRadius, 0.02 * e[n].predictedRadius + 1e-6)
            << name << ", " << steps[n] << " steps";
    }
    EXPECT_LT(e[1].radius, radiusBound64) << name << ": radius error after one revolution, 64 steps";
    const double order1 = std::log2(e[0].position / e[1].position);
    const double order2 = std::log2(e[1].position / e[2].position);
    std::printf("[ %s ] observed order %.3f (32->64), %.3f (64->128)\n", name, order1, order2);
    EXPECT_GT(order1, minOrder) << name;
    EXPECT_GT(order2, minOrder) << name;
}

TEST(Embers, Rk2TracerStaysOnItsCircleAndConvergesAtSecondOrder)
{
    // Radius error of the midpoint rule: r N theta^4 / 8 = 1.86e-4 m at 64 steps, r = 0.25 m.
    checkRevolution(ParticleIntegrator::Rk2, "RK2", 2.5e-4, 1.8);
}

TEST(Embers, Rk3TracerStaysOnItsCircleAndConvergesAtThirdOrder)
{
    // Radius error of any 3-stage third-order method: r N theta^4 / 24 = 6.2e-5 m at 64 steps.
    checkRevolution(ParticleIntegrator::Rk3, "RK3", 8e-5, 2.7);
}

// ---- slip, buoyancy, cooling, death ------------------------------------------------------------------

// One particle in still air, integrated for `steps` steps of dt.
struct StillAirRun {
    GridSpec grid = makeGrid(16, 0.25f);
    MacVelocity vel{grid};
    EmberSystem embers;

    explicit StillAirRun(const EmberSettings& s) : embers(grid, s) { vel.fill(0.f); }
};

TEST(Embers, BuoyancyAcceleratesAndDragRelaxesTheSlip)
{
    const float ambient = 300.f, excess = 500.f;
    for (ParticleIntegrator scheme : {ParticleIntegrator::Rk2, ParticleIntegrator::Rk3}) {
        EmberSettings s = tracerSettings(scheme);
        s.drag = 4.f;
        s.buoyancy = 0.02f;
        const double b = double(s.buoyancy) * excess, d = s.drag;  // m/s^2, 1/s
        {
            // Initial acceleration: v(h) / h = b (1 - e^{-d h}) / (d h) -> b.
            StillAirRun run(s);
            addParticle(&run.embers.particles(), Vec3(2.f, 2.f, 1.f), Vec3(), ambient + excess,
                        1e9f, 0);
            const float h = 1e-3f;
            run.embers.advance(run.vel, ambient, Vec3(0.f, 0.f, 1.f), h);
            const ParticleSoA& p = run.embers.particles();
            ASSERT_EQ(p.size(), 1u);
            EXPECT_NEAR(p.vz[0] / h, b, 0.01 * b) << "initial acceleration buoyancy * dT (1%)";
            EXPECT_EQ(p.vx[0], 0.f);
            EXPECT_EQ(p.vy[0], 0.f);
        }
        {
            // Terminal approach: v(t) = (b / d)(1 - e^{-d t}), z(t) = z0 + (b / d)(t - v/b).
            StillAirRun run(s);
            addParticle(&run.embers.particles(), Vec3(2.f, 2.f, 0.5f), Vec3(), ambient + excess,
                        1e9f, 0);
            const float h = 0.01f;
            const int steps = 50;
            for (int n = 0; n < steps; ++n) {
                run.embers.advance(run.vel, ambient, Vec3(0.f, 0.f, 2.f), h);  // up is normalised
            }
            const ParticleSoA& p = run.embers.particles();
            ASSERT_EQ(p.size(), 1u);
            const double t = steps * double(h);
            const double v = b / d * (1.0 - std::exp(-d * t));
            const double z = 0.5 + b / d * t - v / d;
            EXPECT_NEAR(p.vz[0], v, 0.01 * v) << "buoyant slip after 0.5 s (1%)";
            EXPECT_NEAR(p.pz[0] - 0.5, z - 0.5, 0.01 * (z - 0.5)) << "height gained (1%)";
        }
        {
            // Drag alone: a slip of 1 m/s in still air at ambient temperature decays as e^{-d t}.
            StillAirRun run(s);
            addParticle(&run.embers.particles(), Vec3(1.f, 2.f, 2.f), Vec3(1.f, 0.f, 0.f), ambient,
                        1e9f, 0);
            const float h = 0.01f;
            for (int n = 0; n < 50; ++n) run.embers.advance(run.vel, ambient, Vec3(0, 0, 1), h);
            const ParticleSoA& p = run.embers.particles();
            ASSERT_EQ(p.size(), 1u);
            const double v = std::exp(-d * 0.5), x = 1.0 + (1.0 - v) / d;
            EXPECT_NEAR(p.vx[0], v, 0.01 * v) << "slip relaxes at the drag rate (1%)";
            EXPECT_NEAR(p.px[0] - 1.0, x - 1.0, 0.01 * (x - 1.0)) << "distance coasted (1%)";
        }
        {
            // Drag, buoyancy and cooling together: the stages see T at their own times, so
            // v(t) = b (e^{-c t} - e^{-d t}) / (d - c).
            EmberSettings sc = s;
            sc.coolingRate = 1.5f;
            StillAirRun run(sc);
            addParticle(&run.embers.particles(), Vec3(2.f, 2.f, 0.5f), Vec3(), ambient + excess,
                        1e9f, 0);
            const float h = 0.02f;
            for (int n = 0; n < 40; ++n) run.embers.advance(run.vel, ambient, Vec3(0, 0, 1), h);
            const ParticleSoA& p = run.embers.particles();
            ASSERT_EQ(p.size(), 1u);
            const double c = sc.coolingRate, t = 0.8;
            const double v = b * (std::exp(-c * t) - std::exp(-d * t)) / (d - c);
            EXPECT_NEAR(p.vz[0], v, 0.01 * v) << "cooling buoyant particle (1%)";
        }
    }
}

TEST(Embers, CoolingIsExponentialAndColdOrOldParticlesDie)
{
    EmberSettings s = tracerSettings(ParticleIntegrator::Rk3);
    s.coolingRate = 1.5f;
    s.deathTemperatureK = 500.f;
    StillAirRun run(s);
    const float ambient = 300.f, t0 = 1500.f, h = 0.01f;
    addParticle(&run.embers.particles(), Vec3(2.f, 2.f, 2.f), Vec3(), t0, 1e9f, 0);
    addParticle(&run.embers.particles(), Vec3(2.f, 2.f, 2.f), Vec3(), t0, 0.305f, 1);  // dies old
    // T(t) = 300 + 1200 e^{-1.5 t} reaches 500 K at t = ln(6) / 1.5 = 1.1945 s: step 120.
    int diedAtStep = -1, oldDiedAtStep = -1;
    for (int n = 1; n <= 200 && diedAtStep < 0; ++n) {
        run.embers.advance(run.vel, ambient, Vec3(0.f, 0.f, 1.f), h);
        const ParticleSoA& p = run.embers.particles();
        bool hasCool = false, hasOld = false;
        for (size_t m = 0; m < p.size(); ++m) {
            hasCool = hasCool || p.id[m] == 0;
            hasOld = hasOld || p.id[m] == 1;
            if (p.id[m] != 0) continue;
            const double expected = ambient + (t0 - ambient) * std::exp(-1.5 * n * double(h));
            ASSERT_NEAR(p.temperatureK[m], expected, 1e-4 * expected)
                << "step " << n << ": T relaxes as exp(-rate t) (1e-4 relative)";
            EXPECT_NEAR(p.age[m], n * h, 1e-4f) << "step " << n;
            EXPECT_GE(p.temperatureK[m], s.deathTemperatureK) << "alive means hot enough";
        }
        if (!hasCool) diedAtStep = n;
        if (!hasOld && oldDiedAtStep < 0) oldDiedAtStep = n;
    }
    EXPECT_EQ(diedAtStep, 120) << "first step with T < 500 K (t = 1.1945 s)";
    EXPECT_EQ(oldDiedAtStep, 31) << "first step with age > lifetime 0.305 s";
}

TEST(Embers, NoParticleIsAliveOutsideTheDomain)
{
    const GridSpec g = makeGrid(24, 0.05f, Vec3(-0.6f, 0.f, -0.6f));
    const Vec3 centre = g.origin + Vec3(0.6f, 0.6f, 0.6f);
    MacVelocity vel;
    // A strong outward flow: 8 m/s radially, several cells per step.
    fillVelocity(g, &vel, [&](const Vec3& p) { return normalize(p - centre) * 8.f; });
    Array3f burned(g.nx, g.ny, g.nz, 0.f), temperature(g.nx, g.ny, g.nz, 1500.f);
    for (int k = 8; k < 16; ++k) {
        for (int j = 8; j < 16; ++j) {
            for (int i = 8; i < 16; ++i) burned(i, j, k) = 40.f;  // ~10 particles per cell
        }
    }
    EmberSettings s;
    s.speedJitter = 2.f;
    s.lifetime = 100.f;
    s.coolingRate = 0.f;
    EmberSystem embers(g, s);
    const Vec3 lo = g.origin, hi = g.maxCorner();
    size_t maxAlive = 0, totalEmitted = 0;
    for (int step = 0; step < 60; ++step) {
        if (step < 20) {
            const size_t before = embers.particles().size();
            embers.emit(burned, temperature, vel, 0.02f, uint64_t(step));
            totalEmitted += embers.particles().size() - before;
        }
        embers.advance(vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
        const ParticleSoA& p = embers.particles();
        ASSERT_TRUE(p.consistent());
        maxAlive = std::max(maxAlive, p.size());
        for (size_t n = 0; n < p.size(); ++n) {
            const Vec3 x = position(p, n);
            ASSERT_TRUE(x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y &&
                        x.z >= lo.z && x.z <= hi.z)
                << "step " << step << ": particle " << p.id[n] << " alive at (" << x.x << ", "
                << x.y << ", " << x.z << ")";
            if (n > 0) {
                ASSERT_LT(p.id[n - 1], p.id[n]) << "stable compaction keeps id order";
            }
        }
    }
    EXPECT_GT(totalEmitted, 50000u);
    EXPECT_GT(maxAlive, 5000u) << "the test had particles in flight";
    EXPECT_EQ(embers.particles().size(), 0u) << "everything has left a 1.2 m box at 8 m/s";
}

// ---- emission ------------------------------------------------------------------------------------

struct EmissionScene {
    GridSpec grid;
    MacVelocity vel;
    Array3f burned, temperature;

    explicit EmissionScene(int n = 32) : grid(makeGrid(n, 0.05f, Vec3(-0.8f, 0.f, -0.8f)))
    {
        fillVelocity(grid, &vel, swirl);
        burned.resize(grid.nx, grid.ny, grid.nz);
        temperature.resize(grid.nx, grid.ny, grid.nz);
        for (int k = 0; k < grid.nz; ++k) {
            for (int j = 0; j < grid.ny; ++j) {
                for (int i = 0; i < grid.nx; ++i) {
                    // Burned fuel from 0 to 2 (expected 0 to 0.5 particles per cell), a quarter
                    // of the cells not burning at all.
                    const float f = 1.f + std::sin(0.37f * i + 0.11f * j * j) * std::cos(0.23f * k);
                    burned(i, j, k) = (i + j + k) % 4 == 0 ? 0.f : f;
                    temperature(i, j, k) = 900.f + 10.f * float(i) + float(j);
                }
            }
        }
    }
    double expectedCount(float rate) const
    {
        double sum = 0.0;
        const double dx3 = double(grid.dx) * grid.dx * grid.dx;
        for (size_t n = 0; n < burned.size(); ++n) sum += double(rate) * burned[n] * dx3;
        return sum;
    }
};

TEST(Embers, EmissionCountHasTheExpectedMeanAndParticlesStartInTheirCell)
{
    EmissionScene scene;
    EmberSettings s;
    s.rate = 2000.f;
    s.speedJitter = 0.3f;
    EmberSystem embers(scene.grid, s);
    const int steps = 10;
    for (int step = 0; step < steps; ++step) {
        embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, uint64_t(100 + step));
    }
    const ParticleSoA& p = embers.particles();
    const double expected = steps * scene.expectedCount(s.rate);
    std::printf("[ emission ] %zu particles over %d substeps, expected %.1f (%.3f%% off)\n",
                p.size(), steps, expected, 100.0 * (double(p.size()) / expected - 1.0));
    // About 80k particles: the standard deviation of the total is about 0.2%.
    EXPECT_NEAR(double(p.size()), expected, 0.02 * expected) << "rate * burned * dx^3 (2%)";
    EXPECT_EQ(embers.nextId(), uint32_t(p.size()));

    const GridSpec& g = scene.grid;
    double lifeSum = 0.0;
    for (size_t n = 0; n < p.size(); ++n) {
        ASSERT_EQ(p.id[n], uint32_t(n)) << "ids in emission (cell) order";
        const Vec3 x = position(p, n);
        const Vec3 q = (x - g.origin) / g.dx;
        const int i = int(std::floor(q.x)), j = int(std::floor(q.y)), k = int(std::floor(q.z));
        ASSERT_TRUE(i >= 0 && i < g.nx && j >= 0 && j < g.ny && k >= 0 && k < g.nz);
        ASSERT_GT(scene.burned(i, j, k), 0.f) << "particle " << n << " outside a burning cell";
        EXPECT_EQ(p.temperatureK[n], scene.temperature(i, j, k)) << "the cell's temperature";
        EXPECT_EQ(p.age[n], 0.f);
        ASSERT_GE(p.lifetime[n], 0.5f * s.lifetime);
        ASSERT_LT(p.lifetime[n], 1.5f * s.lifetime);
        lifeSum += p.lifetime[n];
        // v = u(x) + slip, with |slip| <= speedJitter; u from advection's own sampler.
        const Vec3 slip = velocity(p, n) - sampleVelocity(g, scene.vel, x);
        ASSERT_LE(length(slip), s.speedJitter * (1.f + 1e-5f)) << "particle " << n;
    }
    EXPECT_NEAR(lifeSum / double(p.size()), s.lifetime, 0.02 * s.lifetime) << "mean lifetime (2%)";
}

TEST(Embers, EmittedVelocityIsAdvectionsSampler)
{
    // Zero jitter: v must be sampleVelocity(x) itself (the inlined sampler equals it to 1e-6).
    EmissionScene scene;
    EmberSettings s;
    s.speedJitter = 0.f;
    EmberSystem embers(scene.grid, s);
    embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 7);
    const ParticleSoA& p = embers.particles();
    ASSERT_GT(p.size(), 1000u);
    float worst = 0.f;
    for (size_t n = 0; n < p.size(); ++n) {
        const Vec3 u = sampleVelocity(scene.grid, scene.vel, position(p, n));
        worst = std::max(worst, length(velocity(p, n) - u));
    }
    EXPECT_LE(worst, 1e-6f) << "inlined sampler vs sampleVelocity";
}

TEST(Embers, EmissionAndAdvanceAreBitIdenticalAcrossThreadsAndRuns)
{
    EmissionScene scene;
    EmberSettings s;
    s.rate = 6000.f;
    auto run = [&](int threads, uint64_t firstStep) {
        EmberSystem embers(scene.grid, s);
        tbb::task_arena arena(threads);
        arena.execute([&] {
            for (int step = 0; step < 8; ++step) {
                embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, firstStep + step);
                embers.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
            }
        });
        return embers.particles();
    };
    const ParticleSoA one = run(1, 5), two = run(2, 5), again = run(2, 5), other = run(2, 6);
    ASSERT_GT(one.size(), 10000u) << "enough particles for several chunks";
    EXPECT_TRUE(sameBits(one, two)) << "1 vs 2 threads";
    EXPECT_TRUE(sameBits(two, again)) << "same stepIndex, same bits";
    EXPECT_FALSE(sameBits(two, other)) << "the stepIndex keys the random numbers";
}

// The vector steps (4 lanes SSE2, 8 lanes AVX2) must repeat the one-particle step's IEEE operations
// exactly: a run through each gives the scalar run's bytes, deaths and compaction included (a
// strong buoyancy and a cold death threshold kill many, at every lane position).
TEST(Embers, VectorStepsGiveTheScalarBits)
{
    EmissionScene scene;
    EmberSettings s;
    s.rate = 6000.f;
    s.buoyancy = 0.05f;
    s.coolingRate = 3.f;
    s.deathTemperatureK = 600.f;
    auto run = [&](AdvectionKernels kernels, bool* available) {
        EmberSystem embers(scene.grid, s);
        *available = embers.useKernels(kernels);
        size_t died = 0;
        for (int step = 0; step < 8; ++step) {
            embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 11 + step);
            const size_t before = embers.particles().size();
            embers.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.05f);
            died += before - embers.particles().size();
        }
        std::printf("[ kernels %d ] %zu alive, %zu died\n", int(kernels), embers.particles().size(), died);
        return std::make_pair(embers.particles(), died);
    };
    bool available = false;
    const auto scalar = run(AdvectionKernels::Scalar, &available);
    ASSERT_TRUE(available);
    ASSERT_GT(scalar.first.size(), 1000u);
    ASSERT_GT(scalar.second, 1000u) << "enough deaths to exercise the survival masks";
    for (AdvectionKernels k : {AdvectionKernels::Sse2, AdvectionKernels::Avx2}) {
        const auto vec = run(k, &available);
        if (!available) {
            std::printf("[ skipped ] kernels %d: not on this CPU\n", int(k));
            continue;
        }
        EXPECT_EQ(vec.second, scalar.second) << "kernels " << int(k);
        EXPECT_TRUE(sameBits(vec.first, scalar.first)) << "kernels " << int(k);
    }
}

// ---- the sparse domain's tiles ---------------------------------------------------------------------

// The emission scene stored in tiles of 8 (the grid of 28 cells ends in partial tiles), the tiles
// `mask` holds active.
struct TiledEmissionScene {
    SparseGrid sparse;
    TiledField burned, temperature;
    TiledMac vel;

    TiledEmissionScene(const EmissionScene& scene, const TileMask& mask) : sparse(scene.grid, 8)
    {
        burned.reset(&sparse.cells(), 0.f);
        temperature.reset(&sparse.cells(), 293.f);
        for (int a = 0; a < 3; ++a) vel.component(a).reset(&sparse.faces(a), 0.f);
        sparse.activate(mask, {&burned, &temperature}, &vel);
        burned.fromDense(scene.burned);
        temperature.fromDense(scene.temperature);
        for (int a = 0; a < 3; ++a) vel.component(a).fromDense(scene.vel.component(a));
    }
};

// The particles ordered by their bits (ids aside), so that two emissions that visit the cells in
// different orders compare as sets.
std::vector<std::array<uint32_t, 9>> sortedBits(const ParticleSoA& p)
{
    std::vector<std::array<uint32_t, 9>> r(p.size());
    for (size_t n = 0; n < p.size(); ++n) {
        const float f[9] = {p.px[n], p.py[n], p.pz[n], p.vx[n], p.vy[n], p.vz[n], p.temperatureK[n], p.age[n],
                            p.lifetime[n]};
        std::memcpy(r[n].data(), f, sizeof f);
    }
    std::sort(r.begin(), r.end());
    return r;
}

// With every tile active the tiles hold the dense arrays' values: emission gives the dense particles
// (in tile order, so as a set), and every instruction set advances them through the tiles to the
// dense bits.
TEST(Embers, EveryTileActiveGivesTheDenseParticles)
{
    const EmissionScene scene(28);
    TileMask all(scene.grid, 8);
    for (int tk = 0; tk < all.count(2); ++tk)
        for (int tj = 0; tj < all.count(1); ++tj)
            for (int ti = 0; ti < all.count(0); ++ti) all.setActive(ti, tj, tk);
    const TiledEmissionScene tiles(scene, all);
    EmberSettings s;
    s.rate = 6000.f;
    s.buoyancy = 0.05f;
    s.coolingRate = 3.f;
    s.deathTemperatureK = 600.f;
    EmberSystem dense(scene.grid, s), tiled(scene.grid, s);
    dense.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    tiled.emit(tiles.burned, tiles.temperature, tiles.vel, 0.02f, 3);
    ASSERT_GT(dense.particles().size(), 1000u);
    EXPECT_EQ(dense.particles().size(), tiled.particles().size());
    EXPECT_TRUE(sortedBits(dense.particles()) == sortedBits(tiled.particles())) << "the same particles";
    EXPECT_EQ(dense.nextId(), tiled.nextId());
    for (AdvectionKernels k : {AdvectionKernels::Scalar, AdvectionKernels::Sse2, AdvectionKernels::Avx2}) {
        EmberSystem a = tiled, b = tiled;  // the same particles in the same order
        if (!a.useKernels(k) || !b.useKernels(k)) continue;
        for (int step = 0; step < 6; ++step) {
            a.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.05f);
            b.advance(tiles.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.05f);
        }
        EXPECT_LT(a.particles().size(), tiled.particles().size()) << "some died";
        EXPECT_TRUE(sameBits(a.particles(), b.particles())) << "kernels " << int(k);
    }
}

// Only the active tiles emit; a particle in an inactive tile is in air at rest: with no drag and no
// buoyancy it keeps its velocity and moves in a straight line.
TEST(Embers, InactiveTilesEmitNothingAndReadAirAtRest)
{
    const EmissionScene scene(28);
    TileMask half(scene.grid, 8);
    for (int tk = 0; tk < half.count(2); ++tk)
        for (int tj = 0; tj < half.count(1); ++tj)
            for (int ti = 0; ti < 2; ++ti) half.setActive(ti, tj, tk);  // cells i < 16
    const TiledEmissionScene tiles(scene, half);
    EmberSettings s;
    s.rate = 6000.f;
    EmberSystem dense(scene.grid, s), tiled(scene.grid, s);
    dense.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    tiled.emit(tiles.burned, tiles.temperature, tiles.vel, 0.02f, 3);
    const float split = scene.grid.origin.x + 16.f * scene.grid.dx;
    std::vector<float> want, got;
    for (size_t n = 0; n < dense.particles().size(); ++n)
        if (dense.particles().px[n] < split) want.push_back(dense.particles().px[n]);
    for (float x : tiled.particles().px) got.push_back(x);
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    ASSERT_GT(got.size(), 500u);
    EXPECT_TRUE(want == got) << "the dense emission's particles in the active tiles, and only those";

    EmberSettings free = tracerSettings(ParticleIntegrator::Rk3);
    EmberSystem drifter(scene.grid, free);
    // 10 cells into the inactive half: past the u faces of the tile beyond the last active cells,
    // which are stored (sparse_grid.h) and here hold the dense values.
    const Vec3 x0(split + 0.5f, 0.6f, 0.f), v0(0.2f, -0.1f, 0.3f);
    addParticle(&drifter.particles(), x0, v0, 1000.f, 1e9f, 0);
    for (int step = 0; step < 4; ++step) drifter.advance(tiles.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.05f);
    ASSERT_EQ(1u, drifter.particles().size());
    EXPECT_EQ(v0.x, drifter.particles().vx[0]);
    EXPECT_EQ(v0.y, drifter.particles().vy[0]);
    EXPECT_EQ(v0.z, drifter.particles().vz[0]);
    EXPECT_NEAR(x0.x + 0.2f * 0.2f, drifter.particles().px[0], 1e-5f);
    EXPECT_NEAR(x0.z + 0.2f * 0.3f, drifter.particles().pz[0], 1e-5f);
}

TEST(Embers, EmissionStopsAtMaxParticlesAndCountsTheRest)
{
    EmissionScene scene;
    EmberSettings s;
    s.maxParticles = 1000;
    EmberSystem embers(scene.grid, s);
    embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    EmberSystem unlimited(scene.grid, EmberSettings());
    unlimited.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    const ParticleSoA& p = embers.particles();
    ASSERT_EQ(p.size(), 1000u);
    EXPECT_EQ(embers.droppedCount(), unlimited.particles().size() - 1000u);
    EXPECT_EQ(embers.nextId(), 1000u);
    // The kept ones are the first in cell order, the same particles as without the limit.
    for (size_t n = 0; n < p.size(); ++n) {
        ASSERT_EQ(p.px[n], unlimited.particles().px[n]);
        ASSERT_EQ(p.id[n], unlimited.particles().id[n]);
    }
    embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 4);
    EXPECT_EQ(p.size(), 1000u) << "full: nothing more is emitted";
}

TEST(Embers, RejectsSettingsThatCannotBeSimulated)
{
    const GridSpec g = makeGrid(8, 0.1f);
    auto message = [&](const std::function<void(EmberSettings&)>& edit) {
        EmberSettings s;
        edit(s);
        try {
            EmberSystem embers(g, s);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("<accepted>");
    };
    EXPECT_EQ(message([](EmberSettings& s) { s.lifetime = 0.f; }),
              "embers: lifetime must be > 0 s.");
    EXPECT_EQ(message([](EmberSettings& s) { s.rate = -1.f; }),
              "embers: rate must be finite and >= 0.");
    EXPECT_EQ(message([](EmberSettings& s) { s.drag = std::nanf(""); }),
              "embers: drag must be finite and >= 0.");
    EXPECT_EQ(message([](EmberSettings&) {}), "<accepted>");
}

// ---- checkpoints ---------------------------------------------------------------------------------

TEST(Embers, CheckpointRecordRoundTripsAndRejectsDamage)
{
    EmissionScene scene;
    EmberSettings s;
    EmberSystem embers(scene.grid, s);
    for (int step = 0; step < 3; ++step) {
        embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, uint64_t(step));
        embers.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
    }
    std::stringstream buffer(std::ios::in | std::ios::out | std::ios::binary);
    buffer << "prefix";  // records are appended to a checkpoint stream
    embers.write(buffer);
    const std::string bytes = buffer.str();

    EmberSystem restored(scene.grid, s);
    std::istringstream in(bytes, std::ios::binary);
    char prefix[6];
    in.read(prefix, 6);
    restored.read(in, "run/checkpoint.bin");
    EXPECT_TRUE(sameBits(restored.particles(), embers.particles()));
    EXPECT_EQ(restored.nextId(), embers.nextId());
    EXPECT_EQ(in.peek(), std::char_traits<char>::eof()) << "the whole record was read";

    // The restored system continues exactly as the original.
    embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    embers.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
    restored.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 3);
    restored.advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
    EXPECT_TRUE(sameBits(restored.particles(), embers.particles())) << "resume is seamless";

    auto readError = [&](const std::string& record) {
        EmberSystem target(scene.grid, s);
        std::istringstream is(record, std::ios::binary);
        try {
            target.read(is, "run/checkpoint.bin");
        } catch (const IoError& e) {
            return std::string(e.what());
        }
        return std::string("<read>");
    };
    const std::string record = bytes.substr(6);
    EXPECT_EQ(readError(record.substr(0, record.size() - 3)).rfind(
                  "run/checkpoint.bin: ember particles: the record holds ", 0),
              0u);
    EXPECT_EQ(readError("STKSMOKE" + record.substr(8)),
              "run/checkpoint.bin: ember particles: not an ember particle record.");
    EXPECT_EQ(readError(record.substr(0, 10)),
              "run/checkpoint.bin: ember particles: the record is truncated (no header).");
}

// ---- OpenVDB points ----------------------------------------------------------------------------------

class TempDir {
public:
    TempDir()
    {
        static int counter = 0;
        mPath = (fs::temp_directory_path() / ("stoke_test_embers." + std::to_string(::getpid()) +
                                              "." + std::to_string(counter++)))
                    .string();
        fs::remove_all(mPath);
        fs::create_directories(mPath);
    }
    ~TempDir()
    {
        std::error_code ec;
        fs::remove_all(mPath, ec);
    }
    std::string file(const std::string& name) const { return mPath + "/" + name; }

private:
    std::string mPath;
};

std::string readBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct ReadPoint {
    Vec3 position, v;
    float temperature = 0.f, age = 0.f;
    int32_t id = 0;
};

// Reads the `embers` grid through OpenVDB alone, as Houdini and Blender would: a PointDataGrid
// whose "P" is voxel-relative; returns its points keyed by id.
openvdb::points::PointDataGrid::Ptr readEmbersGrid(const std::string& path)
{
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    openvdb::GridBase::Ptr base = file.readGrid("embers");
    file.close();
    return openvdb::gridPtrCast<openvdb::points::PointDataGrid>(base);
}

std::map<int32_t, ReadPoint> readPoints(const openvdb::points::PointDataGrid& grid)
{
    using namespace openvdb::points;
    std::map<int32_t, ReadPoint> out;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P"));
        AttributeHandle<openvdb::Vec3f> v(leaf->constAttributeArray("v"));
        AttributeHandle<float> temperature(leaf->constAttributeArray("temperature"));
        AttributeHandle<float> age(leaf->constAttributeArray("age"));
        AttributeHandle<int32_t> id(leaf->constAttributeArray("id"));
        for (auto idx = leaf->beginIndexOn(); idx; ++idx) {
            const openvdb::Vec3d w =
                grid.transform().indexToWorld(idx.getCoord().asVec3d() + P.get(*idx));
            ReadPoint r;
            r.position = Vec3(float(w.x()), float(w.y()), float(w.z()));
            const openvdb::Vec3f vel = v.get(*idx);
            r.v = Vec3(vel.x(), vel.y(), vel.z());
            r.temperature = temperature.get(*idx);
            r.age = age.get(*idx);
            r.id = id.get(*idx);
            EXPECT_TRUE(out.emplace(r.id, r).second) << "id " << r.id << " twice";
        }
    }
    return out;
}

// `steps` substeps of 0.02 s of emission from the scene's burned fuel, then advance in its wind.
void emitAndAdvance(const EmissionScene& scene, int steps, EmberSystem* embers)
{
    for (int step = 0; step < steps; ++step) {
        embers->emit(scene.burned, scene.temperature, scene.vel, 0.02f, uint64_t(step));
        embers->advance(scene.vel, 293.f, Vec3(0.f, 1.f, 0.f), 0.02f);
    }
}

// output.up_axis "z": the points turn with the grids (solver/core/up_axis.h), positions and v alike,
// so Blender sees the embers rise along +Z.
TEST(EmbersVdb, AZUpFrameTurnsThePointsAndTheirVelocities)
{
    EmissionScene scene;
    EmberSystem embers(scene.grid, EmberSettings{});
    emitAndAdvance(scene, 2, &embers);
    const ParticleSoA& p = embers.particles();
    ASSERT_GT(p.size(), 100u);
    FrameFields fields;
    fields.grid = scene.grid;
    fields.zUp = true;
    fields.points.push_back(embersPointsField(p));
    TempDir dir;
    const std::string path = dir.file("fire.zup.vdb");
    writeFrameVdb(path, fields, /*half=*/false, Compression::Blosc);
    const openvdb::points::PointDataGrid::Ptr grid = readEmbersGrid(path);
    ASSERT_TRUE(grid);
    const std::map<int32_t, ReadPoint> back = readPoints(*grid);
    ASSERT_EQ(back.size(), p.size());
    float worst = 0.f;
    for (size_t n = 0; n < p.size(); ++n) {
        const ReadPoint& r = back.at(int32_t(p.id[n]));
        worst = std::max(worst, length(r.position - toZUp(position(p, n))));
        const Vec3 v = toZUp(Vec3(p.vx[n], p.vy[n], p.vz[n]));
        ASSERT_EQ(r.v.x, v.x);
        ASSERT_EQ(r.v.y, v.y);
        ASSERT_EQ(r.v.z, v.z);
    }
    EXPECT_LT(worst, 1e-5f) << "world positions turned (1e-5 m)";
}

TEST(EmbersVdb, PointsGridReadsBackWithPositionsAndAttributes)
{
    EmissionScene scene;
    EmberSettings s;
    EmberSystem embers(scene.grid, s);
    emitAndAdvance(scene, 4, &embers);
    const ParticleSoA& p = embers.particles();
    ASSERT_GT(p.size(), 10000u);

    FrameFields fields;
    fields.grid = scene.grid;
    fields.scalars.push_back({"temperature", &scene.temperature, 293.f, 0.5f});
    fields.points.push_back(embersPointsField(p));
    fields.numberMeta["frame"] = 3.0;
    TempDir dir;
    const std::string path = dir.file("fire.0003.vdb");
    writeFrameVdb(path, fields, /*half=*/true, Compression::Blosc);

    const openvdb::points::PointDataGrid::Ptr grid = readEmbersGrid(path);
    ASSERT_TRUE(grid) << "embers is a PointDataGrid (what Houdini and Blender read as points)";
    EXPECT_EQ(grid->getName(), "embers");
    EXPECT_EQ(openvdb::points::pointCount(grid->tree()), openvdb::Index64(p.size()));
    // The fields' transform: voxel size dx, voxel (0,0,0) centred on cell (0,0,0).
    EXPECT_NEAR(grid->voxelSize()[0], scene.grid.dx, 1e-9);
    const openvdb::Vec3d c0 = grid->indexToWorld(openvdb::Vec3d(0.0));
    const Vec3 cell0 = scene.grid.cellCentreWorld(0, 0, 0);
    EXPECT_NEAR(c0.x(), cell0.x, 1e-6);
    EXPECT_NEAR(c0.y(), cell0.y, 1e-6);
    EXPECT_NEAR(c0.z(), cell0.z, 1e-6);
    EXPECT_EQ(grid->metaValue<double>("frame"), 3.0);

    auto leaf = grid->tree().cbeginLeaf();
    ASSERT_TRUE(leaf);
    const openvdb::points::AttributeSet::Descriptor& desc = leaf->attributeSet().descriptor();
    EXPECT_EQ(desc.type(desc.find("P")).first, "vec3s");
    EXPECT_EQ(desc.type(desc.find("v")).first, "vec3s");
    EXPECT_EQ(desc.type(desc.find("temperature")).first, "float");
    EXPECT_EQ(desc.type(desc.find("age")).first, "float");
    EXPECT_EQ(desc.type(desc.find("id")).first, "int32");

    const std::map<int32_t, ReadPoint> back = readPoints(*grid);
    ASSERT_EQ(back.size(), p.size());
    float worstPosition = 0.f;
    for (size_t n = 0; n < p.size(); ++n) {
        const auto it = back.find(int32_t(p.id[n]));
        ASSERT_NE(it, back.end()) << "id " << p.id[n];
        const ReadPoint& r = it->second;
        worstPosition = std::max(worstPosition, length(r.position - position(p, n)));
        ASSERT_EQ(r.v.x, p.vx[n]);
        ASSERT_EQ(r.v.y, p.vy[n]);
        ASSERT_EQ(r.v.z, p.vz[n]);
        ASSERT_EQ(r.temperature, p.temperatureK[n]) << "attributes stay full float";
        ASSERT_EQ(r.age, p.age[n]);
    }
    EXPECT_LT(worstPosition, 1e-5f) << "world positions (1e-5 m)";
    std::printf("[ vdb ] %zu points, worst position error %.2e m\n", p.size(), worstPosition);

    // The field grids are still there beside it.
    bool hasTemperature = false;
    for (const VdbGridInfo& info : listVdbGrids(path)) hasTemperature |= info.name == "temperature";
    EXPECT_TRUE(hasTemperature);
}

TEST(EmbersVdb, EmptyParticleSetWritesAnEmptyPointsGrid)
{
    // Chosen: every frame lists the same grids, so an empty set is a valid grid with no points.
    EmissionScene scene;
    ParticleSoA none;
    FrameFields fields;
    fields.grid = scene.grid;
    fields.points.push_back(embersPointsField(none));
    TempDir dir;
    const std::string path = dir.file("fire.0001.vdb");
    writeFrameVdb(path, fields, false, Compression::Zip);
    const openvdb::points::PointDataGrid::Ptr grid = readEmbersGrid(path);
    ASSERT_TRUE(grid);
    EXPECT_EQ(openvdb::points::pointCount(grid->tree()), 0u);
    EXPECT_NEAR(grid->voxelSize()[0], scene.grid.dx, 1e-9);
}

TEST(EmbersVdb, SameParticlesGiveTheSameBytesWithAnyThreadCount)
{
    EmissionScene scene;
    EmberSystem embers(scene.grid, EmberSettings());
    embers.emit(scene.burned, scene.temperature, scene.vel, 0.02f, 1);
    FrameFields fields;
    fields.grid = scene.grid;
    fields.points.push_back(embersPointsField(embers.particles()));
    TempDir dir;
    auto write = [&](int threads, const std::string& name) {
        tbb::task_arena arena(threads);
        arena.execute([&] { writeFrameVdb(dir.file(name), fields, false, Compression::Blosc); });
        return readBytes(dir.file(name));
    };
    const std::string one = write(1, "a.vdb"), two = write(2, "b.vdb");
    EXPECT_GT(one.size(), 100000u);
    EXPECT_TRUE(one == two) << "1 vs 2 threads";
}

TEST(EmbersVdb, RejectsPointsThatCannotBeWritten)
{
    EmissionScene scene;
    ParticleSoA p;
    addParticle(&p, Vec3(0.f, 0.1f, 0.f), Vec3(), 900.f, 1.f, 0u);
    auto error = [&](const std::function<void(FrameFields&)>& edit) {
        FrameFields fields;
        fields.grid = scene.grid;
        fields.scalars.push_back({"temperature", &scene.temperature, 293.f, 0.5f});
        fields.points.push_back(embersPointsField(p));
        edit(fields);
        TempDir dir;
        try {
            writeFrameVdb(dir.file("x.vdb"), fields, false, Compression::None);
        } catch (const IoError& e) {
            const std::string m = e.what();
            return m.substr(m.find(": ") + 2);
        }
        return std::string("<written>");
    };
    EXPECT_EQ(error([](FrameFields&) {}), "<written>");
    EXPECT_EQ(error([](FrameFields& f) { f.points[0].name = "temperature"; }),
              "two grids are both named 'temperature'.");
    EXPECT_EQ(error([](FrameFields& f) { f.points[0].floatAttributes[0].first = "P"; }),
              "points 'embers' has two attributes named 'P' (\"P\" is the position).");
    p.id[0] = 0x80000000u;
    EXPECT_EQ(error([](FrameFields&) {}),
              "points 'embers': attribute 'id' of point 0 is 2147483648, above the int32 range it "
              "is written in.");
    p.id[0] = 0;
    p.py[0] = std::nanf("");
    EXPECT_EQ(error([](FrameFields&) {}),
              "points 'embers': point 0 has a non-finite position (0, nan, 0).");
}

}  // namespace
}  // namespace stoke
