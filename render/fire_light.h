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
// a budget), T_k by a march through the extinction to each light (and the colliders' shadow by one
// ray per light group, below), and interpolated trilinearly into the ambient channel of the
// shading volume, so the camera rays pay nothing for it. Surfaces (the
// ground, the colliders) add sum_k I_k cos(theta_k) / r_k^2 V_k, not dimmed by the smoke (the lights
// sit in the flames, and what lies between a flame and the ground is mostly that flame) but hidden
// by the colliders: the lights fall into four groups by their side of the fire's centre (x and z),
// and one shadow ray per group, towards its centroid, gives V for all of its lights (so a log
// shadows the ground under it at four rays a point rather than one per light). A point far from a
// group (beyond kFarRadii of its radius) takes the group as one light at its centre, and a point
// that far from the whole fire takes it as one light behind one shadow ray.
#pragma once

#include <vector>

#include "render/volume_grid.h"

namespace stoke {

struct FireLight {
    Vec3 positionIndex, positionWorld;
    Vec3 intensity;  // radiant intensity (relative units): irradiance intensity / r^2 at r metres
    int group = 0;   // its shadow group
};

struct FireLights {
    static constexpr int kGroups = 4;
    std::vector<FireLight> lights;
    Vec3 groupCentre[kGroups];  // world: where each group's shadow ray aims (intensity-weighted)
    bool groupUsed[kGroups] = {false, false, false, false};
    Vec3 groupIntensity[kGroups];           // the sum of the group's lights
    float groupRadius[kGroups] = {0.f, 0.f, 0.f, 0.f};  // m: its farthest light from its centre
    std::vector<int> groupLights[kGroups];  // the group's lights, by index
    Vec3 centre, intensity;                 // the whole fire's (intensity-weighted) centre and sum
    float radius = 0.f;                     // m: its farthest light from that centre
    // Beyond this many group radii a group is lit as one light at its centre (the error of that
    // is of order (radius / distance)^2, under 3%).
    static constexpr float kFarRadii = 6.f;
    float minDistanceM = 0.f;  // distances are clamped to this

    // Whether something hides world point `to` from world point `from` (the surface's occluder).
    using Occluded = bool (*)(const void* context, const Vec3& from, const Vec3& to);
    // The fire's irradiance on a surface at world point p with unit normal n; `occluded` (may be
    // null: nothing hides the lights) is asked once per group.
    Vec3 irradiance(const Vec3& p, const Vec3& n, Occluded occluded = nullptr, const void* context = nullptr) const;
    bool empty() const { return lights.empty(); }
};

// Gathers the lights from the emission channel (3 channels: radiance per metre) of the blocks,
// scaled by `scale`; at most `maxLights` (blocks are merged 2 x 2 x 2 until they fit).
FireLights gatherFireLights(const VoxelBlocks& blocks, int emissionChannel, const VolumeGrid& grid, float scale,
                            int maxLights);

class SurfaceShader;

// Adds the lights' in-scattered radiance (isotropic phase, shadowed by the extinction in channel 0)
// to channels [channel, channel + 3) of every voxel of the blocks. `occluder` (may be null: the
// collider) hides a group's lights from a lattice point when it stands between the point and the
// group's centroid (the smoke under a log is not lit by the flames above it).
void bakeFireLight(VoxelBlocks* blocks, const FireLights& fire, const VolumeGrid& grid, int channel,
                   const SurfaceShader* occluder = nullptr);

// Lattice points x lights above this coarsen the bake's lattice (4, 8, 16, ... voxels apart).
constexpr double kFireLightPairBudget = 4e6;

}  // namespace stoke
