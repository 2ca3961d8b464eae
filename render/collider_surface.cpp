// The collider's level set, traced and shaded (see collider_surface.h). The tracing (clip to the
// band's box, sphere tracing in index space, bisection) is render/level_set_tracer.h's.
#include "render/collider_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/level_set_tracer.h"
#include "render/smoke_transmittance.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265358979f;

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }

}  // namespace

struct ColliderSurface::Impl {
    std::unique_ptr<LevelSetTracer> tracer;

    std::unique_ptr<SmokeTransmittance> smoke;
    const FireLights* fire = nullptr;
    LightSettings lights;
    Vec3 skyUp, albedo;

    float smokeTransmittance(const Vec3& p, const Vec3& dir, float maxDistance) const
    {
        return smoke->along(p, dir, maxDistance);
    }

    // Whether the collider hides a light from the surface point p with normal n.
    bool occluded(const Vec3& p, const Vec3& n, const Vec3& toLight, float distance) const
    {
        // Leaving from one voxel above the surface keeps the shadow ray off the hit's own crossing.
        const Ray shadow{p + n * tracer->voxelSize(), toLight};
        float t = 0.f;
        return tracer->trace(shadow, distance, LevelSetTracer::Crossing::Entering, &t);
    }
};

ColliderSurface::ColliderSurface(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
ColliderSurface::~ColliderSurface() = default;

std::unique_ptr<ColliderSurface> ColliderSurface::load(const std::string& path, const RenderSettings& settings,
                                                       const VolumeGrid& grid, const ShadingVolume& volume,
                                                       const Vec3& skyUp)
{
    const std::string& name = settings.grids.collider;
    const LevelSetTracer::Role role{"grid '" + name + "' (render block grids.collider)", "a collider", "colliders"};
    std::unique_ptr<LevelSetTracer> tracer = LevelSetTracer::load(path, name, role);
    if (!tracer) return nullptr;  // no grid, or no band: the frame renders as if it had no collider

    auto impl = std::make_unique<Impl>();
    impl->tracer = std::move(tracer);
    impl->smoke = std::make_unique<SmokeTransmittance>(grid, volume);
    impl->fire = &volume.fire;
    impl->lights = settings.lights;
    impl->skyUp = normalize(skyUp);
    impl->albedo = settings.colliders.albedo;
    return std::unique_ptr<ColliderSurface>(new ColliderSurface(std::move(impl)));
}

bool ColliderSurface::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    float t = 0.f;
    Vec3 n;
    if (!mImpl->tracer->trace(ray, tMax, LevelSetTracer::Crossing::Entering, &t, &n)) return false;
    hit->t = t;
    hit->position = ray.origin + ray.dir * t;
    if (!(length(n) > 0.f)) n = -ray.dir;
    if (dot(n, ray.dir) > 0.f) n = -n;
    hit->normal = n;
    return true;
}

SurfaceResponse ColliderSurface::shade(const Ray& ray, const SurfaceHit& hit) const
{
    const Impl& m = *mImpl;
    const Vec3& p = hit.position;
    const Vec3& n = hit.normal;
    const float inf = std::numeric_limits<float>::infinity();
    Vec3 irradiance;
    for (const DirectionalLight& l : m.lights.directional) {
        const Vec3 toLight = -normalize(l.direction);
        const float c = dot(n, toLight);
        if (!(c > 0.f) || m.occluded(p, n, toLight, inf)) continue;
        irradiance += l.color * (l.intensity * c * m.smokeTransmittance(p, toLight, inf));
    }
    for (const PointLight& l : m.lights.point) {
        const Vec3 v = l.position - p;
        const float r = length(v);
        if (!(r > 0.f)) continue;
        const Vec3 toLight = v / r;
        const float c = dot(n, toLight);
        if (!(c > 0.f) || m.occluded(p, n, toLight, r)) continue;
        irradiance += l.color * (l.intensity * c * m.smokeTransmittance(p, toLight, r) / (r * r));
    }
    const EnvironmentSettings& env = m.lights.environment;
    if (!env.isBlack()) irradiance += skyIrradiance(env, n, m.skyUp) * m.smokeTransmittance(p, n, inf);
    // The fire's light, hidden where the collider itself stands between (a log's underside).
    struct Context {
        const Impl* m;
        Vec3 n;
    } context{&m, n};
    const auto hidden = [](const void* c, const Vec3& from, const Vec3& to) {
        const Context& x = *static_cast<const Context*>(c);
        const Vec3 d = to - from;
        const float r = length(d);
        return r > 0.f && x.m->occluded(from, x.n, d / r, r);
    };
    irradiance += m.fire->irradiance(p, n, hidden, &context);

    SurfaceResponse out;
    out.radiance = mul(m.albedo, irradiance) * (1.f / kPi);
    out.transmission = 0.f;
    out.continuation = Ray{p, ray.dir};  // opaque: only its direction is used, for the background
    return out;
}

float ColliderSurface::signedDistance(const Vec3& world) const { return mImpl->tracer->signedDistance(world); }

Vec3 ColliderSurface::skyIrradiance(const EnvironmentSettings& env, const Vec3& normal, const Vec3& skyUp)
{
    const float c = std::max(-1.f, std::min(1.f, dot(normal, skyUp)));
    const float a = std::acos(c), s = std::sqrt(std::max(0.f, 1.f - c * c));
    const float clampedCosines = (2.f / 3.f) * ((kPi - a) * c + s);
    return env.horizon * kPi + (env.zenith - env.horizon) * clampedCosines;
}

}  // namespace stoke
