// The sparse domain's layout (issue 15): the tile index of the cells and of each velocity
// component's faces, and a MAC velocity stored in tiles. A face tile along an axis is stored when a
// cell tile beside it is: every face of an active cell is stored, the upper face of a tile's last
// cell in the next face tile (u has nx + 1 samples in x). Inactive space is air at rest: its
// faces read 0.
#pragma once

#include <array>

#include "solver/core/grid_spec.h"
#include "solver/core/tile_index.h"
#include "solver/core/tiled_array.h"
#include "solver/core/tiled_mac.h"
#include "solver/core/vec3.h"
#include "solver/step/tile_activity.h"

namespace stoke {

class SparseGrid {
public:
    SparseGrid(const GridSpec& grid, int tile);

    const GridSpec& grid() const { return mGrid; }
    int tile() const { return mCells.tile(); }
    const TileIndex& cells() const { return mCells; }
    const TileIndex& faces(int axis) const { return mFaces[size_t(axis)]; }
    size_t activeCells() const { return mCells.slotCount() * mCells.valuesPerTile(); }

    // Makes `mask`'s tiles the active ones; the fields laid out by the old sets are remapped (new
    // tiles start from their backgrounds). Returns false, touching nothing, when the set is the same.
    bool activate(const TileMask& mask, const std::vector<TiledField*>& cellFields, TiledMac* vel);

    // The cell mask the current set stands for.
    TileMask mask() const;

private:
    GridSpec mGrid;
    TileIndex mCells;
    std::array<TileIndex, 3> mFaces;
};

// Cell-centred velocities (the mean of each cell's two faces along each axis) over the active cell
// tiles: what the cache's `vel` grid holds.
void tiledCellVelocity(const SparseGrid& grid, const TiledMac& vel, TiledArray<Vec3>* out);

}  // namespace stoke
