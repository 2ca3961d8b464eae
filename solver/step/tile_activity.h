// The sparse domain's tiles and which of them are active (issue 15; docs/scenes.md, domain.sparse):
// the grid is cut into cubic tiles of `tile` cells (the last tile along an axis may be partial). A
// tile is active when a cell of it holds density, fuel or flame above the threshold, a temperature
// further than threshold_temperature from ambient, or a face speed above threshold_speed, or when
// a source, an emitting or moving collider or an inflow face touches it (the scene's part,
// solver/sim/sparse_activity.h); then every tile within `padding` tiles of an active one is
// switched on too, so that nothing moving at the CFL limit leaves the active region within a
// substep (sparsePaddingCovers).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/tiled_mac.h"
#include "solver/step/sparse_settings.h"

namespace stoke {

// The tile lattice of a grid and one byte a tile (1 active), x fastest.
class TileMask {
public:
    TileMask() = default;
    TileMask(const GridSpec& grid, int tile);

    int tile() const { return mTile; }
    int count(int axis) const { return mCount[axis]; }
    size_t tileCount() const { return mActive.size(); }
    size_t index(int ti, int tj, int tk) const
    {
        return size_t(ti) + size_t(mCount[0]) * (size_t(tj) + size_t(mCount[1]) * size_t(tk));
    }
    bool active(int ti, int tj, int tk) const { return mActive[index(ti, tj, tk)] != 0; }
    void setActive(int ti, int tj, int tk) { mActive[index(ti, tj, tk)] = 1; }
    // Every tile holding a cell of the box [lo, hi] (cell indices, inclusive, clamped to the grid).
    void activateCells(const int lo[3], const int hi[3]);
    size_t activeCount() const;
    // Active tiles over all tiles.
    double activeFraction() const { return tileCount() ? double(activeCount()) / double(tileCount()) : 0.0; }
    // Every tile within `padding` tiles (along each axis) of an active one becomes active.
    void dilate(int padding);
    const std::vector<uint8_t>& bytes() const { return mActive; }

private:
    int mTile = 8;
    int mCount[3] = {0, 0, 0};
    int mCells[3] = {0, 0, 0};
    std::vector<uint8_t> mActive;
};

// What the fields make active, before the scene's sources and colliders and before the padding.
// fuel and flame may be null (no fire). Deterministic for any thread count.
void markFieldActivity(const SparseSettings& s, float ambientK, const Array3f& density, const Array3f& temperatureK,
                       const Array3f* fuel, const Array3f* flame, const MacVelocity& vel, TileMask* mask);

// The same over the sparse domain's stored tiles (inactive ones hold ambient air at rest, which
// no threshold >= 0 makes active).
void markTiledActivity(const SparseSettings& s, float ambientK, const TiledField& density,
                       const TiledField& temperatureK, const TiledField* fuel, const TiledField* flame,
                       const TiledMac& vel, TileMask* mask);

// The activity rule of one cell: its scalars and the six faces around it.
inline bool cellIsActive(const SparseSettings& s, float ambientK, float density, float temperatureK, float fuel,
                         float flame, const float faces[6])
{
    bool on = density > s.threshold || std::fabs(temperatureK - ambientK) > s.thresholdTemperatureK ||
              fuel > s.threshold || flame > s.threshold;
    for (int f = 0; f < 6; ++f) on = on || std::fabs(faces[f]) > s.thresholdSpeed;
    return on;
}

// Whether `padding` tiles of `tile` cells hold what a substep can carry: the CFL planner moves
// nothing further than cfl cells a substep, and the advection stencils read one cell beyond
// their backtrace (two for MacCormack's backward pass), so padding * tile >= ceil(cfl) + 2.
bool sparsePaddingCovers(int tile, int padding, float cfl);

}  // namespace stoke
