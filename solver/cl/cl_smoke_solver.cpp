// The device smoke and fire solver: the operations of the gas stage list (solver/sim/gas_stages.h)
// as kernels; the stage runner drains the queue after each (finishStage) so its time is its own.
#include "solver/cl/cl_smoke_solver.h"
#include "solver/cl/cl_backend.h"
#include "solver/cl/cl_liquid_solver.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/core/volume_integral.h"
#include "solver/sim/collider.h"
#include "solver/step/viscosity.h"

namespace stoke {
namespace {

}  // namespace

ClSmokeSolver::ClSmokeSolver(const Scene& scene, int deviceIndex) : mScene(scene)
{
    if (scene.liquid.enabled)
        throw SimulationError("ClSmokeSolver runs gas scenes; \"" + scene.path + "\" is a liquid (ClLiquidSolver)");
    const GridSpec& g = scene.grid;
    mRt = std::make_unique<ClRuntime>(deviceIndex);
    try {
        mReducer = std::make_unique<ClReducer>(*mRt);
        mColliders = makeColliders(scene);
        for (const auto& c : mColliders) mCollidersMove = mCollidersMove || c->moves();
        voxelizeColliders(g, mColliders, &mFlags, &mHostSolid);
        const size_t n = g.cellCount();
        // The host views come first: on a CPU device each buffer is made over its view, so that
        // the field is held once (ClRuntime::sharesHostMemory).
        mHostVel.resize(g);
        mHostDensity.resize(g.nx, g.ny, g.nz);
        mHostTemperature.resize(g.nx, g.ny, g.nz);
        mHostPressure.resize(g.nx, g.ny, g.nz);
        mFlagsDev = ClBytes(*mRt, n, mFlags.data());
        mFlagsDev.upload(*mRt, mFlags.data());
        // Solids that never move have no velocity to keep: a placeholder, and no host copy.
        bool solidsRest = !mCollidersMove;
        for (const Array3f* c : {&mHostSolid.u, &mHostSolid.v, &mHostSolid.w})
            for (size_t f = 0; f < c->size() && solidsRest; ++f) solidsRest = (*c)[f] == 0.f;
        if (solidsRest) {
            mSolid = ClMac::atRest(*mRt);
            mHostSolid = MacVelocity();
        } else {
            mSolid = ClMac(*mRt, g, &mHostSolid);
            mSolid.upload(*mRt, mHostSolid);
        }
        mDeviceColliders = std::make_unique<ClColliders>(*mRt, g);
        mVel = ClMac(*mRt, g, &mHostVel);
        for (int a = 0; a < 3; ++a) mVel.component(a).fill(*mRt, 0.f);
        mDensity = ClFloats(*mRt, n, mHostDensity.data());
        mTemperature = ClFloats(*mRt, n, mHostTemperature.data());
        mPressure = ClFloats(*mRt, n, mHostPressure.data());
        mDensity.fill(*mRt, 0.f);
        mTemperature.fill(*mRt, scene.gas.ambientTemperature);
        mPressure.fill(*mRt, 0.f);
        mSources = std::make_unique<ClSources>(*mRt, g);
        // One scratch pool for the stages' temporaries: advection's backtrace fields, the forces'
        // vorticity and the projection's CG vectors are never live at once.
        mScratch = std::make_unique<ClScratch>(
            *mRt, std::max({faceCount(g, 0), faceCount(g, 1), faceCount(g, 2)}));
        mAdvection = std::make_unique<ClAdvection>(*mRt, g, mScratch.get());
        mForces = std::make_unique<ClForces>(*mRt, g, mScratch.get());
        if (scene.gas.viscosity > 0.f) mViscosity = std::make_unique<ClViscosity>(*mRt, *mReducer, g, scene.boundary);
        mPressureSolver = std::make_unique<ClPressure>(*mRt, *mReducer, g, mFlags, scene.boundary, mScratch.get());
        if (burns()) {
            mHostFuel.resize(g.nx, g.ny, g.nz);
            mHostFlame.resize(g.nx, g.ny, g.nz);
            mHostBurned.resize(g.nx, g.ny, g.nz);
            mFuel = ClFloats(*mRt, n, mHostFuel.data());
            mFlame = ClFloats(*mRt, n, mHostFlame.data());
            mBurned = ClFloats(*mRt, n, mHostBurned.data());
            for (ClFloats* f : {&mFuel, &mFlame, &mBurned}) f->fill(*mRt, 0.f);
            mCombustion = std::make_unique<ClCombustion>(*mRt, *mReducer, g);
            if (scene.fire.embers.enabled) {
                mEmbers = std::make_unique<EmberSystem>(g, scene.fire.embers);
                mDevEmbers = std::make_unique<ClEmbers>(*mRt, g, scene.fire.embers);
            }
        }
        if (scene.gas.upres.enabled) {
            mUpres = std::make_unique<GasUpres>(scene, mColliders);
            mUpresVel.resize(g);
        }
        mPressureSolver->enforceBoundary(mFlagsDev, mSolid, &mVel);
        mRt->finish();
    } catch (const cl::Error& e) {
        rethrowClError(e, "setting up the solver for \"" + scene.path + "\"");
    }
}

ClSmokeSolver::~ClSmokeSolver() = default;

const MacVelocity& ClSmokeSolver::velocity() const
{
    mVel.download(*mRt, &mHostVel);
    return mHostVel;
}
const Array3f& ClSmokeSolver::density() const
{
    mDensity.download(*mRt, mHostDensity.data());
    return mHostDensity;
}
const Array3f& ClSmokeSolver::temperature() const
{
    mTemperature.download(*mRt, mHostTemperature.data());
    return mHostTemperature;
}
const Array3f& ClSmokeSolver::pressure() const
{
    mPressure.download(*mRt, mHostPressure.data());
    return mHostPressure;
}
const Array3f& ClSmokeSolver::fuel() const
{
    if (burns()) mFuel.download(*mRt, mHostFuel.data());
    return mHostFuel;
}
const Array3f& ClSmokeSolver::flame() const
{
    if (burns()) mFlame.download(*mRt, mHostFlame.data());
    return mHostFlame;
}
void ClSmokeSolver::restore(const SolverState& st, const EmberSystem* embers)
{
    if (bool(embers) != bool(mEmbers)) throw std::invalid_argument("restore: embers given to a scene without them");
    const GridSpec& g = mScene.grid;
    auto fits = [&](const Array3f& a, int ex, int ey, int ez) {
        return a.nx() == g.nx + ex && a.ny() == g.ny + ey && a.nz() == g.nz + ez;
    };
    if (!fits(st.velocity.u, 1, 0, 0) || !fits(st.velocity.v, 0, 1, 0) || !fits(st.velocity.w, 0, 0, 1) ||
        !fits(st.density, 0, 0, 0) || !fits(st.temperature, 0, 0, 0) || !fits(st.pressure, 0, 0, 0))
        throw std::invalid_argument("restore: the state's grid does not match the solver's");
    if (burns() && (!fits(st.fuel, 0, 0, 0) || !fits(st.flame, 0, 0, 0)))
        throw std::invalid_argument("restore: the state's fuel or flame does not match the grid");
    if (burns()) {
        setFuel(st.fuel);
        setFlame(st.flame);
    }
    if (embers) mDevEmbers->upload(*embers);
    setVelocity(st.velocity);
    setDensity(st.density);
    setTemperature(st.temperature);
    setPressure(st.pressure);
    mStepIndex = st.stepIndex;
}

const EmberSystem* ClSmokeSolver::embers() const
{
    if (!mDevEmbers) return nullptr;
    mDevEmbers->download(mEmbers.get());
    return mEmbers.get();
}

void ClSmokeSolver::setVelocity(const MacVelocity& v) { mVel.upload(*mRt, v); }
void ClSmokeSolver::setDensity(const Array3f& a) { mDensity.upload(*mRt, a.data()); }
void ClSmokeSolver::setTemperature(const Array3f& a) { mTemperature.upload(*mRt, a.data()); }
void ClSmokeSolver::setPressure(const Array3f& a) { mPressure.upload(*mRt, a.data()); }
void ClSmokeSolver::setFuel(const Array3f& a) { mFuel.upload(*mRt, a.data()); }
void ClSmokeSolver::setFlame(const Array3f& a) { mFlame.upload(*mRt, a.data()); }

float ClSmokeSolver::speedBound(int frame) const
{
    const std::array<double, 3> m = mReducer->maxAbs3(mVel.u, mVel.v, mVel.w);
    return gasSpeedBound(mScene, mColliders, frame, m[0], m[1], m[2]);
}

void ClSmokeSolver::updateColliders(double t0, double t1)
{
    // Posing rewrites the host flags and solid velocities, which on a CPU device are the
    // buffers' own memory: nothing queued may still read them.
    mRt->finish();
    mDeviceColliders->pose(mColliders, t1, t1 - t0, &mFlags, &mHostSolid, &mFlagsDev, &mSolid);
    mPressureSolver->setFlags(mFlags);
    mDeviceColliders->clearSolids(mFlagsDev, mScene.gas.ambientTemperature, &mDensity, &mTemperature,
                                  burns() ? &mFuel : nullptr, burns() ? &mFlame : nullptr);
    // Faces on the solid move with it, so that advection near the wall sees the wall's motion.
    mPressureSolver->enforceBoundary(mFlagsDev, mSolid, &mVel);
}

void ClSmokeSolver::checkWrites(int frame, StageId stage, unsigned writes) const
{
    if ((writes & kWritesUpres) && mUpres) mUpres->checkWrites(frame);
    const GridSpec& g = mScene.grid;
    const ClFloats* buffers[kGasFieldCount] = {&mVel.u,       &mVel.v,    &mVel.w, &mDensity,
                                               &mTemperature, &mPressure, &mFuel,  &mFlame};
    // One fused scan of every field the stage wrote; the first field in gasField() order that
    // holds a bad sample is reported.
    std::vector<int> scanned;
    std::vector<ClReducer::Scan> scans;
    for (int f = 0; f < kGasFieldCount; ++f) {
        if (!scansGasField(f, writes, burns())) continue;
        scanned.push_back(f);
        scans.push_back({buffers[f], buffers[f]->count(), gasField(f).lowest});
    }
    const std::vector<size_t> first = mReducer->firstInvalid(scans);
    for (size_t s = 0; s < scanned.size(); ++s) {
        const int f = scanned[s];
        const size_t bad = first[s];
        if (bad == std::numeric_limits<size_t>::max()) continue;
        const int nx = g.nx + (f == kFieldVelX), ny = g.ny + (f == kFieldVelY);
        float v = 0.f;
        mRt->queue().enqueueReadBuffer(buffers[f]->get(), CL_TRUE, bad * sizeof(float), sizeof(float), &v);
        throw SimulationError(invalidSampleMessage(frame, stage, gasField(f).name, v, int(bad % size_t(nx)),
                                                   int((bad / size_t(nx)) % size_t(ny)),
                                                   int(bad / (size_t(nx) * size_t(ny)))));
    }
}

SubstepReport ClSmokeSolver::step(float dt, double timeEnd, int frame)
{
    SubstepReport report;
    try {
        report = runGasStep(mScene, static_cast<GasStageOps&>(*this), dt, timeEnd, frame);
    } catch (const cl::Error& e) {
        rethrowClError(e, "frame " + std::to_string(frame) + " of \"" + mScene.path + "\"");
    }
    ++mStepIndex;
    return report;
}

void ClSmokeSolver::finishStage() { mRt->finish(); }

void ClSmokeSolver::sources(const StepContext& c)
{
    if (mCollidersMove) updateColliders(c.timeEnd - double(c.dt), c.timeEnd);
    ClFloats* fuel = burns() ? &mFuel : nullptr;
    mSources->apply(mScene, c.frame, c.timeEnd, c.dt, &mDensity, &mTemperature, fuel, &mVel);
    mDeviceColliders->emit(mScene, mColliders, c.frame, c.dt, &mDensity, &mTemperature, fuel);
}

void ClSmokeSolver::advect(const StepContext& c)
{
    const GasSettings& gas = mScene.gas;
    // The up-res stage after this one carries the fine fields through the velocity this stage
    // advects with: read back into a copy of its own before it changes (the host mirror mHostVel
    // is, on a CPU device, the device buffer's own pages, which the advection overwrites).
    if (mUpres) mVel.download(*mRt, &mUpresVel);
    if (burns())
        mAdvection->advectScalars(gas.advection, mVel, c.dt, {&mDensity, &mTemperature, &mFuel, &mFlame});
    else
        mAdvection->advectScalars(gas.advection, mVel, c.dt, {&mDensity, &mTemperature});
    mAdvection->advectVelocity(gas.advection, c.dt, &mVel);
    mAdvection->dissipate(mFlagsDev, std::exp(-gas.dissipationDensity * c.dt),
                          std::exp(-gas.dissipationTemperature * c.dt), gas.ambientTemperature, &mDensity,
                          &mTemperature, burns() ? &mFuel : nullptr, burns() ? &mFlame : nullptr);
}

void ClSmokeSolver::combust(const StepContext& c)
{
    const FireSettings& fire = mScene.fire;
    c.report->combustion =
        mCombustion->burn(fire, mFlagsDev, c.dt, &mFuel, &mFlame, &mDensity, &mTemperature, &mBurned);
    mCombustion->cool(fire, mScene.gas.ambientTemperature, c.dt, &mTemperature);
    // Embers are born where fuel burned this substep, at the gas's temperature there.
    if (mDevEmbers) mDevEmbers->emit(mBurned, mTemperature, mVel, mStepIndex);
}

void ClSmokeSolver::forces(const StepContext& c)
{
    const GasSettings& gas = mScene.gas;
    mForces->addBuoyancy(mFlagsDev, mDensity, mTemperature, gas.ambientTemperature, gas.buoyancyDensity,
                         gas.buoyancyTemperature, up(), c.dt, &mVel);
    const float flameBoost = burns() ? mScene.fire.flameVorticity : 0.f;
    if (gas.vorticity > 0.f || flameBoost > 0.f)
        mForces->confineVorticity(mFlagsDev, gas.vorticity, c.dt, &mVel, flameBoost > 0.f ? &mFlame : nullptr,
                                  flameBoost);
}

void ClSmokeSolver::diffuse(const StepContext& c)
{
    // Prescribed faces are set first, since the solve holds them fixed.
    mPressureSolver->enforceBoundary(mFlagsDev, mSolid, &mVel);
    c.report->viscosity = mViscosity->diffuse(mFlagsDev, mScene.gas.viscosity, c.dt, kViscosityTolerance,
                                              kViscosityMaxIterations, &mVel);
}

void ClSmokeSolver::project(const StepContext& c)
{
    const bool expands = burns() && mScene.fire.expansion > 0.f;
    if (expands) mCombustion->expansionDivergence(mScene.fire, c.dt, &mBurned);
    c.report->pressure = mPressureSolver->project(mScene.pressure, mFlagsDev, mSolid, c.dt, &mVel, &mPressure,
                                                  expands ? &mBurned : nullptr);
}

void ClSmokeSolver::moveEmbers(const StepContext& c)
{
    mDevEmbers->advance(mVel, mScene.gas.ambientTemperature, up(), c.dt);
    c.report->particles = mDevEmbers->size();
}

void ClSmokeSolver::upres(const StepContext& c)
{
    // The velocity as the advection stage copied it before advecting, the coarse total by a
    // device reduction: no field read back besides the velocity.
    const double dx = double(mScene.grid.dx);
    mUpres->step(mScene, mColliders, mUpresVel, mReducer->sum(mDensity, mDensity.count()) * dx * dx * dx, c);
}

void ClSmokeSolver::writeExtra(std::ostream& os) const
{
    if (mUpres) mUpres->write(os);
}

void ClSmokeSolver::readExtra(std::istream& is, const std::string& path)
{
    if (mUpres) mUpres->read(is, path);
}

double ClSmokeSolver::maxDivergence() const
{
    velocity();
    const bool expands = burns() && mScene.fire.expansion > 0.f;
    // With expansion, what is left after the prescribed divergence (as SmokeSolver::maxDivergence).
    if (expands) mBurned.download(*mRt, mHostBurned.data());
    return stoke::maxDivergence(mScene.grid, mFlags, mHostVel, expands ? &mHostBurned : nullptr);
}

double ClSmokeSolver::totalDensity() const { return volumeIntegral(mScene.grid, density()); }
double ClSmokeSolver::totalFuel() const { return burns() ? volumeIntegral(mScene.grid, fuel()) : 0.0; }

}  // namespace stoke

namespace stoke {

std::unique_ptr<GasSolver> makeClGasSolver(const Scene& scene, int deviceIndex)
{
    if (scene.liquid.enabled) return std::make_unique<ClLiquidSolver>(scene, deviceIndex);
    if (scene.sparse.enabled)
        throw std::invalid_argument(scene.path +
                                    ": domain.sparse: the sparse domain runs on the cpu backend only so far; use "
                                    "--backend cpu, or set domain.sparse.enabled to false for opencl");
    return std::make_unique<ClSmokeSolver>(scene, deviceIndex);
}

}  // namespace stoke
