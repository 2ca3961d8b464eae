// The liquid's pressure projection with the ghost-fluid free-surface condition (Enright, Nguyen,
// Gibou and Fedkiw 2003; Gibou, Fedkiw, Cheng and Kang 2002; Bridson, ch. 7): p = 0 on the
// surface itself, found between a liquid cell and an air neighbour from the level set as the
// fraction theta = phi_liquid / (phi_liquid - phi_air) of the way across, so the air's ghost
// pressure is (theta - 1) / theta p_liquid. That makes the surface second order where the
// voxelised (stair-step) version, p = 0 at the air cell's centre, is first order. Solved by the one
// CG loop (solver/step/conjugate_gradient.h: |b - A p|_2 <= tolerance |b|_2) with a MIC(0)
// preconditioner (Bridson, ch. 4) over the liquid cells, serially in cell order, so the same
// inputs give the same bytes.
#pragma once

#include "solver/core/array3.h"
#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/sim/scene.h"
#include "solver/step/pressure.h"

namespace stoke {

// Liquid cells: fluid and not solid; air: neither; solid: solid. phi: the liquid level set at cell
// centres (m, negative in the liquid). ghostFluid false: p = 0 at air cell centres (stair-step).
// targetDivergence (1/s, optional) as in PressureSolver::project. Faces between two air cells are
// left as they are.
SolveStats projectFreeSurface(const GridSpec& grid, const FlagGrid& flags, const Array3f& phi,
                              const DomainBoundary& boundary, const MacVelocity& solidVelocity,
                              const PressureSettings& settings, float dt, bool ghostFluid, MacVelocity* vel,
                              Array3f* pressure, const Array3f* targetDivergence = nullptr);

}  // namespace stoke
