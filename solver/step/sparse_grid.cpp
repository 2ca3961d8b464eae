#include "solver/step/sparse_grid.h"

namespace stoke {

SparseGrid::SparseGrid(const GridSpec& g, int tile)
    : mGrid(g), mCells(g.nx, g.ny, g.nz, tile),
      mFaces{TileIndex(g.nx + 1, g.ny, g.nz, tile), TileIndex(g.nx, g.ny + 1, g.nz, tile),
             TileIndex(g.nx, g.ny, g.nz + 1, tile)}
{
}

bool SparseGrid::activate(const TileMask& mask, const std::vector<TiledField*>& cellFields, TiledMac* vel)
{
    const std::vector<uint8_t>& cellBytes = mask.bytes();
    const std::vector<int32_t>& before = mCells.slots();
    bool same = before.size() == cellBytes.size();
    for (size_t n = 0; same && n < cellBytes.size(); ++n) same = (before[n] >= 0) == (cellBytes[n] != 0);
    if (same) return false;

    const TileIndex oldCells = mCells;
    mCells.activate(cellBytes);
    for (TiledField* f : cellFields) f->remap(oldCells);
    for (int a = 0; a < 3; ++a) {
        TileIndex& faces = mFaces[size_t(a)];
        std::vector<uint8_t> on(faces.latticeSize(), 0);
        for (int tk = 0; tk < faces.tiles(2); ++tk)
            for (int tj = 0; tj < faces.tiles(1); ++tj)
                for (int ti = 0; ti < faces.tiles(0); ++ti) {
                    int t[3] = {ti, tj, tk};
                    bool any = false;
                    for (int back = 0; back < 2 && !any; ++back) {
                        int c[3] = {t[0], t[1], t[2]};
                        c[a] -= back;
                        if (c[a] < 0 || c[a] >= mCells.tiles(a)) continue;
                        any = cellBytes[mCells.latticeIndex(c[0], c[1], c[2])] != 0;
                    }
                    on[faces.latticeIndex(ti, tj, tk)] = uint8_t(any);
                }
        const TileIndex oldFaces = faces;
        faces.activate(on);
        if (vel) vel->component(a).remap(oldFaces);
    }
    return true;
}

TileMask SparseGrid::mask() const
{
    TileMask m(mGrid, mCells.tile());
    for (size_t s = 0; s < mCells.slotCount(); ++s) {
        const auto& c = mCells.coords(s);
        m.setActive(c[0], c[1], c[2]);
    }
    return m;
}

void tiledCellVelocity(const SparseGrid& grid, const TiledMac& vel, TiledArray<Vec3>* out)
{
    const TileIndex& cells = grid.cells();
    out->reset(&cells, Vec3());
    const TiledField &u = vel.component(0), &v = vel.component(1), &w = vel.component(2);
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        Vec3* t = out->tile(slot);
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i)
                    t[cells.offsetInTile(i, j, k)] = Vec3(0.5f * (u.at(i, j, k) + u.at(i + 1, j, k)),
                                                          0.5f * (v.at(i, j, k) + v.at(i, j + 1, k)),
                                                          0.5f * (w.at(i, j, k) + w.at(i, j, k + 1)));
    });
}

}  // namespace stoke
