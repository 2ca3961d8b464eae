// The liquid surface as a dielectric (see liquid_surface.h). A path is followed with an RGB
// throughput W: at each crossing W takes the Fresnel factor, inside each body it takes
// exp(-sigma_a L) per channel. Reflections off the outside of the surface look up the sky; they do
// not trace other surfaces.
#include "render/liquid_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/level_set_tracer.h"
#include "render/smoke_transmittance.h"

namespace stoke {
namespace {

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }
float minChannel(const Vec3& v) { return std::min(v.x, std::min(v.y, v.z)); }

// d mirrored about the plane with unit normal n.
Vec3 reflect(const Vec3& d, const Vec3& n) { return d - n * (2.f * dot(d, n)); }

// Snell's law: the refracted direction of unit d through the surface with unit normal n facing d's
// origin (dot(d, n) < 0), eta = etaI / etaT; false for total internal reflection.
bool refract(const Vec3& d, const Vec3& n, float eta, Vec3* out)
{
    const float cosI = -dot(d, n);
    const float sin2T = eta * eta * std::max(0.f, 1.f - cosI * cosI);
    if (sin2T >= 1.f) return false;
    const float cosT = std::sqrt(1.f - sin2T);
    *out = normalize(d * eta + n * (eta * cosI - cosT));
    return true;
}

}  // namespace

struct LiquidSurface::Impl {
    std::unique_ptr<LevelSetTracer> tracer;
    std::unique_ptr<SmokeTransmittance> smoke;
    const SurfaceShader* obstacle = nullptr;
    EnvironmentSettings environment;
    Vec3 skyUp;
    Vec3 absorption;  // 1/m
    float ior = 1.33f;
    float offset = 0.f;  // m

    Vec3 sky(const Vec3& dir) const { return environment.radiance(dir, skyUp); }
    Vec3 beer(float length) const
    {
        return Vec3(std::exp(-absorption.x * length), std::exp(-absorption.y * length),
                    std::exp(-absorption.z * length));
    }
    // The outward normal at a crossing, or `fallback` where the gradient vanishes.
    static Vec3 orFallback(const Vec3& n, const Vec3& fallback) { return length(n) > 0.f ? n : fallback; }

    // The nearest obstacle hit along the ray before tMax.
    bool hitsObstacle(const Ray& ray, float tMax, SurfaceHit* hit) const
    {
        return obstacle && obstacle->intersect(ray, tMax, hit);
    }
};

LiquidSurface::LiquidSurface(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
LiquidSurface::~LiquidSurface() = default;

std::unique_ptr<LiquidSurface> LiquidSurface::load(const std::string& path, const RenderSettings& settings,
                                                   const VolumeGrid& grid, const ShadingVolume& volume,
                                                   const Vec3& skyUp)
{
    const std::string& name = settings.grids.surface;
    const LevelSetTracer::Role role{"grid '" + name + "' (render block grids.surface)", "a liquid surface",
                                    "liquid surfaces"};
    std::unique_ptr<LevelSetTracer> tracer = LevelSetTracer::load(path, name, role);
    if (!tracer) return nullptr;
    auto impl = std::make_unique<Impl>();
    impl->offset = kOffsetVoxels * tracer->voxelSize();
    impl->tracer = std::move(tracer);
    impl->smoke = std::make_unique<SmokeTransmittance>(grid, volume);
    impl->environment = settings.lights.environment;
    impl->skyUp = normalize(skyUp);
    impl->absorption = settings.water.absorption;
    impl->ior = settings.water.ior;
    return std::unique_ptr<LiquidSurface>(new LiquidSurface(std::move(impl)));
}

void LiquidSurface::setObstacle(const SurfaceShader* obstacle) { mImpl->obstacle = obstacle; }

bool LiquidSurface::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    float t = 0.f;
    Vec3 n;
    if (!mImpl->tracer->trace(ray, tMax, LevelSetTracer::Crossing::Entering, &t, &n)) return false;
    hit->t = t;
    hit->position = ray.origin + ray.dir * t;
    n = Impl::orFallback(n, -ray.dir);
    if (dot(n, ray.dir) > 0.f) n = -n;
    hit->normal = n;
    return true;
}

float LiquidSurface::fresnelDielectric(float cosI, float etaI, float etaT)
{
    cosI = std::min(1.f, std::max(0.f, cosI));
    const float sinT = etaI / etaT * std::sqrt(std::max(0.f, 1.f - cosI * cosI));
    if (sinT >= 1.f) return 1.f;
    const float cosT = std::sqrt(std::max(0.f, 1.f - sinT * sinT));
    const float rs = (etaI * cosI - etaT * cosT) / (etaI * cosI + etaT * cosT);
    const float rp = (etaT * cosI - etaI * cosT) / (etaT * cosI + etaI * cosT);
    return 0.5f * (rs * rs + rp * rp);
}

