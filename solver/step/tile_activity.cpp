#include "solver/step/tile_activity.h"

#include <algorithm>
#include <cmath>

#include "solver/core/parallel.h"

namespace stoke {

TileMask::TileMask(const GridSpec& g, int tile) : mTile(tile)
{
    const int cells[3] = {g.nx, g.ny, g.nz};
    for (int a = 0; a < 3; ++a) {
        mCells[a] = cells[a];
        mCount[a] = (cells[a] + tile - 1) / tile;
    }
    mActive.assign(size_t(mCount[0]) * size_t(mCount[1]) * size_t(mCount[2]), 0);
}

void TileMask::activateCells(const int lo[3], const int hi[3])
{
    int t0[3], t1[3];
    for (int a = 0; a < 3; ++a) {
        const int l = std::max(lo[a], 0), h = std::min(hi[a], mCells[a] - 1);
        if (l > h) return;
        t0[a] = l / mTile;
        t1[a] = h / mTile;
    }
    for (int tk = t0[2]; tk <= t1[2]; ++tk)
        for (int tj = t0[1]; tj <= t1[1]; ++tj)
            for (int ti = t0[0]; ti <= t1[0]; ++ti) setActive(ti, tj, tk);
}

size_t TileMask::activeCount() const
{
    size_t n = 0;
    for (uint8_t a : mActive) n += a;
    return n;
}

void TileMask::dilate(int padding)
{
    if (padding <= 0) return;
    // Separable: a box dilation is three one-axis passes.
    for (int axis = 0; axis < 3; ++axis) {
        const std::vector<uint8_t> before = mActive;
        const int n = mCount[axis];
        for (int tk = 0; tk < mCount[2]; ++tk)
            for (int tj = 0; tj < mCount[1]; ++tj)
                for (int ti = 0; ti < mCount[0]; ++ti) {
                    int t[3] = {ti, tj, tk};
                    const int c = t[axis];
                    uint8_t on = 0;
                    for (int o = std::max(0, c - padding); o <= std::min(n - 1, c + padding) && !on; ++o) {
                        t[axis] = o;
                        on = before[index(t[0], t[1], t[2])];
                    }
                    mActive[index(ti, tj, tk)] = on;
                }
    }
}

void markFieldActivity(const SparseSettings& s, float ambientK, const Array3f& density, const Array3f& temperature,
                       const Array3f* fuel, const Array3f* flame, const MacVelocity& vel, TileMask* mask)
{
    const int nx = density.nx(), ny = density.ny(), nz = density.nz();
    const int T = mask->tile();
    // One tile row (tj, tk) per task: each task writes only its own tiles.
    const int rowsY = mask->count(1), rowsZ = mask->count(2);
    parallelFor(rowsY * rowsZ, [&](int row) {
        const int tj = row % rowsY, tk = row / rowsY;
        for (int ti = 0; ti < mask->count(0); ++ti) {
            bool on = false;
            for (int k = tk * T; k < std::min(nz, (tk + 1) * T) && !on; ++k)
                for (int j = tj * T; j < std::min(ny, (tj + 1) * T) && !on; ++j)
                    for (int i = ti * T; i < std::min(nx, (ti + 1) * T) && !on; ++i) {
                        const size_t n = density.index(i, j, k);
                        const float faces[6] = {vel.u(i, j, k), vel.u(i + 1, j, k), vel.v(i, j, k),
                                                vel.v(i, j + 1, k), vel.w(i, j, k), vel.w(i, j, k + 1)};
                        on = cellIsActive(s, ambientK, density[n], temperature[n], fuel ? (*fuel)[n] : 0.f,
                                          flame ? (*flame)[n] : 0.f, faces);
                    }
            if (on) mask->setActive(ti, tj, tk);
        }
    });
}

void markTiledActivity(const SparseSettings& s, float ambientK, const TiledField& density,
                       const TiledField& temperature, const TiledField* fuel, const TiledField* flame,
                       const TiledMac& vel, TileMask* mask)
{
    const TileIndex& cells = density.index();
    const TiledField &u = vel.component(0), &v = vel.component(1), &w = vel.component(2);
    std::vector<uint8_t> on(cells.slotCount(), 0);
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const float* d = density.tile(slot);
        const float* t = temperature.tile(slot);
        const float* f = fuel ? fuel->tile(slot) : nullptr;
        const float* fl = flame ? flame->tile(slot) : nullptr;
        const auto& tc = cells.coords(slot);
        // The faces through their own tiles' windows: one lookup a tile, not one a read.
        const TileWindow wu(u.index(), tc[0], tc[1], tc[2]), wv(v.index(), tc[0], tc[1], tc[2]),
            ww(w.index(), tc[0], tc[1], tc[2]);
        const TileReader<float> ru(u, wu), rv(v, wv), rw(w, ww);
        bool any = false;
        for (int k = k0; k < k0 + nk && !any; ++k)
            for (int j = j0; j < j0 + nj && !any; ++j)
                for (int i = i0; i < i0 + ni && !any; ++i) {
                    const size_t n = cells.offsetInTile(i, j, k);
                    const float faces[6] = {ru.at(i, j, k), ru.at(i + 1, j, k), rv.at(i, j, k),
                                            rv.at(i, j + 1, k), rw.at(i, j, k), rw.at(i, j, k + 1)};
                    any = cellIsActive(s, ambientK, d[n], t[n], f ? f[n] : 0.f, fl ? fl[n] : 0.f, faces);
                }
        on[slot] = uint8_t(any);
    });
    for (size_t slot = 0; slot < on.size(); ++slot)
        if (on[slot]) mask->setActive(cells.coords(slot)[0], cells.coords(slot)[1], cells.coords(slot)[2]);
}

bool sparsePaddingCovers(int tile, int padding, float cfl)
{
    return double(padding) * double(tile) >= std::ceil(double(cfl)) + 2.0;
}

}  // namespace stoke
