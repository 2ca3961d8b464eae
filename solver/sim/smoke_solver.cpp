// The CPU smoke and fire solver: the operations of the gas stage list (gas_stages.h) on dense
// host arrays, with TBB.
#include "solver/sim/smoke_solver.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "solver/core/errors.h"
#include "solver/core/field_scan.h"
#include "solver/core/parallel.h"
#include "solver/core/volume_integral.h"
#include "solver/sim/emitter.h"
#include "solver/step/dissipation.h"

namespace stoke {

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
    if (scene.gas.upres.enabled) mUpres = std::make_unique<GasUpres>(scene, mColliders);
    enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
}

float SmokeSolver::speedBound(int frame) const
{
    return gasSpeedBound(mScene, mColliders, frame, maxAbsSample(mVel.u), maxAbsSample(mVel.v), maxAbsSample(mVel.w));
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

void SmokeSolver::checkWrites(int frame, StageId stage, unsigned writes) const
{
    if ((writes & kWritesUpres) && mUpres) mUpres->checkWrites(frame);
    // Only the fields the stage writes: one that a stage leaves alone cannot turn bad in it, and
    // a scan of every field after every stage cost as much as the forces stage at 128^3.
    const Array3f* fields[kGasFieldCount] = {&mVel.u,       &mVel.v,    &mVel.w, &mDensity,
                                             &mTemperature, &mPressure, &mFuel,  &mFlame};
    for (int f = 0; f < kGasFieldCount; ++f) {
        if (!scansGasField(f, writes, burns())) continue;
        const Array3f& a = *fields[f];
        const size_t bad = firstInvalidSample(a, gasField(f).lowest);
        if (bad == std::numeric_limits<size_t>::max()) continue;
        const int nx = a.nx(), ny = a.ny();
        throw SimulationError(invalidSampleMessage(frame, stage, gasField(f).name, a[bad], int(bad % size_t(nx)),
                                                   int((bad / size_t(nx)) % size_t(ny)),
                                                   int(bad / (size_t(nx) * size_t(ny)))));
    }
}

SubstepReport SmokeSolver::step(float dt, double timeEnd, int frame)
{
    SubstepReport report = runGasStep(mScene, static_cast<GasStageOps&>(*this), dt, timeEnd, frame);
    ++mStepIndex;
    return report;
}

void SmokeSolver::sources(const StepContext& c)
{
    if (mCollidersMove) updateColliders(c.timeEnd - double(c.dt), c.timeEnd);
    Array3f* fuel = burns() ? &mFuel : nullptr;
    applySources(mScene, mScene.grid, c.frame, c.timeEnd, c.dt, &mDensity, &mTemperature, fuel, &mVel);
    applyColliderEmission(mScene, mColliders, c.frame, c.dt, &mDensity, &mTemperature, fuel);
}

void SmokeSolver::advect(const StepContext& c)
{
    const GasSettings& gas = mScene.gas;
    // Every scalar shares one backtrace; each is advected in place.
    if (burns())
        mAdvector.advectScalars(gas.advection, mVel, c.dt, {&mDensity, &mTemperature, &mFuel, &mFlame},
                                {&mDensity, &mTemperature, &mFuel, &mFlame});
    else
        mAdvector.advectScalars(gas.advection, mVel, c.dt, {&mDensity, &mTemperature}, {&mDensity, &mTemperature});
    mAdvector.advectVelocity(gas.advection, mVel, c.dt, &mVelScratch);
    mVel.swap(mVelScratch);
    dissipate(mScene.grid, mFlags, std::exp(-gas.dissipationDensity * c.dt),
              std::exp(-gas.dissipationTemperature * c.dt), gas.ambientTemperature, &mDensity, &mTemperature,
              burns() ? &mFuel : nullptr, burns() ? &mFlame : nullptr);
}

void SmokeSolver::combust(const StepContext& c)
{
    c.report->combustion =
        burnFuel(mScene.grid, mFlags, mScene.fire, c.dt, &mFuel, &mFlame, &mDensity, &mTemperature, &mBurned);
    coolGas(mScene.grid, mScene.fire, mScene.gas.ambientTemperature, c.dt, &mTemperature);
    // Embers are born where fuel burned this substep, at the gas's temperature there.
    if (mEmbers) mEmbers->emit(mBurned, mTemperature, mVel, c.dt, mStepIndex);
}

void SmokeSolver::forces(const StepContext& c)
{
    const GasSettings& gas = mScene.gas;
    addBuoyancy(mScene.grid, mFlags, mDensity, mTemperature, gas.ambientTemperature, gas.buoyancyDensity,
                gas.buoyancyTemperature, up(), c.dt, &mVel);
    const float flameBoost = burns() ? mScene.fire.flameVorticity : 0.f;
    if (gas.vorticity > 0.f || flameBoost > 0.f) {
        // The velocity copy advection left behind is free until the next step: it lends its storage.
        const VorticityConfinement::Scratch scratch{mVelScratch.u.data(), mVelScratch.v.data(), mVelScratch.w.data(),
                                                    mScalarScratch.data()};
        mConfinement.apply(mFlags, gas.vorticity, c.dt, &mVel, flameBoost > 0.f ? &mFlame : nullptr, flameBoost,
                           &scratch);
    }
}

void SmokeSolver::diffuse(const StepContext& c)
{
    // Prescribed faces are set first, since the solve holds them fixed.
    enforceBoundaryVelocity(mFlags, mScene.boundary, mSolidVelocity, &mVel);
    c.report->viscosity = mViscosity->diffuse(mFlags, mScene.boundary, mScene.gas.viscosity, c.dt, kViscosityTolerance,
                                              kViscosityMaxIterations, &mVel);
}

void SmokeSolver::project(const StepContext& c)
{
    const bool expands = burns() && mScene.fire.expansion > 0.f;
    if (expands) expansionDivergence(mScene.grid, mScene.fire, c.dt, &mBurned);
    c.report->pressure = mPressureSolver.project(mScene.pressure, mFlags, mScene.boundary, mSolidVelocity, c.dt, &mVel,
                                                 &mPressure, expands ? &mBurned : nullptr);
}

void SmokeSolver::moveEmbers(const StepContext& c)
{
    mEmbers->advance(mVel, mScene.gas.ambientTemperature, up(), c.dt);
    c.report->particles = mEmbers->particles().size();
}

void SmokeSolver::upres(const StepContext& c)
{
    // Right after the coarse advection: mVelScratch still holds the velocity it carried the
    // fields through (advect() swapped it out), and the coarse total is the one after its
    // advection and dissipation, which the fine grid matches after its own.
    mUpres->step(mScene, mColliders, mVelScratch, totalDensity(), c);
}

void SmokeSolver::writeExtra(std::ostream& os) const
{
    if (mUpres) mUpres->write(os);
}

void SmokeSolver::readExtra(std::istream& is, const std::string& path)
{
    if (mUpres) mUpres->read(is, path);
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
    return scene.grid.cellCount() * (floats * sizeof(float) + 1) + estimateUpresBytes(scene);
}

size_t estimateUpresBytes(const Scene& scene)
{
    if (!scene.gas.upres.enabled) return 0;
    // With colliders the stage keeps their solid cells at the fine resolution too (a byte a cell).
    const size_t flags = scene.colliders.empty() ? 0 : upresGrid(scene.grid, scene.gas.upres.factor).cellCount();
    return WaveletTurbulence::estimateBytes(scene.grid, scene.gas.upres, scene.fire.enabled, scene.gas.advection,
                                            scene.time.cfl) +
           flags;
}

}  // namespace stoke
