// The hook for surfaces inside the volume: the liquid surface shading of the water issue slots in
// here. The raymarcher asks the shader for the nearest surface along each camera ray, integrates
// the volume up to it, adds the surface's radiance attenuated by the volume in front, and goes on
// along the continuation ray (straight through, or refracted) weighted by the surface's
// transmission. With no shader the raymarcher renders the volume alone.
#pragma once

#include <cstdint>

#include "render/camera.h"

namespace stoke {

class SurfaceShader;

struct SurfaceHit {
    float t = 0.f;      // distance along the ray, m
    Vec3 position;      // world, m
    Vec3 normal;        // unit, facing the ray's origin
    uint32_t primitive = 0;  // the shader's own index of what was hit (a point's), for shade()
    // The shader that made the hit, set by a combiner of several (render/surface_combiner.h).
    const SurfaceShader* shader = nullptr;
};

struct SurfaceResponse {
    Vec3 radiance;               // leaving the surface towards the camera (reflection, emission)
    float transmission = 0.f;    // fraction of the light from behind that passes (0: opaque)
    Ray continuation;            // where the light from behind comes from (refraction bends it)
    // The path ends here, with `transmission` left for the background (a shadow catcher: what is
    // composited under the image shows through, darkened, and no volume beyond it is marched).
    bool ends = false;
    bool pointsLayer = false;    // the radiance is the points' (their EXR layer), not the surfaces'
};

class SurfaceShader {
public:
    virtual ~SurfaceShader() = default;
    // The nearest hit with t in (0, tMax]; false when there is none.
    virtual bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const = 0;
    virtual SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const = 0;
};

}  // namespace stoke
