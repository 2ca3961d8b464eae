// The volume integrator: emission-absorption with single scattering along camera rays (the
// volume rendering equation as in Fong et al., "Production Volume Rendering", SIGGRAPH 2017
// course, and pbrt-v4's VolPathIntegrator without the multiple bounces). Rays are marched in the
// density grid's index space at a fixed step with one random offset per ray (jittered, so no
// banding), only through the spans of occupied blocks (VolumeGrid::SpanMarcher), and stop when
// the transmittance is negligible. Each step integrates its segment exactly for constant
// coefficients: transmittance exp(-sigma dt), sources weighted by (1 - exp(-sigma dt)) / sigma.
// Lights reach a sample through their baked transmittance (lighting.h) and the Henyey-Greenstein
// phase function. Tiles render in parallel; every pixel draws from its own seeded stream, so the
// image does not depend on the thread count.
#pragma once

#include <functional>

#include "render/camera.h"
#include "render/film.h"
#include "render/lighting.h"
#include "render/surface_shader.h"

namespace stoke {

struct MarchSettings {
    int samples = 1;             // per pixel
    float stepVoxels = 0.5f;
    uint32_t seed = 0;
    int frame = 0;               // part of each pixel's seed, so noise changes from frame to frame
    Vec3 skyUp{0.f, 1.f, 0.f};
    // Motion blur: each camera sample is at a time drawn over a shutter of this many seconds
    // centred on the frame, and the volume's fields are looked up displaced back along their
    // velocity by that time (Eulerian blur). 0: no blur (and no time is drawn).
    float shutterSeconds = 0.f;
};

class Raymarcher {
public:
    // All references must outlive the raymarcher; `surface` may be null.
    Raymarcher(const VolumeGrid& grid, const ShadingVolume& volume, const EnvironmentSettings& environment,
               const Camera& camera, const MarchSettings& settings, const SurfaceShader* surface = nullptr);

    static constexpr int kTileSize = 16;
    int tileCount() const;
    // Renders every tile into `film` (camera-sized). `onTile(done, total)` is called after each
    // tile from the thread that rendered it.
    void render(Film* film, const std::function<void(int done, int total)>& onTile = {}) const;

    // One camera ray's result, for tests: the pixel value of that ray alone, at `time` seconds from
    // the frame's (motion blur).
    PixelValue traceRay(const Ray& ray, float jitter, VolumeGrid::SpanMarcher* marcher, float time = 0.f) const;

    // Rays stop once the transmittance falls below this.
    static constexpr float kMinTransmittance = 1e-3f;
    // Depth marks the first point where the accumulated opacity reaches this.
    static constexpr float kDepthOpacity = 0.01f;

private:
    void renderTile(int tile, Film* film, VolumeGrid::SpanMarcher* marcher) const;

    const VolumeGrid& mGrid;
    const ShadingVolume& mVolume;
    const EnvironmentSettings& mEnvironment;
    const Camera& mCamera;
    MarchSettings mSettings;
    const SurfaceShader* mSurface;
};

}  // namespace stoke
