// The FLIP liquid on an OpenCL device: solver/liquid/liquid_solver.h's step with the particles and
// every grid field on the device (kernels/particle_bins.cl, flip.cl, liquid_surface.cl). Each
// substep: the sources' particles; the particles sorted by cell and splatted to the faces (a
// gather, so no atomics on floats); the liquid cells; the velocity extrapolated into the air;
// gravity; the level set from the particles and the volume control; the ghost-fluid projection
// (ClPressure with the air cells Dirichlet and the ghost terms of ClGhostFluid); the extrapolation
// again; grid-to-particle (FLIP or APIC); the RK2 advance with walls, open faces and static
// colliders; the reseeding. What comes back per substep: a few counts, the liquid volume, the
// pressure solve's scalars, and the cell flags (one byte a cell), from which the host rebuilds the
// multigrid levels as it does for moving colliders. The particles, the velocity and the surface
// are read back when a frame asks for them.
//
// The particles are kept sorted by cell and then id, not in the CPU's id order: every per-particle
// result is the CPU's formula, and the ids the seeding, emission and reseeding hand out are the
// CPU's, so the two backends' particles are compared by id (tests/test_opencl_liquid.cpp).
// Colliders: moving ones are posed and voxelised on the host each substep, as for smoke. Primitive
// colliders (sphere, box, capsule), static or keyframed, push particles out by their exact
// distance, as on the CPU (their shape and pose go to the device). Mesh colliders, static or
// skinned, go as their distance sampled at cell centres, which the push-out interpolates: near
// them the backends agree to that sampling's accuracy, not to rounding.
#pragma once

#include <memory>
#include <vector>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_liquid_particles.h"
#include "solver/cl/cl_pressure.h"
#include "solver/cl/cl_reduce.h"
#include "solver/core/cell_flags.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/liquid/liquid_stages.h"
#include "solver/liquid/whitewater.h"
#include "solver/sim/collider.h"
#include "solver/sim/gas_solver.h"

namespace stoke {

class ClLiquidSolver final : public GasSolver, private LiquidStageOps {
public:
    // Throws ClError without a device, SimulationError for a scene it cannot run (named).
    explicit ClLiquidSolver(const Scene& scene, int deviceIndex = 0);
    ~ClLiquidSolver();

    const char* backend() const override { return "opencl"; }
    const Scene& scene() const override { return mScene; }
    bool burns() const override { return false; }
    float speedBound(int frame) const override;
    SubstepReport step(float dt, double timeEnd, int frame) override;
    double maxDivergence() const override;
    double totalDensity() const override { return 0.0; }
    double totalFuel() const override { return 0.0; }
    const MacVelocity& velocity() const override;
    const Array3f& density() const override { return mEmpty; }
    const Array3f& temperature() const override { return mEmpty; }
    const Array3f& pressure() const override;
    const Array3f& fuel() const override { return mEmpty; }
    const Array3f& flame() const override { return mEmpty; }
    const EmberSystem* embers() const override { return nullptr; }
    const std::vector<std::unique_ptr<Collider>>& colliders() const override { return mColliders; }
    uint64_t stepIndex() const override { return mStep; }
    size_t peakDeviceBytes() const override { return mRt->peakBufferBytes(); }
    size_t deviceParticleBytes() const override { return mParticles->particleBytes(); }
    size_t deviceParticleCapacity() const override { return mParticles->capacity(); }
    void restore(const SolverState& state, const EmberSystem* embers) override;
    void writeExtra(std::ostream& os) const override;
    void readExtra(std::istream& is, const std::string& path) override;

    // The device particles read back (in the device's order: by cell, then id).
    const LiquidParticles* liquidParticles() const override;
    const Array3f& liquidSurface() const override;
    double liquidVolume() const override;
    const FlagGrid& flags() const { return mFlags; }
    const Whitewater* whitewater() const override { return mWhitewater.get(); }
    ClRuntime& runtime() { return *mRt; }

private:
    // The liquid stages (solver/liquid/liquid_stages.h).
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
    void reseed(const StepContext& ctx) override;
    // On the host, from the device's velocity, flags and level set read back (the same algorithm as
    // the CPU's, solver/liquid/whitewater.h).
    void whitewater(const StepContext& ctx) override;
    void finishStage() override;
    void checkWrites(int frame, StageId stage, unsigned writes) const override;
    void emitSources(int frame);
    void extrapolateFaces(ClMac* vel);
    double buildSurface();
    void invalidateHost();
    // The primitives' poses and the mesh colliders' distance at cell centres, uploaded.
    void uploadColliders();

    Scene mScene;
    std::unique_ptr<ClRuntime> mRt;
    std::unique_ptr<ClReducer> mReducer;
    std::vector<std::unique_ptr<Collider>> mColliders;
    FlagGrid mFlags;  // the host's mirror of mFlagsDev, read back each substep
    MacVelocity mHostSolid;
    ClBytes mFlagsDev, mKnown;  // mKnown: the extrapolation's layer marks, one byte a face
    ClMac mSolid, mVel, mVelBefore, mScratch, mFaceScale;
    ClFloats mPressure, mPhi, mPhi2, mHeaviside, mExtraDiagonal, mTarget;
    mutable ClFloats mSpeed;  // |v| per particle, for speedBound
    ClBuffer<uint32_t> mWant, mRank;
    mutable ClBuffer<uint32_t> mFirst;
    std::vector<ClBytes> mSourceShapes;
    ClBytes mColliderShapes, mColliderPoses;
    int mColliderCount = 0;
    bool mCollidersMove = false, mSampledColliders = false;
    Array3f mHostColliderPhi;
    ClFloats mColliderPhi;
    int mOpenFaces = 0;
    std::unique_ptr<ClLiquidParticles> mParticles;
    std::unique_ptr<ClPressure> mPressureSolver;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mP2g[3], mExtrapolateInit[3], mExtrapolateLayer[3], mGhostFaces[3];
    cl::Kernel mP2gNormalise, mMarkLiquid, mAddConstant, mGridToParticles, mAdvect, mEmitVelocity, mEmitCells,
        mEmitParticles, mReseedCells, mReseedParticles, mSurfaceGather, mSurfaceSmooth, mSurfaceFinish, mGhostCells;
    mutable cl::Kernel mParticleSpeed, mInvalid;
    bool mBinsValid = false;
    uint32_t mNextId = 0;
    uint64_t mStep = 0;
    double mVolumePerParticle = 0.0;
    uint64_t mVolumeParticles = 0;
    float mVolumeDivergence = 0.f;
    mutable LiquidParticles mHostParticles;
    mutable MacVelocity mHostVel;
    mutable Array3f mHostPressure, mSurface, mHostTarget;
    mutable bool mHostParticlesValid = false, mHostVelValid = false, mHostPressureValid = false, mSurfaceValid = false;
    Array3f mEmpty;
    std::unique_ptr<Whitewater> mWhitewater;  // null without liquid.whitewater
    Array3f mHostPhi;                          // the level set read back for it
};

}  // namespace stoke
