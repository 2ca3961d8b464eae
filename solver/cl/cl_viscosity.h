// Implicit viscous diffusion on the device (kernels/viscosity.cl), the twin of ViscositySolver
// (solver/step/viscosity.h): (I - nu dt L) u_new = u_old per velocity component, matrix-free
// conjugate gradients with the same boundary handling, the host driving the loop with double
// scalars and the dot products from ClReducer (deterministic for a given device and size).
#pragma once

#include <memory>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_reduce.h"
#include "solver/core/boundary.h"
#include "solver/step/pressure.h"

namespace stoke {

class ClViscosity {
public:
    ClViscosity(ClRuntime& rt, ClReducer& reducer, const GridSpec& grid, const DomainBoundary& boundary);

    // nu: kinematic viscosity, m^2/s; dt in s. Faces whose velocity is prescribed (solid, wall,
    // inflow) are held fixed; no-slip walls hold the tangential velocity at the wall's, free-slip
    // walls and open faces use a zero-gradient condition. Returns the CG statistics of the worst
    // component, ordered as the CPU orders them.
    SolveStats diffuse(const ClBytes& flags, float nu, float dt, double tolerance, int maxIterations,
                       ClMac* vel);

private:
    SolveStats solveComponent(int axis, const ClBytes& flags, float c, double tolerance,
                              int maxIterations, ClFloats* x);

    ClRuntime& mRt;
    ClReducer& mReducer;
    GridSpec mGrid;
    DomainBoundary mBoundary;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mDiagonal[3], mInit[3], mApply[3], mUpdate, mDirection, mClearFree;
    ClFloats mR, mP, mAp, mDiag;  // sized for the largest component; mAp holds b at the start
};

}  // namespace stoke
