// Several surfaces in one frame (the collider and the liquid): the raymarcher takes one
// SurfaceShader, so this one answers with the nearest hit of all of them and shades it with the
// shader that owns it. The owner of a hit is found again in shade() by asking each shader for its
// nearest hit up to just past the hit's distance (the hit struct has no room for it); ties go to
// the shader listed first.
#pragma once

#include <vector>

#include "render/surface_shader.h"

namespace stoke {

class SurfaceCombiner : public SurfaceShader {
public:
    // The shaders must outlive the combiner; null entries are skipped.
    explicit SurfaceCombiner(std::vector<const SurfaceShader*> shaders);

    bool intersect(const Ray& ray, float tMax, SurfaceHit* hit) const override;
    SurfaceResponse shade(const Ray& ray, const SurfaceHit& hit) const override;

private:
    std::vector<const SurfaceShader*> mShaders;
};

}  // namespace stoke
