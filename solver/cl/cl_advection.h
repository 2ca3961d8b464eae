// Advection on the device (kernels/advection.cl): semi-Lagrangian with an RK2 backtrace and
// MacCormack with its clamp, for cell-centred scalars and the MAC velocity, giving the bits of
// stoke::Advector (solver/step/advection.h) sample for sample. Scalars advected together share one
// backtrace per pass, as on the CPU; MacCormack's forward pass keeps each field's bounds.
#pragma once

#include <memory>
#include <vector>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_scratch.h"
#include "solver/sim/scene.h"

namespace stoke {

class ClAdvection {
public:
    static constexpr int kGroup = 4;  // scalars per launch (kernels/advection.cl)

    // With `scratch`, its backtrace fields are the pool's slots 0 to 11 (free between advect
    // calls for other stages to borrow); without, its own.
    ClAdvection(ClRuntime& rt, const GridSpec& grid, ClScratch* scratch = nullptr);

    // Each field carried along vel for dt seconds, in place; any number of distinct fields.
    void advectScalars(AdvectionScheme scheme, const ClMac& vel, float dt, const std::vector<ClFloats*>& fields);
    // dst = src carried along vel (dst must not be src; tests).
    void advectScalar(AdvectionScheme scheme, const ClMac& vel, float dt, const ClFloats& src, ClFloats* dst);
    // dst = vel carried along itself. dst must not be vel.
    void advectVelocity(AdvectionScheme scheme, const ClMac& vel, float dt, ClMac* dst);
    // vel carried along itself, in place: the new components go to three of the scalars' scratch
    // fields, then back, so the solver keeps no second velocity.
    void advectVelocity(AdvectionScheme scheme, float dt, ClMac* vel);
    // Dissipation over dt and the inside of solids cleared (SmokeSolver::step's pass after
    // advection); fuel and flame (both or neither) are cleared in solids.
    void dissipate(const ClBytes& flags, float keepDensity, float keepHeat, float ambientK, ClFloats* density,
                   ClFloats* temperature, ClFloats* fuel = nullptr, ClFloats* flame = nullptr);

private:
    ClRuntime& mRt;
    GridSpec mGrid;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mSl[3], mFwd[3], mMc[3];  // face components
    cl::Kernel mSlCells, mFwdCells, mMcCells, mDissipate;
    // MacCormack's forward values and bounds per group slot, each of the largest component's size.
    ClFloats mForward[kGroup], mLow[kGroup], mHigh[kGroup];
    ClScratch* mScratch = nullptr;
    size_t mLargest = 0;  // samples of the largest velocity component: each scratch field's size
    // The low and high bounds of the first `count` scalars of a group, borrowed on first use.
    void groupFields(int count);
    // The velocity's components advected into dst[axis].
    void advectComponents(AdvectionScheme scheme, const ClMac& vel, float dt, const cl::Buffer* dst[3]);
};

}  // namespace stoke
