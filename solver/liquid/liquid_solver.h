// The FLIP liquid (Zhu and Bridson 2005; Bridson, "Fluid Simulation for Computer Graphics", ch. 7):
// particles carry the liquid and its velocity; each substep they are splatted to the MAC grid,
// cells holding particles are liquid and the rest air (p = 0) or solid (colliders), gravity is
// added, the grid is projected divergence-free with the ghost-fluid free-surface condition
// (solver/step/ghost_fluid.h) by the gas's PressureSolver (pressure.solver: MGPCG or MIC(0) PCG),
// the velocity is extrapolated into the air, the particles take the grid's change (FLIP blended with PIC) and
// move through the new velocity with RK2, pushed back out of solids and walls. It runs behind
// the same GasSolver interface as smoke, so the frame loop, caches, checkpoints and stats are
// shared; the gas fields are empty.
#pragma once

#include <memory>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/mac_grid.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/liquid/particle_bins.h"
#include "solver/liquid/liquid_stages.h"
#include "solver/liquid/whitewater.h"
#include "solver/sim/collider.h"
#include "solver/sim/gas_solver.h"
#include "solver/step/pressure.h"

namespace stoke {

// What both backends' liquid steps share.
constexpr int kLiquidExtrapolationLayers = 4;  // a substep moves the liquid at most cfl cells
// Volume control (Kim, Liu, Llamas, Jiao, Rossignac 2007): a drift of the measured volume `now`
// (m^3) from the target, volumePerParticle times `particles`, is taken back over this many seconds
// by a divergence (1/s, returned) prescribed in every liquid cell. The first call, with
// volumePerParticle still 0, sets it from `now`.
constexpr double kLiquidVolumeResponseSeconds = 0.025;
inline float volumeControlDivergence(double now, uint64_t particles, double* volumePerParticle)
{
    if (*volumePerParticle == 0.0) *volumePerParticle = now / double(particles);
    const double want = *volumePerParticle * double(particles);
    return want > 0.0 ? float(-(now - want) / want / kLiquidVolumeResponseSeconds) : 0.f;
}
// The liquid's speed bound (m/s) for `frame` from its fastest particle (m/s): also the active
// sources' speed, the moving colliders' term, and the speed gravity adds over a substep.
float liquidSpeedBound(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders,
                       double fastestParticle, int frame);

class LiquidSolver : public GasSolver, private LiquidStageOps {
public:
    // Seeds the scene's liquid regions (about particles_per_cell a cell, jittered, seeded).
    explicit LiquidSolver(const Scene& scene);

    const char* backend() const override { return "cpu"; }
    const Scene& scene() const override { return mScene; }
    bool burns() const override { return false; }
    float speedBound(int frame) const override;
    SubstepReport step(float dt, double timeEnd, int frame) override;
    double maxDivergence() const override;
    double totalDensity() const override { return 0.0; }
    double totalFuel() const override { return 0.0; }
    const MacVelocity& velocity() const override { return mVel; }
    const Array3f& density() const override { return mEmpty; }
    const Array3f& temperature() const override { return mEmpty; }
    const Array3f& pressure() const override { return mPressure; }
    const Array3f& fuel() const override { return mEmpty; }
    const Array3f& flame() const override { return mEmpty; }
    const EmberSystem* embers() const override { return nullptr; }
    const std::vector<std::unique_ptr<Collider>>& colliders() const override { return mColliders; }
    uint64_t stepIndex() const override { return mStep; }
    void restore(const SolverState& state, const EmberSystem* embers) override;
    void writeExtra(std::ostream& os) const override;
    void readExtra(std::istream& is, const std::string& path) override;

    const LiquidParticles* liquidParticles() const override { return &mParticles; }
    // The surface level set (m, negative inside, band 3 cells), built from the particles now.
    const Array3f& liquidSurface() const override;
    double liquidVolume() const override;
    const FlagGrid& flags() const { return mFlags; }
    const Whitewater* whitewater() const override { return mWhitewater.get(); }

private:
    // The liquid stages (liquid_stages.h).
    void sources(const StepContext& ctx) override;
    void p2g(const StepContext& ctx) override;
    void classify(const StepContext& ctx) override;
    void extrapolate(const StepContext& ctx) override;
    void gravity(const StepContext& ctx) override;
    void surface(const StepContext& ctx) override;
    void project(const StepContext& ctx) override;
    void extrapolateProjected(const StepContext& ctx) override;
    void g2p(const StepContext& ctx) override;
    void advectParticles(const StepContext& ctx) override;
    // Keeps each cell's particle count within [ppc / 2, 2 ppc] in the liquid's interior.
    void reseed(const StepContext& ctx) override;
    void whitewater(const StepContext& ctx) override;
    void checkWrites(int frame, StageId stage, unsigned writes) const override;
    void emitSources(int frame);

    Scene mScene;
    std::vector<std::unique_ptr<Collider>> mColliders;
    bool mCollidersMove = false;
    LiquidParticles mParticles;
    uint32_t mNextId = 0;
    MacVelocity mVel, mVelBefore, mSolidVelocity, mWeights;
    Array3f mPressure, mEmpty;
    PressureSolver mPressureSolver;
    ParticleBins mBins;  // built by p2g, read by classify and surface (the particles do not move between)
    FlagGrid mFlags;
    uint64_t mStep = 0;
    mutable Array3f mSurface;
    mutable bool mSurfaceValid = false;
    // Volume control (Kim, Liu, Llamas, Jiao, Rossignac 2007): the level set's volume per particle
    // at the start is kept; each substep measures the drift and the projection makes the liquid
    // cells converge or diverge by it over kLiquidVolumeResponseSeconds.
    double mVolumePerParticle = 0.0;  // m^3, from the seeded state
    uint64_t mVolumeParticles = 0;    // particles the target volume counts: seeded and emitted, less those gone out
    float mVolumeDivergence = 0.f;   // 1/s, prescribed in every liquid cell this substep
    Array3f mTargetDivergence;
    Array3f mPhi;  // the level set the pressure solve places the surface by
    std::unique_ptr<Whitewater> mWhitewater;  // null without liquid.whitewater
};

}  // namespace stoke
