// Viscous diffusion, implicit: (I - nu dt L) u_new = u_old per velocity component, solved with
// conjugate gradients (Stam 1999), unconditionally stable for any nu dt / dx^2.
#pragma once

#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/step/pressure.h"

namespace stoke {

// What the gas solvers ask of the viscous solve, on every backend and domain: the relative residual
// and the iteration cap.
constexpr double kViscosityTolerance = 1e-6;
constexpr int kViscosityMaxIterations = 200;

class ViscositySolver {
public:
    explicit ViscositySolver(const GridSpec& grid);
    // nu: kinematic viscosity, m^2/s. Faces whose velocity is prescribed (solid, wall, inflow) are
    // held fixed; no-slip walls hold the tangential velocity at the wall's, free-slip walls and open
    // faces use a zero-gradient condition. Returns the CG statistics of the worst component.
    SolveStats diffuse(const FlagGrid& flags, const DomainBoundary& boundary, float nu, float dt,
                       double tolerance, int maxIterations, MacVelocity* vel);

private:
    GridSpec mGrid;
    Array3f mR, mP, mAp, mRhs;
};

}  // namespace stoke
