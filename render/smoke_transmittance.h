// The smoke's transmittance along a straight world ray, exp(-integral of sigma_t), by a march of
// one-voxel midpoint steps through the shading volume's extinction channel (the same sigma the
// camera rays see), clipped to the box of the volume's blocks (sigma is 0 outside). Surfaces use it
// for the smoke between them and a light, the sky, or what they reflect and refract. A plain
// value: copy it freely; the grid and the volume must outlive it.
#pragma once

#include "render/lighting.h"
#include "render/volume_grid.h"

namespace stoke {

class SmokeTransmittance {
public:
    SmokeTransmittance(const VolumeGrid& grid, const ShadingVolume& volume);

    // From world point p along unit direction dir for maxDistance metres (may be infinite).
    float along(const Vec3& p, const Vec3& dir, float maxDistance) const;

    // The march stops once the optical depth reaches this: T < 1e-4, the light is gone.
    static constexpr float kMaxOpticalDepth = 9.3f;

private:
    const VolumeGrid* mGrid;
    const ShadingVolume* mVolume;
    bool mSmoke = false;     // the volume has blocks
    Vec3 mLo, mHi;           // the density grid's index space: sigma is 0 outside
};

}  // namespace stoke
