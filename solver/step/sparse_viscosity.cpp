#include "solver/step/sparse_viscosity.h"

#include "solver/step/pressure.h"
#include "solver/step/viscosity.h"

namespace stoke {

TiledViscosity::TiledViscosity() = default;
TiledViscosity::~TiledViscosity() = default;

SolveStats TiledViscosity::diffuse(const GridSpec& grid, const DomainBoundary& boundary, const TileIndex& cells,
                                   const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity, float nu, float dt,
                                   double tolerance, int maxIterations, TiledMac* vel)
{
    SolveStats none;
    none.converged = true;
    if (cells.slotCount() == 0) return none;
    // The dense solver's scratch is sized for its box: it is made again only when the box changes.
    if (mBox.fit(grid, cells) || !mSolver) mSolver = std::make_unique<ViscositySolver>(mBox.grid());
    // The box's faces that are no domain face are open, as for the projection. The dense solve
    // gives an open face a zero normal gradient (the link beyond it dropped): no viscous stress
    // acts across the cut, so the solve neither adds momentum there nor takes any away. The
    // padding keeps the speed at the box's edge below threshold_speed, so what a dense run would
    // diffuse into the still air beyond is of that order. A no-slip wall at rest instead would
    // drag the gas along the cut and hold the normal faces on it, which belong to active cells.
    // Inside the box an inactive cell is empty, not solid, so its faces are unknowns starting as
    // stored (0 where no tile holds them): momentum spreads into that still air as in a dense run,
    // and the scatter sets those faces back to rest.
    const DomainBoundary box = mBox.boundary(boundary);
    mBox.gatherFlags(cells, flags, &mFlags);
    mBox.gatherFaces(vel, &mVel);
    mBox.gatherFaces(solidVelocity, &mSolid);
    // Prescribed faces (solids, walls, inflows) are set first, since the solve holds them fixed.
    enforceBoundaryVelocity(mFlags, box, mSolid, &mVel);
    const SolveStats stats = mSolver->diffuse(mFlags, box, nu, dt, tolerance, maxIterations, &mVel);
    mBox.scatterFaces(cells, mVel, vel);
    return stats;
}

}  // namespace stoke
