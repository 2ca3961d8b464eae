#include "solver/sim/sparse_activity.h"

#include <algorithm>
#include <cmath>

#include "solver/sim/collider.h"
#include "solver/sim/scene.h"

namespace stoke {
namespace {

// The cells whose centres a shape's bounding box covers, grown by one cell.
void shapeCells(const GridSpec& g, const Shape& shape, int lo[3], int hi[3])
{
    Vec3 a, b;
    shape.bounds(&a, &b);
    for (int c = 0; c < 3; ++c) {
        lo[c] = int(std::floor((a[c] - g.origin[c]) / g.dx)) - 1;
        hi[c] = int(std::floor((b[c] - g.origin[c]) / g.dx)) + 1;
    }
}

}  // namespace

void markSceneActivity(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame,
                       TileMask* mask)
{
    const GridSpec& g = scene.grid;
    for (const Source& s : scene.sources) {
        if (frame < s.startFrame || frame > s.endFrame) continue;
        int lo[3], hi[3];
        shapeCells(g, s.shape, lo, hi);
        mask->activateCells(lo, hi);
    }
    for (size_t c = 0; c < colliders.size(); ++c) {
        const bool emits = activeColliderEmit(scene, c, frame) != nullptr;
        if (!emits && !colliders[c]->moves()) continue;
        int lo[3], hi[3];
        colliders[c]->cellBounds(g, lo, hi);
        for (int a = 0; a < 3; ++a) {
            lo[a] -= 2;  // the emission shell and the faces a moving solid sets
            hi[a] += 2;
        }
        mask->activateCells(lo, hi);
    }
    for (int f = 0; f < 6; ++f) {
        if (scene.boundary.faces[size_t(f)].type != BoundaryType::Inflow) continue;
        const int axis = f / 2;
        int lo[3] = {0, 0, 0}, hi[3] = {g.nx - 1, g.ny - 1, g.nz - 1};
        lo[axis] = hi[axis] = f % 2 ? g.count(axis) - 1 : 0;
        mask->activateCells(lo, hi);
    }
}

TileMask activeTiles(const Scene& scene, const Array3f& density, const Array3f& temperature, const Array3f* fuel,
                     const Array3f* flame, const MacVelocity& vel,
                     const std::vector<std::unique_ptr<Collider>>& colliders, int frame)
{
    const SparseSettings& s = scene.sparse;
    TileMask mask(scene.grid, s.tile);
    markFieldActivity(s, scene.gas.ambientTemperature, density, temperature, fuel, flame, vel, &mask);
    markSceneActivity(scene, colliders, frame, &mask);
    mask.dilate(s.padding);
    return mask;
}

std::array<int, 3> activeTileBox(const TileMask& mask, const GridSpec& grid)
{
    std::array<int, 3> lo{mask.count(0), mask.count(1), mask.count(2)}, hi{0, 0, 0};
    for (int tk = 0; tk < mask.count(2); ++tk)
        for (int tj = 0; tj < mask.count(1); ++tj)
            for (int ti = 0; ti < mask.count(0); ++ti) {
                if (!mask.active(ti, tj, tk)) continue;
                const int t[3] = {ti, tj, tk};
                for (size_t a = 0; a < 3; ++a) {
                    lo[a] = std::min(lo[a], t[a]);
                    hi[a] = std::max(hi[a], t[a] + 1);
                }
            }
    std::array<int, 3> cells{0, 0, 0};
    for (size_t a = 0; a < 3; ++a)
        if (hi[a] > lo[a]) cells[a] = std::min(grid.count(int(a)), hi[a] * mask.tile()) - lo[a] * mask.tile();
    return cells;
}

}  // namespace stoke
