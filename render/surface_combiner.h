// Several surfaces in one frame (the collider, the liquid, the ground, the points): the raymarcher
// takes one SurfaceShader, so this one answers with the nearest hit of all of them, marked with the
// shader that made it, and shades it with that shader. Ties go to the shader listed first. A hit
// without the mark (made elsewhere) is given to the shader whose own nearest hit is closest to it.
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
