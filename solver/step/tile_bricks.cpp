#include "solver/step/tile_bricks.h"

#include <algorithm>

#include "solver/core/parallel.h"

namespace stoke {

GridSpec TileBrick::box(float dx) const
{
    GridSpec g;
    g.nx = hi[0] - lo[0];
    g.ny = hi[1] - lo[1];
    g.nz = hi[2] - lo[2];
    g.dx = dx;
    return g;
}

std::vector<TileBrick> activeBricks(const GridSpec& g, const TileIndex& cells, int brickTiles, int apron)
{
    const int T = cells.tile();
    // The face lattices reach one tile further than the cells' where nx is a multiple of the tile.
    std::array<int, 3> extent;
    for (int a = 0; a < 3; ++a) extent[size_t(a)] = (g.count(a) + 1 + T - 1) / T;
    std::array<int, 3> bricks;
    for (int a = 0; a < 3; ++a) bricks[size_t(a)] = (extent[size_t(a)] + brickTiles - 1) / brickTiles;
    const size_t count = size_t(bricks[0]) * size_t(bricks[1]) * size_t(bricks[2]);
    // The bounding box of what each brick owns: its active cell tiles and the face tiles one tile
    // above them (a face tile is stored beside an active cell tile on either side).
    std::vector<std::array<int, 6>> bound(count, {1 << 30, 1 << 30, 1 << 30, -1, -1, -1});
    auto own = [&](int ti, int tj, int tk) {
        const int t[3] = {ti, tj, tk};
        size_t b = 0;
        for (int a = 2; a >= 0; --a) b = b * size_t(bricks[size_t(a)]) + size_t(t[a] / brickTiles);
        for (int a = 0; a < 3; ++a) {
            bound[b][size_t(a)] = std::min(bound[b][size_t(a)], t[a]);
            bound[b][size_t(a) + 3] = std::max(bound[b][size_t(a) + 3], t[a]);
        }
    };
    for (size_t s = 0; s < cells.slotCount(); ++s) {
        const auto& c = cells.coords(s);
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const int t[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
                    if (t[0] < extent[0] && t[1] < extent[1] && t[2] < extent[2]) own(t[0], t[1], t[2]);
                }
    }
    std::vector<TileBrick> out;
    for (size_t b = 0; b < count; ++b) {
        if (bound[b][3] < 0) continue;
        // The tiles it owns: the brick's lattice cell clipped to the bounding box.
        TileBrick k;
        for (int a = 0; a < 3; ++a) {
            k.t0[size_t(a)] = bound[b][size_t(a)];
            k.t1[size_t(a)] = bound[b][size_t(a) + 3] + 1;
            // Cells [t0 T - 1, t1 T): every face sample of the owned face tiles has its two cells.
            k.lo[size_t(a)] = std::max(0, k.t0[size_t(a)] * T - 1 - apron);
            k.hi[size_t(a)] = std::min(g.count(a), k.t1[size_t(a)] * T + apron);
        }
        out.push_back(k);
    }
    return out;
}

namespace {

// Copies the samples [lo, lo + shape) of a tiled field into a dense array, a tile row at a time.
template <typename T0>
void gatherSamples(const TiledArray<T0>& f, const std::array<int, 3>& lo, Array3<T0>* out)
{
    const TileIndex& x = f.index();
    const int T = x.tile(), s = x.shift();
    const int nx = out->nx(), ny = out->ny(), nz = out->nz();
    parallelFor(nz, [&](int k) {
        const int gk = lo[2] + k;
        for (int j = 0; j < ny; ++j) {
            const int gj = lo[1] + j;
            T0* row = out->data() + out->index(0, j, k);
            for (int i = 0; i < nx;) {
                const int gi = lo[0] + i;
                const int run = std::min(nx - i, T - (gi & (T - 1)));
                const bool in = gi < x.samples(0) && gj < x.samples(1) && gk < x.samples(2);
                const int32_t slot = in ? x.slot(gi >> s, gj >> s, gk >> s) : -1;
                if (slot < 0) {
                    std::fill_n(row + i, run, f.background());
                } else {
                    const T0* t = f.tile(size_t(slot)) + x.offsetInTile(gi, gj, gk);
                    std::copy_n(t, run, row + i);
                }
                i += run;
            }
        }
    });
}

}  // namespace

void gatherBrick(const TiledField& f, const std::array<int, 3>& lo, Array3f* out) { gatherSamples(f, lo, out); }
void gatherBrick(const TiledArray<uint8_t>& f, const std::array<int, 3>& lo, Array3<uint8_t>* out)
{
    gatherSamples(f, lo, out);
}

void gatherBrick(const TiledMac& vel, const std::array<int, 3>& lo, MacVelocity* out)
{
    for (int a = 0; a < 3; ++a) gatherSamples(vel.component(a), lo, &out->component(a));
}

void scatterBrick(const Array3f& box, const TileBrick& b, const TileIndex& index, float* pool)
{
    const int T = index.tile();
    const size_t per = index.valuesPerTile();
    std::vector<int32_t> slots;
    std::vector<std::array<int, 3>> coords;
    for (int tk = b.t0[2]; tk < std::min(b.t1[2], index.tiles(2)); ++tk)
        for (int tj = b.t0[1]; tj < std::min(b.t1[1], index.tiles(1)); ++tj)
            for (int ti = b.t0[0]; ti < std::min(b.t1[0], index.tiles(0)); ++ti) {
                const int32_t s = index.slot(ti, tj, tk);
                if (s < 0) continue;
                slots.push_back(s);
                coords.push_back({ti, tj, tk});
            }
    parallelFor(int(slots.size()), [&](int n) {
        const auto& c = coords[size_t(n)];
        float* t = pool + size_t(slots[size_t(n)]) * per;
        const int i0 = c[0] * T, j0 = c[1] * T, k0 = c[2] * T;
        const int ni = std::min(T, index.samples(0) - i0), nj = std::min(T, index.samples(1) - j0),
                  nk = std::min(T, index.samples(2) - k0);
        for (int k = 0; k < nk; ++k)
            for (int j = 0; j < nj; ++j)
                std::copy_n(&box(i0 - b.lo[0], j0 + j - b.lo[1], k0 + k - b.lo[2]), ni,
                            t + index.offsetInTile(0, j, k));
    });
}

}  // namespace stoke
