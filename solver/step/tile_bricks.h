// Bricks of the sparse domain (issue 15): the active tiles grouped into boxes of whole tiles, each
// gathered with an apron into dense arrays so that a stage written for dense arrays (the advection
// sweeps of advection.h, with their shared backtraces and vector kernels) runs on the tiles as it
// is: one implementation per stage. A brick is the part of a fixed lattice of brickTiles^3 tiles
// that holds active tiles, shrunk to their bounding box; its apron of cells reaches what the
// stage reads beyond it (inactive tiles read their background: ambient air at rest).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_mac.h"

namespace stoke {

// Cells along a brick's side before its apron: big enough that the apron is a small part of the
// box, small enough to follow the smoke's shape. The stages that run over bricks share it.
constexpr int kBrickCells = 64;

struct TileBrick {
    std::array<int, 3> t0{}, t1{};  // the tiles it owns, [t0, t1) on the face lattices' extent
    std::array<int, 3> lo{}, hi{};  // the cells of its box, [lo, hi), apron included, clipped to the grid
    GridSpec box(float dx) const;   // the box as a grid of voxel size dx (m)
};

// The bricks holding the active tiles of `cells` (and the face tiles beside them), in a fixed
// order, with `apron` cells around each.
std::vector<TileBrick> activeBricks(const GridSpec& grid, const TileIndex& cells, int brickTiles, int apron);

// out(i, j, k) = f.at(lo + (i, j, k)) over out's shape (out sized by the caller).
void gatherBrick(const TiledField& f, const std::array<int, 3>& lo, Array3f* out);
void gatherBrick(const TiledArray<uint8_t>& f, const std::array<int, 3>& lo, Array3<uint8_t>* out);
void gatherBrick(const TiledMac& vel, const std::array<int, 3>& lo, MacVelocity* out);

// The samples of every stored tile of `index` that the brick owns, from `box` (laid out from the
// box's lo) into `pool` (laid out as index's tiles).
void scatterBrick(const Array3f& box, const TileBrick& brick, const TileIndex& index, float* pool);

}  // namespace stoke
