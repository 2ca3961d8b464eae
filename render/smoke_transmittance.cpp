// The smoke's transmittance along a ray (see smoke_transmittance.h).
#include "render/smoke_transmittance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/ray_box.h"

namespace stoke {

SmokeTransmittance::SmokeTransmittance(const VolumeGrid& grid, const ShadingVolume& volume)
    : mGrid(&grid), mVolume(&volume)
{
    const VoxelBlocks& b = volume.blocks;
    mSmoke = b.blockCount() > 0;
    for (int a = 0; a < 3; ++a) {
        // sigma is 0 beyond one voxel outside the blocks' table (trilinear support).
        mLo[a] = float(b.blockMin[size_t(a)] * VoxelBlocks::kDim - 1);
        mHi[a] = float((b.blockMin[size_t(a)] + b.blockDims[size_t(a)]) * VoxelBlocks::kDim);
    }
}

float SmokeTransmittance::along(const Vec3& p, const Vec3& dir, float maxDistance) const
{
    if (!mSmoke) return 1.f;
    const Vec3 raw = mGrid->worldToIndexDirection(dir);
    const float perMetre = length(raw);
    const Vec3 o = mGrid->worldToIndex(p), d = raw / perMetre;
    double t0 = 0.0;
    double t1 = std::isinf(maxDistance) ? std::numeric_limits<double>::infinity() : double(maxDistance) * perMetre;
    if (!clipToBox(o, d, mLo, mHi, &t0, &t1) || t1 <= t0) return 1.f;
    const int steps = std::max(1, int(std::ceil(t1 - t0)));
    const double h = (t1 - t0) / double(steps);
    const float hMetres = float(h / double(perMetre));
    float tau = 0.f;
    for (int s = 0; s < steps && tau < kMaxOpticalDepth; ++s)
        tau += mVolume->blocks.sample1(o + d * float(t0 + (double(s) + 0.5) * h), ShadingVolume::kSigma) * hMetres;
    return std::exp(-tau);
}

}  // namespace stoke
