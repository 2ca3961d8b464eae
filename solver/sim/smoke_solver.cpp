// The smoke solver's step. Stage order follows Stam's stable fluids with sources first: add
// sources, advect everything through the current velocity, add body forces, diffuse, project.
#include "solver/sim/smoke_solver.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/core/volume_integral.h"
#include "solver/sim/emitter.h"

namespace stoke {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double maxAbs(const Array3f& a)
{
    const size_t slab = size_t(a.nx()) * size_t(a.ny());
    return parallelMax(a.nz(), [&](int k) {
        const float* p = a.data() + slab * size_t(k);
        float m = 0.f;
        for (size_t n = 0; n < slab; ++n) m = std::max(m, std::fabs(p[n]));
        return double(m);
    });
}

// Linear index of the first sample that is NaN, Inf or below `lowest`, or SIZE_MAX. The scan is a
// branch-free pass; only a slice with a bad sample is searched again.
size_t firstInvalid(const Array3f& a, float lowest)
{
    const size_t slab = size_t(a.nx()) * size_t(a.ny());
    std::vector<size_t> first(size_t(a.nz()), std::numeric_limits<size_t>::max());
    auto invalid = [lowest](float x) { return !(x >= lowest) || !std::isfinite(x); };
    parallelFor(a.nz(), [&](int k) {
        const float* p = a.data() + slab * size_t(k);
        // NaN and Inf have every exponent bit set; below `lowest` is a compare (false for NaN,
        // which the bits catch). Integer ops and no early exit, so the scan vectorises.
        uint32_t bad = 0;
        for (size_t n = 0; n < slab; ++n) {
            uint32_t bits;
            std::memcpy(&bits, p + n, sizeof bits);
            bad |= uint32_t((bits & 0x7f800000u) == 0x7f800000u) | uint32_t(p[n] < lowest);
        }
        if (!bad) return;
        for (size_t n = 0; n < slab; ++n)
            if (invalid(p[n])) {
                first[size_t(k)] = slab * size_t(k) + n;
                return;
            }
    });
    for (size_t f : first)
        if (f != std::numeric_limits<size_t>::max()) return f;
    return std::numeric_limits<size_t>::max();
}

}  // namespace

const char* stageName(int stage)
{
    static const char* names[kStageCount] = {"sources",   "advection", "combustion", "forces",
                                             "viscosity", "pressure",  "particles"};
    return names[stage];
}

SmokeSolver::SmokeSolver(const Scene& scene)
    : mScene(scene),
      mColliders(makeColliders(scene)),
      mVel(scene.grid),
      mVelScratch(scene.grid),
      mAdvector(scene.grid),
      mConfinement(scene.grid),
      mPressureSolver(scene.grid)
{
    const GridSpec& g = scene.grid;
    mDensity.resize(g.nx, g.ny, g.nz, 0.f);
    mTemperature.resize(g.nx, g.ny, g.nz, scene.gas.ambientTemperature);
    mPressure.resize(g.nx, g.ny, g.nz, 0.f);
    mScalarScratch.resize(g.nx, g.ny, g.nz, 0.f);
    if (scene.fire.enabled) {
        mFuel.resize(g.nx, g.ny, g.nz, 0.f);
        mFlame.resize(g.nx, g.ny, g.nz, 0.f);
        mBurned.resize(g.nx, g.ny, g.nz, 0.f);
        if (scene.fire.embers.enabled) mEmbers = std::make_unique<EmberSystem>(g, scene.fire.embers);
    }
    voxelizeColliders(g, mColliders, &mFlags, &mSolidVelocity);
    for (const auto& c : mColliders) mCollidersMove |= c->moves();
    if (scene.gas.viscosity > 0.f) mViscosity = std::make_unique<ViscositySolver>(g);
    enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
}

