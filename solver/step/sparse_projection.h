// The pressure projection of the sparse domain (issue 15). The boundary between active and
// inactive space is open (p = 0 in inactive cells, docs/scenes.md): gas leaves the active region
// freely. Two solvers of the same system, chosen by where the active tiles lie:
// - over the active tiles themselves (tiled_poisson.h, MGPCG on levels of tiles): memory grows
//   with the active tiles. This is the default.
// - on the smallest box of whole tiles holding every active tile (tile_box.h), with the dense
//   solver (pressure.h, MGPCG or MIC(0)-PCG) and the box's inactive cells empty (Dirichlet): its
//   vector kernels are faster a cell, but its memory is the box's. It is taken when the active
//   tiles fill more than kBoxFill of their box and the box holds at most kBoxMaxCells (about
//   4.4 GB of solver), and for a closed domain with every tile active (singular: the dense solver
//   removes its components' means). Both limits are constants, not the machine's memory, so the
//   choice, and the bytes a run writes, are the same on every machine.
// A stored face beside no active cell is air at rest (0).
#pragma once

#include <memory>

#include "solver/core/array3.h"
#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_mac.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/pressure_settings.h"
#include "solver/step/tile_box.h"
#include "solver/step/tiled_poisson.h"

namespace stoke {

class PressureSolver;

class TiledProjection {
public:
    TiledProjection();
    ~TiledProjection();

    // Projects vel over dt (s); `pressure` (kinematic, m^2/s^2) is the warm start and the result;
    // targetDivergence (1/s, fire's expansion) may be null. flags and solidVelocity (null without
    // colliders): solid cells and the velocity of the faces touching them.
    SolveStats project(const PressureSettings& settings, const GridSpec& grid, const DomainBoundary& boundary,
                       const TileIndex& cells, const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity,
                       float dt, TiledMac* vel, TiledField* pressure, const TiledField* targetDivergence);

    // Cells of the box the last solve ran on (0 when it ran over the tiles).
    size_t boxCells() const { return mOnTiles ? 0 : mBox.grid().cellCount(); }

    // The box's solver is taken when the active cells are more than this fraction of its cells.
    static constexpr double kBoxFill = 0.4;
    static constexpr size_t kBoxMaxCells = size_t(1) << 26;

private:
    TiledPoisson mTiles;
    bool mOnTiles = false;
    TileBox mBox;
    std::unique_ptr<PressureSolver> mSolver;
    FlagGrid mFlags;
    MacVelocity mVel, mSolid;
    Array3f mPressure, mTarget;
};

// max |div u - prescribed| over the active fluid cells (1/s); prescribed and flags may be null.
double maxTiledDivergence(const GridSpec& grid, const TileIndex& cells, const TiledArray<uint8_t>* flags,
                          const TiledMac& vel, const TiledField* prescribed);

// Faces touching a solid cell take the solid's velocity (the wall moves the gas beside it).
void enforceTiledSolidVelocity(const GridSpec& grid, const TiledArray<uint8_t>& flags, const TiledMac& solidVelocity,
                               TiledMac* vel);

}  // namespace stoke
