// The index of a sparse domain's tile pool (issue 15; docs/scenes.md, domain.sparse): a lattice of
// cubic tiles of T = 8 or 16 samples over an nx x ny x nz lattice of samples (cells, or one
// component's faces), and for each tile its slot in the pool or -1. The active tiles take the
// slots 0, 1, ... in the lattice's own order (x fastest), so the pool's layout, and every sum
// over it, depends on the active set alone (determinism standard). OpenVDB's leaves are 8^3, so a
// tile is one leaf (T = 8) or eight (T = 16) of the cache.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

// The window's lookups sit in the innermost loops of the sparse stages; GCC will not inline them
// on its own heuristics.
#if defined(__GNUC__)
#define STOKE_TILE_INLINE inline __attribute__((always_inline))
#else
#define STOKE_TILE_INLINE inline
#endif

namespace stoke {

class TileIndex {
public:
    TileIndex() = default;
    // `tile` must be a power of two.
    TileIndex(int nx, int ny, int nz, int tile);

    int tile() const { return mTile; }
    int shift() const { return mShift; }
    int samples(int axis) const { return mSamples[size_t(axis)]; }
    int tiles(int axis) const { return mTiles[size_t(axis)]; }
    size_t latticeSize() const { return mSlot.size(); }
    size_t valuesPerTile() const { return size_t(mTile) * size_t(mTile) * size_t(mTile); }
    size_t slotCount() const { return mCoords.size(); }

    size_t latticeIndex(int ti, int tj, int tk) const
    {
        return size_t(ti) + size_t(mTiles[0]) * (size_t(tj) + size_t(mTiles[1]) * size_t(tk));
    }
    int32_t slot(int ti, int tj, int tk) const { return mSlot[latticeIndex(ti, tj, tk)]; }
    // The slot holding sample (i, j, k), which must lie inside the sample lattice.
    int32_t slotOfSample(int i, int j, int k) const
    {
        return mSlot[latticeIndex(i >> mShift, j >> mShift, k >> mShift)];
    }
    // Where sample (i, j, k) sits inside its tile: x fastest, as in the dense arrays.
    size_t offsetInTile(int i, int j, int k) const
    {
        const int m = mTile - 1;
        return size_t(i & m) + size_t(mTile) * (size_t(j & m) + size_t(mTile) * size_t(k & m));
    }
    // The tile coordinates of a slot.
    const std::array<int, 3>& coords(size_t slot) const { return mCoords[slot]; }
    bool inside(int i, int j, int k) const
    {
        return i >= 0 && j >= 0 && k >= 0 && i < mSamples[0] && j < mSamples[1] && k < mSamples[2];
    }

    // Makes the tiles whose lattice byte is non-zero the active ones (one byte a tile, lattice
    // order).
    void activate(const std::vector<uint8_t>& activeTiles);
    bool sameTiles(const TileIndex& o) const { return mSlot == o.mSlot; }
    const std::vector<int32_t>& slots() const { return mSlot; }

private:
    int mTile = 8, mShift = 3;
    std::array<int, 3> mSamples{}, mTiles{};
    std::vector<int32_t> mSlot;
    std::vector<std::array<int, 3>> mCoords;
};

// The slots of the 3 x 3 x 3 tiles around one tile of an index: what a tile's samples read while
// they are advected (a backtrace within the padding stays inside it), looked up once a tile
// instead of once a read. Reads further away take the index's own lookup.
struct TileWindow {
    const TileIndex* index = nullptr;
    int shift = 3, mask = 7;
    int t0[3] = {0, 0, 0};  // tile coordinates of the window's lowest corner
    int32_t slot[27];

    TileWindow() = default;
    TileWindow(const TileIndex& x, int ti, int tj, int tk)
        : index(&x), shift(x.shift()), mask(x.tile() - 1), t0{ti - 1, tj - 1, tk - 1}
    {
        for (int c = 0; c < 3; ++c)
            for (int b = 0; b < 3; ++b)
                for (int a = 0; a < 3; ++a) {
                    const int u = t0[0] + a, v = t0[1] + b, w = t0[2] + c;
                    const bool in = u >= 0 && v >= 0 && w >= 0 && u < x.tiles(0) && v < x.tiles(1) && w < x.tiles(2);
                    slot[a + 3 * (b + 3 * c)] = in ? x.slot(u, v, w) : -1;
                }
    }
    STOKE_TILE_INLINE int32_t slotOf(int i, int j, int k) const
    {
        const unsigned a = unsigned((i >> shift) - t0[0]), b = unsigned((j >> shift) - t0[1]),
                       c = unsigned((k >> shift) - t0[2]);
        if (a < 3u && b < 3u && c < 3u) return slot[a + 3u * (b + 3u * c)];
        return index->slotOfSample(i, j, k);
    }
    // Where sample (i, j, k) lies in its tile's values (TileIndex::offsetInTile, by shifts).
    STOKE_TILE_INLINE size_t offset(int i, int j, int k) const
    {
        return size_t(i & mask) | (size_t(j & mask) << shift) | (size_t(k & mask) << (2 * shift));
    }
    // Where sample (i, j, k) lies in the pool, or -1 in an inactive tile.
    STOKE_TILE_INLINE ptrdiff_t at(int i, int j, int k) const
    {
        const int32_t s = slotOf(i, j, k);
        return s < 0 ? -1 : (ptrdiff_t(s) << (3 * shift)) + ptrdiff_t(offset(i, j, k));
    }
};

}  // namespace stoke