float SmokeSolver::speedBound(int frame) const
{
    double u = maxAbs(mVel.u), v = maxAbs(mVel.v), w = maxAbs(mVel.w);
    double bound = std::sqrt(u * u + v * v + w * w);
    for (const FaceBoundary& f : mScene.boundary.faces) bound = std::max(bound, double(length(f.velocity)));
    for (const Source& s : mScene.sources)
        if (s.velocity && frame >= s.startFrame && frame <= s.endFrame)
            bound = std::max(bound, double(length(*s.velocity)));
    bound = std::max(bound, colliderSpeedBound(mScene, mColliders, frame));
    return float(bound);
}

void SmokeSolver::updateColliders(double t0, double t1)
{
    for (const auto& c : mColliders) c->update(t1, t1 - t0);
    voxelizeColliders(mScene.grid, mColliders, &mFlags, &mSolidVelocity);
    // Cells the solid moved into lose their smoke, heat and fuel: nothing is left inside a solid.
    const float ambient = mScene.gas.ambientTemperature;
    const bool fire = burns();
    const size_t slab = size_t(mScene.grid.nx) * size_t(mScene.grid.ny);
    parallelFor(mScene.grid.nz, [&](int k) {
        for (size_t n = slab * size_t(k), e = n + slab; n < e; ++n)
            if (isSolid(mFlags[n])) {
                mDensity[n] = 0.f;
                mTemperature[n] = ambient;
                if (fire) mFuel[n] = mFlame[n] = 0.f;
            }
    });
    // Faces on the solid move with it, so that advection near the wall sees the wall's motion.
    enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
}

void SmokeSolver::checkFinite(int frame, int stage) const
{
    // Only the fields the stage writes: one that a stage leaves alone cannot turn bad in it, and
    // a scan of every field after every stage cost as much as the forces stage at 128^3.
    unsigned written = 0;
    switch (stage) {
    case kStageSources: written = kCheckVelocity | kCheckDensity | kCheckTemperature | kCheckFuel; break;
    case kStageAdvection:
        written = kCheckVelocity | kCheckDensity | kCheckTemperature | kCheckFuel | kCheckFlame;
        break;
    case kStageCombustion: written = burns() ? kCheckDensity | kCheckTemperature | kCheckFuel | kCheckFlame : 0u; break;
    case kStageForces: written = kCheckVelocity; break;
    case kStageViscosity: written = mViscosity ? kCheckVelocity : 0u; break;
    case kStagePressure: written = kCheckVelocity | kCheckPressure; break;
    default: written = ~0u;
    }
    checkFields(frame, stage, written);
}

void SmokeSolver::checkFields(int frame, int stage, unsigned which) const
{
    constexpr float kAny = -std::numeric_limits<float>::infinity();
    const struct {
        const char* name;
        const Array3f* a;
        float lowest;  // a temperature below 0 K is as broken as a NaN
        unsigned bit;
    } fields[] = {{"vel.x", &mVel.u, kAny, kCheckVelocity},
                  {"vel.y", &mVel.v, kAny, kCheckVelocity},
                  {"vel.z", &mVel.w, kAny, kCheckVelocity},
                  {"density", &mDensity, kAny, kCheckDensity},
                  {"temperature", &mTemperature, 0.f, kCheckTemperature},
                  {"pressure", &mPressure, kAny, kCheckPressure},
                  {"fuel", &mFuel, kAny, kCheckFuel},
                  {"flame", &mFlame, kAny, kCheckFlame}};
    for (const auto& f : fields) {
        if (!(which & f.bit)) continue;
        const size_t bad = firstInvalid(*f.a, f.lowest);
        if (bad == std::numeric_limits<size_t>::max()) continue;
        const int nx = f.a->nx(), ny = f.a->ny();
        const int i = int(bad % size_t(nx)), j = int((bad / size_t(nx)) % size_t(ny)),
                  k = int(bad / (size_t(nx) * size_t(ny)));
        const float v = (*f.a)[bad];
        char what[64];
        if (std::isnan(v))
            std::snprintf(what, sizeof what, "NaN");
        else if (std::isinf(v))
            std::snprintf(what, sizeof what, "Inf");
        else
            std::snprintf(what, sizeof what, "%.4g K, below 0 K,", double(v));
        char msg[256];
        std::snprintf(msg, sizeof msg, "frame %d, stage %s: field \"%s\" holds %s at sample (%d, %d, %d)", frame,
                      stageName(stage), f.name, what, i, j, k);
        throw SimulationError(msg);
    }
}

