// The liquid's free surface as a smooth dielectric (water: index 1.33) from the frame's liquid level
// set (the cache's "surface" grid: signed distance in metres, negative in the liquid), traced with
// render/level_set_tracer.h. Where a camera ray enters the liquid it is split by the exact Fresnel
// equations for unpolarised light (Born and Wolf, Principles of Optics, 1.5; pbrt-v4's
// FrDielectric): the reflected part sees the sky (dimmed by the smoke along it), the transmitted
// part is refracted by Snell's law, absorbed by Beer-Lambert's law exp(-sigma_a L) per channel
// along its path inside, split again where it meets the surface from inside (total internal
// reflection sends it back in; otherwise the part leaving is refracted out, and the part reflected
// back in is dropped), and followed through further bodies of liquid it meets (a drop above a
// pool) until it escapes. An opaque obstacle (the collider) met inside or between bodies ends the
// path with the obstacle's radiance seen through the liquid.
//
// The escaping ray is the raymarcher's continuation, so the smoke and the sky behind the liquid are
// seen through it. The raymarcher weighs what lies behind by one scalar transmission, but the
// liquid's is a colour: the shader passes the smallest channel of it as the transmission and adds
// the rest times the sky in the escaping direction (dimmed by the smoke along it) to its own
// radiance, which is exact for the sky; the smoke's own light behind the liquid is weighted by the
// smallest channel. The smoke's light between bodies of liquid, and smoke inside the liquid, are
// not drawn. A camera inside the liquid sees out through its surface unbent. OpenVDB stays in the
// .cpp (inside the tracer).
#pragma once

#include <memory>
#include <string>

#include "render/lighting.h"
#include "render/render_settings.h"
#include "render/surface_shader.h"

namespace stoke {

class LevelSetTracer;
class SmokeTransmittance;
class VolumeGrid;

class LiquidSurface : public SurfaceShader {
public:
    // Reads the level set `settings.grids.surface` from `vdbPath`, shaded with `settings.water`
    // under `settings.lights.environment` through the frame's volume. Returns null when the file
    // has no such grid or its band is empty. Throws IoError naming the file and the grid when it is
    // not a float level set with a linear transform. `grid` and `volume` must outlive the surface.
    static std::unique_ptr<LiquidSurface> load(const std::string& vdbPath, const RenderSettings& settings,
                                               const VolumeGrid& grid, const ShadingVolume& volume,
                                               const Vec3& skyUp);
    ~LiquidSurface() override;
    LiquidSurface(const LiquidSurface&) = delete;
    LiquidSurface& operator=(const LiquidSurface&) = delete;

    // An opaque surface (the collider) that paths through the liquid can meet; null for none. It
    // must outlive the liquid surface.
    void setObstacle(const SurfaceShader* obstacle);

    // The nearest crossing into the liquid.
    bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const override;
    SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const override;

    // The level set's trilinear value at a world point, m.
    float signedDistance(const Vec3& world) const;

    // The Fresnel reflectance of unpolarised light meeting a smooth interface from a medium of
    // index etaI into one of index etaT, at cosine cosI (> 0) from the normal; 1 beyond the
    // critical angle (total internal reflection).
    static float fresnelDielectric(float cosI, float etaI, float etaT);

    // Continuation rays leave the hit this far (in voxels of the level set) off the surface, on the
    // side they travel into, so that they do not find the crossing they leave from.
    static constexpr float kOffsetVoxels = 0.01f;
    // A path gives up after this many crossings from inside (total internal reflections) in one
    // body, or this many bodies of liquid: the light left is dropped.
    static constexpr int kMaxInternalBounces = 16;
    static constexpr int kMaxBodies = 4;

private:
    struct Impl;
    explicit LiquidSurface(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

}  // namespace stoke
