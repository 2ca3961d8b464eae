// The gas solver on an OpenCL device: the public interface of stoke::SmokeSolver
// (solver/sim/smoke_solver.h) with every stage of the step run by kernels (sources, advection,
// forces, pressure projection and the boundary conditions). The fields stay on the device; the
// accessors read them back when asked, the set* functions upload.
// Fire: combustion, cooling, the expansion divergence, fuel and flame advection and the flame's
// confinement boost run on the device. Embers are device particles (cl_embers.h): emitted from the
// burned field and advanced on the device, read into a host EmberSystem only when embers() is
// asked (per frame). Moving colliders (keyframed or skinned) are posed and voxelised on the host
// each substep and their flags and face velocities uploaded; emitting colliders' shell weights are
// computed on the host and added on the device (cl_colliders.h). Viscosity (gas.viscosity > 0) is
// the implicit CG solve of cl_viscosity.h.
#pragma once

#include <memory>
#include <vector>

#include "solver/cl/cl_advection.h"
#include "solver/cl/cl_colliders.h"
#include "solver/cl/cl_combustion.h"
#include "solver/cl/cl_embers.h"
#include "solver/cl/cl_forces.h"
#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_pressure.h"
#include "solver/cl/cl_reduce.h"
#include "solver/cl/cl_sources.h"
#include "solver/cl/cl_viscosity.h"
#include "solver/sim/collider.h"
#include "solver/sim/embers.h"
#include "solver/sim/gas_stages.h"
#include "solver/sim/smoke_solver.h"

namespace stoke {

class ClSmokeSolver final : public GasSolver, private GasStageOps {
public:
    // On device `deviceIndex` (listOpenClDevices() order). Throws ClError without a device, and
    // SimulationError for a scene the OpenCL backend cannot run yet.
    explicit ClSmokeSolver(const Scene& scene, int deviceIndex = 0);
    ~ClSmokeSolver();

    const GridSpec& grid() const { return mScene.grid; }
    const Scene& scene() const override { return mScene; }
    const FlagGrid& flags() const { return mFlags; }
    bool burns() const override { return mScene.fire.enabled; }
    const char* backend() const override { return "opencl"; }
    ClRuntime& runtime() { return *mRt; }

    // Readback (blocking) into host mirrors.
    const MacVelocity& velocity() const override;
    const Array3f& density() const override;
    const Array3f& temperature() const override;
    const Array3f& pressure() const override;
    const Array3f& fuel() const override;
    const Array3f& flame() const override;
    // The device particles, read back into a host mirror (its droppedCount() is not carried: see
    // emberDroppedCount()).
    const EmberSystem* embers() const override;
    const std::vector<std::unique_ptr<Collider>>& colliders() const override { return mColliders; }
    const GasUpres* upres() const override { return mUpres.get(); }
    void writeExtra(std::ostream& os) const override;
    void readExtra(std::istream& is, const std::string& path) override;
    uint64_t emberDroppedCount() const { return mDevEmbers ? mDevEmbers->droppedCount() : 0; }
    uint64_t stepIndex() const override { return mStepIndex; }
    size_t peakDeviceBytes() const override { return mRt->peakBufferBytes(); }
    void restore(const SolverState& state, const EmberSystem* embers) override;
    // Upload a state (tests and checkpoints).
    void setVelocity(const MacVelocity& v);
    void setDensity(const Array3f& a);
    void setTemperature(const Array3f& a);
    void setPressure(const Array3f& a);
    void setFuel(const Array3f& a);
    void setFlame(const Array3f& a);

    float speedBound(int frame) const override;
    SubstepReport step(float dt, double timeEnd, int frame) override;
    double maxDivergence() const override;
    double totalDensity() const override;
    double totalFuel() const override;

private:
    // The gas stages (solver/sim/gas_stages.h).
    void sources(const StepContext& ctx) override;
    void advect(const StepContext& ctx) override;
    void combust(const StepContext& ctx) override;
    void forces(const StepContext& ctx) override;
    void diffuse(const StepContext& ctx) override;
    void project(const StepContext& ctx) override;
    void moveEmbers(const StepContext& ctx) override;
    void upres(const StepContext& ctx) override;
    void finishStage() override;
    void checkWrites(int frame, StageId stage, unsigned writes) const override;
    Vec3 up() const { return -normalize(mScene.gravity); }
    // SmokeSolver::updateColliders on the device: the colliders posed at t1, the flags and solid
    // face velocities re-voxelised and uploaded, the pressure solve's topology rebuilt if they
    // changed, nothing left inside the solid, wall faces at the solid's velocity.
    void updateColliders(double t0Seconds, double t1Seconds);

    Scene mScene;
    std::unique_ptr<ClRuntime> mRt;
    std::unique_ptr<ClReducer> mReducer;
    std::vector<std::unique_ptr<Collider>> mColliders;
    bool mCollidersMove = false;  // any keyframed or clipped collider: re-voxelised every substep
    FlagGrid mFlags;              // host mirrors of mFlagsDev and mSolid, rewritten in place
    MacVelocity mHostSolid;
    ClBytes mFlagsDev;
    ClMac mSolid, mVel;
    ClFloats mDensity, mTemperature, mPressure;
    ClFloats mFuel, mFlame, mBurned;  // fire only
    std::unique_ptr<ClScratch> mScratch;  // lent to advection, forces and the projection in turn
    std::unique_ptr<ClSources> mSources;
    std::unique_ptr<ClColliders> mDeviceColliders;
    std::unique_ptr<ClAdvection> mAdvection;
    std::unique_ptr<ClForces> mForces;
    std::unique_ptr<ClViscosity> mViscosity;  // only when the scene has viscosity
    std::unique_ptr<ClPressure> mPressureSolver;
    std::unique_ptr<ClCombustion> mCombustion;
    std::unique_ptr<ClEmbers> mDevEmbers;
    std::unique_ptr<EmberSystem> mEmbers;  // host mirror of mDevEmbers
    // gas.upres, on the host from the read-back velocity (the CPU's code: its fine fields have
    // the CPU's bits wherever the coarse velocity has them).
    std::unique_ptr<GasUpres> mUpres;
    MacVelocity mUpresVel;  // the velocity the advection carried the fields through (up-res only)
    mutable MacVelocity mHostVel;
    mutable Array3f mHostDensity, mHostTemperature, mHostPressure, mHostFuel, mHostFlame, mHostBurned;
    Array3f mEmpty;
    uint64_t mStepIndex = 0;
};

}  // namespace stoke
