#include "solver/step/tile_box.h"

#include <algorithm>

#include "solver/core/parallel.h"
#include "solver/step/tile_bricks.h"

namespace stoke {
namespace {

// Whether a cell (any index: outside the grid is inactive) lies in an active tile.
bool activeCell(const TileIndex& cells, int i, int j, int k)
{
    return cells.inside(i, j, k) && cells.slotOfSample(i, j, k) >= 0;
}

}  // namespace

bool TileBox::fit(const GridSpec& grid, const TileIndex& cells)
{
    std::array<int, 3> lo{grid.nx, grid.ny, grid.nz}, hi{0, 0, 0};
    const int T = cells.tile();
    for (size_t s = 0; s < cells.slotCount(); ++s)
        for (size_t a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], cells.coords(s)[a] * T);
            hi[a] = std::max(hi[a], std::min(grid.count(int(a)), (cells.coords(s)[a] + 1) * T));
        }
    GridSpec b;
    b.nx = hi[0] - lo[0];
    b.ny = hi[1] - lo[1];
    b.nz = hi[2] - lo[2];
    b.dx = grid.dx;
    b.origin = grid.origin + Vec3(float(lo[0]), float(lo[1]), float(lo[2])) * grid.dx;
    const std::array<int, 3> domain{grid.nx, grid.ny, grid.nz};
    const bool same = mFitted && lo == mLo && hi == mHi && domain == mDomain && b.dx == mGrid.dx &&
                      b.origin.x == mGrid.origin.x && b.origin.y == mGrid.origin.y && b.origin.z == mGrid.origin.z;
    mLo = lo;
    mHi = hi;
    mDomain = domain;
    mGrid = b;
    mFitted = true;
    return !same;
}

DomainBoundary TileBox::boundary(const DomainBoundary& domain) const
{
    DomainBoundary box = domain;
    for (int f = 0; f < 6; ++f) {
        const size_t axis = size_t(f / 2);
        const bool onDomain = f % 2 ? mHi[axis] == mDomain[axis] : mLo[axis] == 0;
        if (!onDomain) box.faces[size_t(f)] = FaceBoundary{BoundaryType::Open, false, Vec3()};
    }
    return box;
}

void TileBox::gatherFlags(const TileIndex& cells, const TiledArray<uint8_t>* flags, FlagGrid* out) const
{
    const GridSpec& b = mGrid;
    if (out->nx() != b.nx || out->ny() != b.ny || out->nz() != b.nz) out->resize(b.nx, b.ny, b.nz, 0);
    parallelFor(b.nz, [&](int k) {
        for (int j = 0; j < b.ny; ++j)
            for (int i = 0; i < b.nx; ++i) {
                const int gi = mLo[0] + i, gj = mLo[1] + j, gk = mLo[2] + k;
                const bool on = cells.slotOfSample(gi, gj, gk) >= 0;
                const bool solid = on && flags && isSolid(flags->at(gi, gj, gk));
                (*out)(i, j, k) = solid ? uint8_t(kCellSolid) : (on ? uint8_t(kCellFluid) : uint8_t(0));
            }
    });
}

void TileBox::gatherCells(const TiledField& field, Array3f* out) const
{
    const GridSpec& b = mGrid;
    if (out->nx() != b.nx || out->ny() != b.ny || out->nz() != b.nz) out->resize(b.nx, b.ny, b.nz, 0.f);
    gatherBrick(field, mLo, out);
}

void TileBox::gatherFaces(const TiledMac* vel, MacVelocity* out) const
{
    const GridSpec& b = mGrid;
    if (out->u.nx() != b.nx + 1 || out->u.ny() != b.ny || out->u.nz() != b.nz) out->resize(b);
    if (vel)
        gatherBrick(*vel, mLo, out);
    else
        out->fill(0.f);
}

void TileBox::scatterFaces(const TileIndex& cells, const MacVelocity& box, TiledMac* vel) const
{
    for (int a = 0; a < 3; ++a) {
        TiledField& dst = vel->component(a);
        const TileIndex& index = dst.index();
        const Array3f& c = box.component(a);
        forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
            float* t = dst.tile(slot);
            for (int k = k0; k < k0 + nk; ++k)
                for (int j = j0; j < j0 + nj; ++j)
                    for (int i = i0; i < i0 + ni; ++i) {
                        int m[3] = {i, j, k};
                        m[a] -= 1;
                        const bool beside = activeCell(cells, i, j, k) || activeCell(cells, m[0], m[1], m[2]);
                        t[index.offsetInTile(i, j, k)] = beside ? c(i - mLo[0], j - mLo[1], k - mLo[2]) : 0.f;
                    }
        });
    }
}

void TileBox::scatterCells(const TileIndex& cells, const Array3f& box, TiledField* field) const
{
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        float* t = field->tile(slot);
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i)
                    t[cells.offsetInTile(i, j, k)] = box(i - mLo[0], j - mLo[1], k - mLo[2]);
    });
}

}  // namespace stoke
