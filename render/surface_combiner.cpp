// The nearest of several surfaces (see surface_combiner.h).
#include "render/surface_combiner.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stoke {

SurfaceCombiner::SurfaceCombiner(std::vector<const SurfaceShader*> shaders)
{
    for (const SurfaceShader* s : shaders)
        if (s) mShaders.push_back(s);
}

bool SurfaceCombiner::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    bool any = false;
    float limit = tMax;
    for (const SurfaceShader* s : mShaders) {
        SurfaceHit h;
        if (s->intersect(ray, limit, &h) && (!any || h.t < hit->t)) {
            *hit = h;
            hit->shader = s;
            limit = h.t;
            any = true;
        }
    }
    return any;
}

SurfaceResponse SurfaceCombiner::shade(const Ray& ray, const SurfaceHit& hit) const
{
    if (hit.shader && std::find(mShaders.begin(), mShaders.end(), hit.shader) != mShaders.end())
        return hit.shader->shade(ray, hit);
    const SurfaceShader* owner = nullptr;
    float best = 0.f;
    for (const SurfaceShader* s : mShaders) {
        SurfaceHit h;
        if (!s->intersect(ray, std::numeric_limits<float>::infinity(), &h)) continue;
        const float gap = std::fabs(h.t - hit.t);
        if (!owner || gap < best) {
            owner = s;
            best = gap;
        }
    }
    if (!owner) owner = mShaders.front();  // cannot happen for a hit intersect() gave
    return owner->shade(ray, hit);
}

}  // namespace stoke
