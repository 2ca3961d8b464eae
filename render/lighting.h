// The shading volume of a frame: per-voxel channels that the raymarcher interpolates instead of
// tracing shadow rays. Each light's transmittance is baked once per frame, the "transmittance
// map" of Wrenninge, "Production Volume Rendering" (2012), ch. 10: a directional light by one sweep
// of slices across the grid from the light's side (each voxel takes the transmittance where its
// ray to the light crosses the previous slice, bilinearly, times that segment's attenuation), a
// point light by a ray march from every voxel. The sky's in-scattering is baked the same way along
// the six axes, each carrying the environment's radiance from that direction.
#pragma once

#include <vector>

#include "render/fire_light.h"
#include "render/render_settings.h"
#include "render/volume_grid.h"

namespace stoke {

struct ShadingLight {
    enum class Kind { Directional, Point };
    Kind kind = Kind::Directional;
    Vec3 radiance;        // color * intensity
    Vec3 travelWorld;     // directional: the unit direction the light travels
    Vec3 positionWorld;   // point
    Vec3 positionIndex;   // point
    int channel = -1;     // the channel holding this light's transmittance
};

struct ShadingVolume {
    VoxelBlocks blocks;
    static constexpr int kSigma = 0;  // extinction sigma_t, 1/m
    int emissionChannel = -1;         // 3 channels: emitted radiance per metre (linear Rec.709), or -1
    // 3 channels: the sky's radiance times its transmittance, plus the fire's in-scattered light
    // (render/fire_light.h), or -1
    int ambientChannel = -1;
    std::vector<ShadingLight> lights;
    Vec3 albedo;
    float anisotropy = 0.f;
    // Motion blur: the velocity (voxels per second, 3 channels) on the same blocks; 0 channels when
    // the frame is not blurred.
    VoxelBlocks velocity;
    bool blurred() const { return velocity.channels == 3; }
    // The emission's virtual lights, for the surfaces' shading (empty without fire light).
    FireLights fire;
};

// Builds every channel of the frame's volume. `skyUp` orients the sky gradient (world space).
// fireLightLater: gather the fire's lights but leave their bake into the smoke to the caller
// (bakeFireLight with the frame's collider as the occluder, once it is loaded).
ShadingVolume buildShadingVolume(const VolumeGrid& grid, const RenderSettings& settings, const Vec3& skyUp,
                                 bool fireLightLater = false);

// The transmittance of a directional light (index-space unit vector `toLight` pointing at it) into
// channel `channel` of every voxel of the blocks, from the extinction in channel 0 (1/m).
void bakeDirectionalTransmittance(VoxelBlocks* blocks, const Vec3& toLight, double voxelSizeM, int channel);

// The same for a point light at index-space position `lightIndex`, by a ray march of `stepVoxels`.
void bakePointTransmittance(VoxelBlocks* blocks, const Vec3& lightIndex, double voxelSizeM, float stepVoxels,
                            int channel);

}  // namespace stoke