SurfaceResponse LiquidSurface::shade(const Ray& ray, const SurfaceHit& hit) const
{
    const Impl& m = *mImpl;
    const float inf = std::numeric_limits<float>::infinity();
    SurfaceResponse out;
    Vec3 radiance, w(1.f, 1.f, 1.f);
    Ray incoming = ray;
    SurfaceHit entry = hit;
    for (int body = 0; body < kMaxBodies; ++body) {
        // Entering: reflect the sky, refract the rest in.
        const Vec3 n = entry.normal;  // outward, facing the incoming ray
        const float fIn = fresnelDielectric(-dot(incoming.dir, n), 1.f, m.ior);
        const Vec3 mirror = reflect(incoming.dir, n);
        radiance += mul(w, m.sky(mirror)) * (fIn * m.smoke->along(entry.position, mirror, inf));
        w = w * (1.f - fIn);
        Vec3 dir;
        if (!refract(incoming.dir, n, 1.f / m.ior, &dir)) dir = incoming.dir;  // cannot happen from air
        Ray inside{entry.position - n * m.offset, dir};
        Vec3 from = entry.position;  // on the surface: the absorbing path starts here, not at the offset

        // Inside: absorb to the far side, reflect totally or leave.
        bool left = false;
        Ray escaping;
        for (int bounce = 0; bounce < kMaxInternalBounces && !left; ++bounce) {
            float tExit = 0.f;
            Vec3 nOut;
            const bool crosses = m.tracer->trace(inside, inf, LevelSetTracer::Crossing::Leaving, &tExit, &nOut);
            // Without a crossing the liquid runs to the edge of its band's box: the path leaves there
            // unbent.
            if (!crosses) tExit = m.tracer->boxExit(inside);
            SurfaceHit wall;
            if (m.hitsObstacle(inside, tExit, &wall)) {
                radiance += mul(mul(w, m.beer(length(wall.position - from))), m.obstacle->shade(inside, wall).radiance);
                out.radiance = radiance;
                out.continuation = inside;
                return out;  // the obstacle is opaque
            }
            const Vec3 q = inside.origin + inside.dir * tExit;
            w = mul(w, m.beer(length(q - from)));
            if (!crosses) {
                escaping = Ray{q, inside.dir};
                left = true;
                break;
            }
            nOut = Impl::orFallback(nOut, inside.dir);
            if (dot(nOut, inside.dir) < 0.f) nOut = -nOut;
            Vec3 outDir;
            // From inside the normal facing the ray is -nOut.
            if (!refract(inside.dir, -nOut, m.ior, &outDir)) {
                inside = Ray{q - nOut * m.offset, reflect(inside.dir, nOut)};
                from = q;
                continue;
            }
            const float fOut = fresnelDielectric(dot(inside.dir, nOut), m.ior, 1.f);
            w = w * (1.f - fOut);
            escaping = Ray{q + nOut * m.offset, outDir};
            left = true;
        }
        if (!left) {
            out.radiance = radiance;  // trapped by total internal reflection: the rest is dropped
            out.continuation = inside;
            return out;
        }

        // Outside again: another body of liquid, an obstacle, or away.
        float tNext = inf;
        SurfaceHit next;
        const bool again = intersect(escaping, inf, &next);
        if (again) tNext = next.t;
        SurfaceHit wall;
        if (m.hitsObstacle(escaping, tNext, &wall)) {
            radiance += mul(w, m.obstacle->shade(escaping, wall).radiance) *
                        m.smoke->along(escaping.origin, escaping.dir, wall.t);
            out.radiance = radiance;
            out.continuation = escaping;
            return out;
        }
        if (!again) {
            const float s = minChannel(w);
            radiance +=
                mul(w - Vec3(s, s, s), m.sky(escaping.dir)) * m.smoke->along(escaping.origin, escaping.dir, inf);
            out.radiance = radiance;
            out.transmission = s;
            out.continuation = escaping;
            return out;
        }
        w = w * m.smoke->along(escaping.origin, escaping.dir, tNext);
        incoming = escaping;
        entry = next;
    }
    out.radiance = radiance;  // more bodies than followed: the rest is dropped
    out.continuation = incoming;
    return out;
}

float LiquidSurface::signedDistance(const Vec3& world) const { return mImpl->tracer->signedDistance(world); }

}  // namespace stoke
