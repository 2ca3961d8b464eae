// The smallest box of whole tiles holding every active tile of the sparse domain (issue 15), and the
// moves between the tiles and dense arrays over that box. The sparse projection (sparse_projection.h)
// and the sparse viscosity (sparse_viscosity.h) run the dense solvers (pressure.h, viscosity.h)
// unchanged on it: their memory and time grow with the box, not with the domain. Inside the box,
// the cells of inactive tiles are ambient air at rest (docs/scenes.md, domain.sparse).
#pragma once

#include <array>

#include "solver/core/array3.h"
#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_mac.h"

namespace stoke {

class TileBox {
public:
    // Fits the box to the active tiles of `cells` (at least one), clipped to the grid. Returns true
    // when the box changed (the first fit too): what was sized for the old box must be made again.
    bool fit(const GridSpec& grid, const TileIndex& cells);

    // The box as a grid of its own: its cells, dx and the world position of its first cell.
    const GridSpec& grid() const { return mGrid; }
    // The domain's conditions on the box's faces: a box face lying on a domain face keeps that
    // face's condition, the others are open (the active region's border, docs/scenes.md).
    DomainBoundary boundary(const DomainBoundary& domain) const;

    // Cells of active tiles fluid (solid where `flags`, null without colliders, says so), the
    // others empty (0).
    void gatherFlags(const TileIndex& cells, const TiledArray<uint8_t>* flags, FlagGrid* out) const;
    // A cell field over the box; inactive cells read its background.
    void gatherCells(const TiledField& field, Array3f* out) const;
    // Every face of the box as stored; faces of tiles not stored read 0 (air at rest), and a null
    // `vel` gives 0 everywhere (the solid velocity without colliders).
    void gatherFaces(const TiledMac* vel, MacVelocity* out) const;
    // Every stored face from the box, or 0 where no active cell is beside it: only an active cell's
    // faces belong to the simulated state, the rest is air at rest.
    void scatterFaces(const TileIndex& cells, const MacVelocity& box, TiledMac* vel) const;
    // Every active cell from the box.
    void scatterCells(const TileIndex& cells, const Array3f& box, TiledField* field) const;

private:
    GridSpec mGrid;
    std::array<int, 3> mLo{}, mHi{};  // the box in the domain's cells, [lo, hi)
    std::array<int, 3> mDomain{};     // the domain's cells
    bool mFitted = false;
};

}  // namespace stoke