SubstepReport SmokeSolver::step(float dt, double timeEnd, int frame)
{
    SubstepReport report;
    report.dt = dt;
    const GasSettings& gas = mScene.gas;
    const GridSpec& g = mScene.grid;

    auto t0 = Clock::now();
    if (mCollidersMove) updateColliders(timeEnd - double(dt), timeEnd);
    applySources(mScene, g, frame, timeEnd, dt, &mDensity, &mTemperature, burns() ? &mFuel : nullptr, &mVel);
    applyColliderEmission(mScene, mColliders, frame, dt, &mDensity, &mTemperature, burns() ? &mFuel : nullptr);
    report.ms[kStageSources] = msSince(t0);
    checkFinite(frame, kStageSources);

    t0 = Clock::now();
    // Every scalar shares one backtrace; each is advected in place.
    if (burns())
        mAdvector.advectScalars(gas.advection, mVel, dt, {&mDensity, &mTemperature, &mFuel, &mFlame},
                                {&mDensity, &mTemperature, &mFuel, &mFlame});
    else
        mAdvector.advectScalars(gas.advection, mVel, dt, {&mDensity, &mTemperature}, {&mDensity, &mTemperature});
    mAdvector.advectVelocity(gas.advection, mVel, dt, &mVelScratch);
    mVel.swap(mVelScratch);
    {
        // Dissipation (exact decay over dt) and clearing the inside of solids, in one pass.
        const float keepDensity = std::exp(-gas.dissipationDensity * dt);
        const float keepHeat = std::exp(-gas.dissipationTemperature * dt);
        const float ambient = gas.ambientTemperature;
        const bool fire = burns();
        parallelFor(g.nz, [&](int k) {
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const size_t n = mDensity.index(i, j, k);
                    const bool solid = isSolid(mFlags[n]);
                    mDensity[n] = solid ? 0.f : mDensity[n] * keepDensity;
                    mTemperature[n] = solid ? ambient : ambient + (mTemperature[n] - ambient) * keepHeat;
                    if (fire && solid) mFuel[n] = mFlame[n] = 0.f;
                }
        });
    }
    report.ms[kStageAdvection] = msSince(t0);
    checkFinite(frame, kStageAdvection);

    t0 = Clock::now();
    if (burns()) {
        report.combustion = burnFuel(g, mFlags, mScene.fire, dt, &mFuel, &mFlame, &mDensity, &mTemperature, &mBurned);
        coolGas(g, mScene.fire, gas.ambientTemperature, dt, &mTemperature);
        // Embers are born where fuel burned this substep, at the gas's temperature there.
        if (mEmbers) mEmbers->emit(mBurned, mTemperature, mVel, dt, mStepIndex);
    }
    report.ms[kStageCombustion] = msSince(t0);
    checkFinite(frame, kStageCombustion);

    t0 = Clock::now();
    const Vec3 up = -normalize(mScene.gravity);
    addBuoyancy(g, mFlags, mDensity, mTemperature, gas.ambientTemperature, gas.buoyancyDensity,
                gas.buoyancyTemperature, up, dt, &mVel);
    const float flameBoost = burns() ? mScene.fire.flameVorticity : 0.f;
    if (gas.vorticity > 0.f || flameBoost > 0.f)
    {
        // The velocity copy advection left behind is free until the next step: it lends its storage.
        const VorticityConfinement::Scratch scratch{mVelScratch.u.data(), mVelScratch.v.data(), mVelScratch.w.data(),
                                                    mScalarScratch.data()};
        mConfinement.apply(mFlags, gas.vorticity, dt, &mVel, flameBoost > 0.f ? &mFlame : nullptr, flameBoost,
                           &scratch);
    }
    report.ms[kStageForces] = msSince(t0);
    checkFinite(frame, kStageForces);

    t0 = Clock::now();
    if (mViscosity) {
        enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
        report.viscosity = mViscosity->diffuse(mFlags, mScene.boundary, gas.viscosity, dt, 1e-6, 200, &mVel);
    }
    report.ms[kStageViscosity] = msSince(t0);
    checkFinite(frame, kStageViscosity);

    t0 = Clock::now();
    const bool expands = burns() && mScene.fire.expansion > 0.f;
    if (expands) expansionDivergence(g, mScene.fire, dt, &mBurned);
    report.pressure = mPressureSolver.project(mScene.pressure, mFlags, mScene.boundary, mSolidVelocity, dt, &mVel,
                                              &mPressure, expands ? &mBurned : nullptr);
    report.ms[kStagePressure] = msSince(t0);
    checkFinite(frame, kStagePressure);

    // Particles ride the projected (divergence-free) velocity.
    t0 = Clock::now();
    if (mEmbers) {
        mEmbers->advance(mVel, gas.ambientTemperature, up, dt);
        report.particles = mEmbers->particles().size();
    }
    report.ms[kStageParticles] = msSince(t0);
    ++mStepIndex;
    return report;
}

