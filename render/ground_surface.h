// The ground: an infinite plane {x : dot(x, up) = height} under the scene, seen from above (a ray
// from below passes it), shaded as a Lambertian reflector like the colliders
// (render/collider_surface.h): L = albedo / pi x (sum over lights of E cos(theta) T_smoke V + E_sky
// T_smoke(up) + E_fire), where the smoke's transmittance towards each light is a march through the
// frame's extinction (render/smoke_transmittance.h), V is 0 where an occluder (the collider) hides
// the light and E_fire is the fire's light (render/fire_light.h, hidden by the occluder too). So
// the smoke and the colliders cast their shadows on it. The albedo may alternate in a checker of squares aligned with
// the world axes most perpendicular to up (a pattern a viewer sees refracted through water), box
// filtered over each camera ray's footprint in closed form (the integral of the checker's square
// wave is a triangle wave), so that it fades to its mean towards the horizon instead of aliasing.
//
// As a shadow catcher (the compositor's term) it is not drawn: its radiance is 0 and it passes the
// fraction of the light it would receive with the shadows over the light it would receive without
// them, so that the plate composited under the image (RGB + (1 - A) plate) is darkened where the
// smoke and the colliders shade it, and the path ends there.
#pragma once

#include "render/lighting.h"
#include "render/render_settings.h"
#include "render/smoke_transmittance.h"
#include "render/surface_shader.h"

namespace stoke {

class GroundSurface : public SurfaceShader {
public:
    // `up` is the sky's up (world, unit): the plane's normal and the direction `height` is measured
    // along. `occluder` (may be null: the collider) shadows it. `pixelAngle` (radians) is the angle
    // a camera pixel spans, which sets the checker's filter width (0: unfiltered). All must outlive
    // the ground.
    GroundSurface(const GroundSettings& settings, const LightSettings& lights, const Vec3& up,
                  const VolumeGrid& grid, const ShadingVolume& volume, const SurfaceShader* occluder,
                  float pixelAngle = 0.f);

    bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const override;
    SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const override;

    // The diffuse reflectance at a world point on the plane: the checker's square there, or with
    // `footprint` (the box's width along the plane's two axes, m) its mean over that box.
    Vec3 albedoAt(const Vec3& world, float footprintU = 0.f, float footprintV = 0.f) const;

    // Irradiance at a world point of the plane from the lights and the sky; `shadowed` false leaves
    // out the smoke's and the occluder's shadows (what a shadow catcher divides by).
    Vec3 irradiance(const Vec3& p, bool shadowed) const;

private:
    bool occluded(const Vec3& p, const Vec3& toLight, float distance) const;

    GroundSettings mSettings;
    LightSettings mLights;
    Vec3 mUp, mTangent, mBitangent;
    SmokeTransmittance mSmoke;
    const FireLights& mFire;
    const SurfaceShader* mOccluder;
    float mPixelAngle;
    float mLiftM;  // shadow rays leave this far above the plane: one voxel of the density grid
};

}  // namespace stoke
