#include "solver/core/tile_index.h"

#include <stdexcept>

namespace stoke {

TileIndex::TileIndex(int nx, int ny, int nz, int tile) : mTile(tile)
{
    if (tile < 1 || (tile & (tile - 1)) != 0) throw std::invalid_argument("TileIndex: the tile must be a power of 2");
    mShift = 0;
    while ((1 << mShift) < tile) ++mShift;
    mSamples = {nx, ny, nz};
    for (size_t a = 0; a < 3; ++a) mTiles[a] = (mSamples[a] + tile - 1) / tile;
    mSlot.assign(size_t(mTiles[0]) * size_t(mTiles[1]) * size_t(mTiles[2]), -1);
}

void TileIndex::activate(const std::vector<uint8_t>& active)
{
    if (active.size() != mSlot.size()) throw std::invalid_argument("TileIndex: the mask has the wrong tile count");
    mCoords.clear();
    size_t n = 0;
    for (int tk = 0; tk < mTiles[2]; ++tk)
        for (int tj = 0; tj < mTiles[1]; ++tj)
            for (int ti = 0; ti < mTiles[0]; ++ti, ++n) {
                if (active[n]) {
                    mSlot[n] = int32_t(mCoords.size());
                    mCoords.push_back({ti, tj, tk});
                } else {
                    mSlot[n] = -1;
                }
            }
}

}  // namespace stoke