double SmokeSolver::maxDivergence() const
{
    // With expansion the projection prescribes the divergence of burning cells (mBurned holds it
    // after a step): what is left is the difference.
    const bool expands = burns() && mScene.fire.expansion > 0.f;
    return stoke::maxDivergence(mScene.grid, mFlags, mVel, expands ? &mBurned : nullptr);
}

void SmokeSolver::restore(const SolverState& st, const EmberSystem* embers)
{
    auto same = [](const Array3f& a, const Array3f& b) {
        return a.nx() == b.nx() && a.ny() == b.ny() && a.nz() == b.nz();
    };
    if (!same(st.velocity.u, mVel.u) || !same(st.velocity.v, mVel.v) || !same(st.velocity.w, mVel.w) ||
        !same(st.density, mDensity) || !same(st.temperature, mTemperature) || !same(st.pressure, mPressure) ||
        !same(st.fuel, mFuel) || !same(st.flame, mFlame))
        throw std::invalid_argument("restore: the state's grid does not match the solver's");
    if (bool(embers) != bool(mEmbers)) throw std::invalid_argument("restore: embers given to a scene without them");
    mVel = st.velocity;
    mDensity = st.density;
    mTemperature = st.temperature;
    mPressure = st.pressure;
    mFuel = st.fuel;
    mFlame = st.flame;
    mStepIndex = st.stepIndex;
    if (embers) *mEmbers = *embers;
}

double SmokeSolver::totalDensity() const { return volumeIntegral(mScene.grid, mDensity); }
double SmokeSolver::totalFuel() const { return burns() ? volumeIntegral(mScene.grid, mFuel) : 0.0; }

size_t estimateSmokeSolverBytes(const Scene& scene)
{
    // Floats per cell: velocity and its advection copy (6), density, temperature, pressure and a
    // scalar scratch (4), the solid velocity grid (3), MacCormack's two scratch fields (2), the
    // pressure solver with its multigrid levels (about 8), the cache's cell-centred velocity (3);
    // vorticity confinement borrows the velocity copy. Viscosity adds 4; fire adds fuel, flame and
    // the burned field (3). Plus one byte of flags.
    size_t floats = 6 + 4 + 3 + 2 + 8 + 3 + (scene.gas.viscosity > 0.f ? 4 : 0) + (scene.fire.enabled ? 3 : 0);
    return scene.grid.cellCount() * (floats * sizeof(float) + 1);
}

}  // namespace stoke
