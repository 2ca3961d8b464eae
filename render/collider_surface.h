// Colliders as opaque diffuse surfaces: the frame's collider level set (signed distance in metres,
// negative inside, a narrow band as OpenVDB's level-set tools make it) is sphere traced (Hart,
// "Sphere tracing", The Visual Computer 12(10), 1996; render/level_set_tracer.h) with trilinear
// samples, its zero crossing refined by bisection, and shaded as a Lambertian reflector:
// L = albedo / pi x (sum over lights of E cos(theta) T_smoke V_collider + E_sky(n) T_smoke(n) + E_fire(n)),
// E_fire the fire's light (render/fire_light.h), hidden by the collider itself.
// The lights' transmittance through the smoke is a ray march through the shading volume's
// extinction (the same sigma the camera rays see), so smoke shadows the character; the collider
// shadows itself by a traced shadow ray. The sky's irradiance on a normal n is the closed form of
// the renderer's gradient sky over the hemisphere, dimmed by the smoke's transmittance along n (one
// ray for the whole hemisphere: a soft approximation, exact for a sky hidden behind a uniform
// layer). The collider does not shadow the smoke, and it does not occlude its own sky light. Only
// crossings into the solid count, so a camera inside a collider sees out through it. OpenVDB stays
// in the .cpp.
#pragma once

#include <memory>
#include <string>

#include "render/level_set_tracer.h"
#include "render/lighting.h"
#include "render/render_settings.h"
#include "render/surface_shader.h"

namespace stoke {

class VolumeGrid;

class ColliderSurface : public SurfaceShader {
public:
    // Reads the level set `settings.grids.collider` from `vdbPath` for shading with `settings`
    // (lights, sky, colliders.albedo) through the frame's volume. Returns null when the file has
    // no grid of that name. Throws IoError naming the file and the grid when it is not a float
    // level set with a linear transform. `grid` and `volume` must outlive the surface.
    static std::unique_ptr<ColliderSurface> load(const std::string& vdbPath, const RenderSettings& settings,
                                                 const VolumeGrid& grid, const ShadingVolume& volume,
                                                 const Vec3& skyUp);
    ~ColliderSurface() override;
    ColliderSurface(const ColliderSurface&) = delete;
    ColliderSurface& operator=(const ColliderSurface&) = delete;

    bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const override;
    SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const override;

    // The level set's trilinear value at a world point, m (background outside the band).
    float signedDistance(const Vec3& world) const;

    // Irradiance on a surface with unit normal `normal` from the whole gradient sky (no smoke):
    // pi x horizon + (zenith - horizon) x (2/3) ((pi - a) cos a + sin a), a the angle between the
    // normal and the sky's up (the integral of two clamped cosines over the sphere).
    static Vec3 skyIrradiance(const EnvironmentSettings& environment, const Vec3& normal, const Vec3& skyUp);

    // Rays march the level set by max(0.9 |sdf|, this) voxels: the thinnest sheet that is never
    // stepped over (render/level_set_tracer.h).
    static constexpr float kMinStepVoxels = LevelSetTracer::kMinStepVoxels;

private:
    struct Impl;
    explicit ColliderSurface(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

}  // namespace stoke
