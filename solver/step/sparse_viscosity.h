// Viscous diffusion on the sparse domain (issue 15): the dense implicit solve (viscosity.h, backward
// Euler with conjugate gradients) run on the smallest box of whole tiles holding every active tile
// (tile_box.h), as the sparse projection runs the dense pressure solve. The velocity, and with
// colliders the solid cells and their face velocities, are gathered into the box, diffused there,
// and the stored faces scattered back; a stored face beside no active cell is air at rest (0).
#pragma once

#include <memory>

#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_mac.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/tile_box.h"

namespace stoke {

class ViscositySolver;

class TiledViscosity {
public:
    TiledViscosity();
    ~TiledViscosity();

    // Diffuses vel with the kinematic viscosity nu (m^2/s) over dt (s), the dense solve's tolerance
    // and iteration cap. flags and solidVelocity (null without colliders): solid cells and the
    // velocity of the faces touching them, held fixed as the dense solve holds them. Returns the CG
    // statistics of the worst component.
    SolveStats diffuse(const GridSpec& grid, const DomainBoundary& boundary, const TileIndex& cells,
                       const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity, float nu, float dt,
                       double tolerance, int maxIterations, TiledMac* vel);

    // Cells of the box the last solve ran on.
    size_t boxCells() const { return mBox.grid().cellCount(); }

private:
    TileBox mBox;
    std::unique_ptr<ViscositySolver> mSolver;
    FlagGrid mFlags;
    MacVelocity mVel, mSolid;
};

}  // namespace stoke
