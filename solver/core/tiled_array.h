// A field stored as a pool of tiles (tile_index.h): memory grows with the active tiles, not with the
// box. Samples of inactive tiles read the background (issue 15: inactive space is ambient air at
// rest), and are never written.
#pragma once

#include <algorithm>
#include <cmath>
#include <cassert>
#include <cstring>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/parallel.h"
#include "solver/core/tile_index.h"

namespace stoke {

template <typename T>
class TiledArray {
public:
    TiledArray() = default;
    // The index must outlive the field (the sparse grid owns both).
    TiledArray(const TileIndex* index, T background) { reset(index, background); }

    void reset(const TileIndex* index, T background)
    {
        mIndex = index;
        mBackground = background;
        mValues.assign(index->slotCount() * index->valuesPerTile(), background);
    }
    // Moves the tiles both index sets share into the slots mIndex gives them now; tiles new to
    // the set start from the background. `before` is the index the values were laid out by.
    void remap(const TileIndex& before)
    {
        const TileIndex& now = *mIndex;
        const size_t v = now.valuesPerTile();
        std::vector<T> next(now.slotCount() * v);
        parallelFor(int(now.slotCount()), [&](int s) {
            const auto& c = now.coords(size_t(s));
            const int32_t old = before.slot(c[0], c[1], c[2]);
            T* dst = next.data() + size_t(s) * v;
            if (old >= 0)
                std::copy_n(mValues.data() + size_t(old) * v, v, dst);
            else
                std::fill_n(dst, v, mBackground);
        });
        mValues.swap(next);
    }

    const TileIndex& index() const { return *mIndex; }
    T background() const { return mBackground; }
    size_t tileCount() const { return mIndex->slotCount(); }
    T* tile(size_t slot) { return mValues.data() + slot * mIndex->valuesPerTile(); }
    const T* tile(size_t slot) const { return mValues.data() + slot * mIndex->valuesPerTile(); }
    std::vector<T>& values() { return mValues; }
    const std::vector<T>& values() const { return mValues; }
    void fill(T value) { std::fill(mValues.begin(), mValues.end(), value); }

    // Sample (i, j, k) (inside the lattice): the background where its tile is inactive.
    T at(int i, int j, int k) const
    {
        const int32_t s = mIndex->slotOfSample(i, j, k);
        return s < 0 ? mBackground : mValues[size_t(s) * mIndex->valuesPerTile() + mIndex->offsetInTile(i, j, k)];
    }
    // The stored sample, or null where its tile is inactive.
    T* find(int i, int j, int k)
    {
        const int32_t s = mIndex->slotOfSample(i, j, k);
        return s < 0 ? nullptr : mValues.data() + size_t(s) * mIndex->valuesPerTile() + mIndex->offsetInTile(i, j, k);
    }

    // A dense copy (tests and small grids).
    Array3<T> toDense() const
    {
        const TileIndex& x = *mIndex;
        Array3<T> out(x.samples(0), x.samples(1), x.samples(2), mBackground);
        for (int k = 0; k < x.samples(2); ++k)
            for (int j = 0; j < x.samples(1); ++j)
                for (int i = 0; i < x.samples(0); ++i) out(i, j, k) = at(i, j, k);
        return out;
    }
    // Sets the stored samples from a dense array of the lattice's shape (checkpoints, tests).
    void fromDense(const Array3<T>& a)
    {
        const TileIndex& x = *mIndex;
        const int T0 = x.tile();
        parallelFor(int(x.slotCount()), [&](int s) {
            const auto& c = x.coords(size_t(s));
            T* t = tile(size_t(s));
            for (int k = 0; k < T0; ++k)
                for (int j = 0; j < T0; ++j)
                    for (int i = 0; i < T0; ++i) {
                        const int gi = c[0] * T0 + i, gj = c[1] * T0 + j, gk = c[2] * T0 + k;
                        t[x.offsetInTile(i, j, k)] = x.inside(gi, gj, gk) ? a(gi, gj, gk) : mBackground;
                    }
        });
    }

private:
    const TileIndex* mIndex = nullptr;
    T mBackground{};
    std::vector<T> mValues;
};

using TiledField = TiledArray<float>;

// The largest |value| over the stored samples of a tiled field. A non-finite value makes it
// non-finite, unless skipNonFinite, where a chunk of samples holding one counts as 0 (the NaN scan
// after the stage names it; a reach computed from it must stay finite).
inline double maxAbs(const TiledField& f, bool skipNonFinite = false)
{
    const std::vector<float>& v = f.values();
    constexpr size_t kChunk = 65536;
    return parallelMax(int((v.size() + kChunk - 1) / kChunk), [&](int b) {
        float m = 0.f;
        for (size_t n = size_t(b) * kChunk, e = std::min(v.size(), n + kChunk); n < e; ++n)
            m = std::max(m, std::fabs(v[n]));
        return !skipNonFinite || std::isfinite(m) ? double(m) : 0.0;
    });
}

// Reads of a tiled field through a tile's window (TileWindow): what a stage working on one tile
// reads of it and its neighbours, without the index's lookup per read.
template <typename T>
struct TileReader {
    const T* data;
    T background;
    const TileWindow* window;
    TileReader(const TiledArray<T>& f, const TileWindow& w) : data(f.values().data()), background(f.background()),
                                                             window(&w)
    {
    }
    STOKE_TILE_INLINE T at(int i, int j, int k) const
    {
        const ptrdiff_t n = window->at(i, j, k);
        return n < 0 ? background : data[n];
    }
};

// Calls body(slot, i0, j0, k0, ni, nj, nk) for every active tile in parallel: (i0, j0, k0) its first
// sample, (ni, nj, nk) how many of its samples lie inside the lattice (the last tile along an
// axis may be partial). Each call may write only its own tile.
template <typename Body>
void forEachTile(const TileIndex& index, const Body& body)
{
    const int T = index.tile();
    parallelFor(int(index.slotCount()), [&](int s) {
        const auto& c = index.coords(size_t(s));
        const int i0 = c[0] * T, j0 = c[1] * T, k0 = c[2] * T;
        body(size_t(s), i0, j0, k0, std::min(T, index.samples(0) - i0), std::min(T, index.samples(1) - j0),
             std::min(T, index.samples(2) - k0));
    });
}

}  // namespace stoke
