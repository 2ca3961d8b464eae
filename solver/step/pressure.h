// Pressure projection: makes a MAC velocity field divergence-free, honouring solid cells (colliders),
// walls (u.n = u_wall.n, moving walls included), open faces (p = 0 outside) and inflow faces.
// Two solvers for the Poisson system: PCG with a MIC(0) preconditioner (Bridson, ch. 5) and
// geometric-multigrid-preconditioned CG (McAdams, Sifakis and Teran 2010).
#pragma once

#include <memory>

#include "solver/core/array3.h"
#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/pressure_settings.h"

namespace stoke {

class PressureSolver {
public:
    explicit PressureSolver(const GridSpec& grid);
    ~PressureSolver();
    PressureSolver(const PressureSolver&) = delete;
    PressureSolver& operator=(const PressureSolver&) = delete;

    // Projects `vel` over a time step dt (s). Faces between a fluid cell and a solid cell take the
    // solid's velocity from `solidVelocity` (same layout as vel); domain faces that are walls or
    // inflows take their prescribed normal velocity from `boundary`. On return `pressure` (cell
    // centred, kinematic pressure in m^2/s^2, i.e. p / rho) holds the solution, which also serves
    // as the next call's initial guess.
    // With `targetDivergence` (cell centred, 1/s; fire's expansion of burning gas) the projected
    // field has that divergence instead of none.
    // Cells that are neither fluid nor solid are air, p = 0 at their centres; with `liquidPhi`
    // (the liquid's level set at cell centres, m, negative inside) p = 0 lies on the surface
    // instead, placed between a fluid cell and an air neighbour by the ghost-fluid rule of
    // ghost_fluid.h (second order at the surface where the plain rule is first order). Faces
    // between two air cells are left as they are.
    SolveStats project(const PressureSettings& settings, const FlagGrid& flags,
                       const DomainBoundary& boundary, const MacVelocity& solidVelocity, float dt,
                       MacVelocity* vel, Array3f* pressure,
                       const Array3f* targetDivergence = nullptr, const Array3f* liquidPhi = nullptr);

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

// Sets every prescribed face: faces touching a solid cell to the solid's velocity, wall and inflow
// faces of the domain to their velocity's normal component. Projection calls it; advection-time
// code may call it too.
void enforceBoundaryVelocity(const FlagGrid& flags, const DomainBoundary& boundary,
                             const MacVelocity& solidVelocity, MacVelocity* vel);

// Divergence of vel in fluid cells (1/s), 0 in solid cells.
void computeDivergence(const GridSpec& grid, const FlagGrid& flags, const MacVelocity& vel,
                       Array3f* divergence);

// max |div u - prescribed| over fluid cells, 1/s; `prescribed` (cell centred, 1/s; fire's
// expansion, as project() takes it) is 0 where null.
double maxDivergence(const GridSpec& grid, const FlagGrid& flags, const MacVelocity& vel,
                     const Array3f* prescribed = nullptr);

}  // namespace stoke
