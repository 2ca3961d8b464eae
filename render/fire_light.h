// The fire's light on its smoke and on the surfaces around it: the volume's emission gathered into a
// few hundred virtual point lights, one per occupied 8^3 block (or per cluster of blocks when there
// would be more than `max_lights`), each at its block's emission-weighted centroid with the radiant
// intensity I = sum of the emission coefficient j over the block's voxels times their volume (an
// isotropic emitter of coefficient j in a volume V has I = j V). This is Keller's instant radiosity
// ("Instant Radiosity", SIGGRAPH 1997) with the lights taken from the emitting medium, and the
// distance clamped to half a cluster so that a light does not blow up next to itself.
//
// The smoke's in-scattered fire light, (1/4 pi) sum_k I_k T_k / r_k^2 (isotropic phase), is
// computed on a lattice of every 4th voxel or coarser (so that lattice points x lights stays under
// a budget), T_k by a march through the extinction to each light, and interpolated trilinearly into
// the ambient channel of the shading volume, so the camera rays pay nothing for it. Surfaces (the
// ground, the colliders) add sum_k I_k cos(theta_k) / r_k^2, unshadowed: the lights sit in the
// flames, and what lies between a flame and the ground is mostly that flame.
#pragma once

#include <vector>

#include "render/volume_grid.h"

namespace stoke {

struct FireLight {
    Vec3 positionIndex, positionWorld;
    Vec3 intensity;  // radiant intensity (relative units): irradiance intensity / r^2 at r metres
};

struct FireLights {
    std::vector<FireLight> lights;
    float minDistanceM = 0.f;  // distances are clamped to this
    // The fire's irradiance on a surface at world point p with unit normal n (unshadowed).
    Vec3 irradiance(const Vec3& p, const Vec3& n) const;
    bool empty() const { return lights.empty(); }
};

// Gathers the lights from the emission channel (3 channels: radiance per metre) of the blocks,
// scaled by `scale`; at most `maxLights` (blocks are merged 2 x 2 x 2 until they fit).
FireLights gatherFireLights(const VoxelBlocks& blocks, int emissionChannel, const VolumeGrid& grid, float scale,
                            int maxLights);

// Adds the lights' in-scattered radiance (isotropic phase, shadowed by the extinction in channel 0)
// to channels [channel, channel + 3) of every voxel of the blocks.
void bakeFireLight(VoxelBlocks* blocks, const FireLights& fire, const VolumeGrid& grid, int channel);

// Lattice points x lights above this coarsen the bake's lattice (4, 8, 16, ... voxels apart).
constexpr double kFireLightPairBudget = 4e6;

}  // namespace stoke
