// The ground plane, traced and shaded (see ground_surface.h).
#include "render/ground_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/collider_surface.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265358979f;

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }

float luminance(const Vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

// The integral from 0 to u of the square wave that is +1 on [2n, 2n + 1) and -1 on [2n + 1, 2n + 2).
double triangle(double u)
{
    const double m = u - 2.0 * std::floor(0.5 * u);  // in [0, 2)
    return 1.0 - std::fabs(m - 1.0);
}

// The square wave's mean over [u - w / 2, u + w / 2] (w in squares); the wave itself for w = 0.
double filteredSquare(double u, double w)
{
    if (!(w > 1e-6)) return std::fmod(std::fabs(std::floor(u)), 2.0) < 0.5 ? 1.0 : -1.0;
    return (triangle(u + 0.5 * w) - triangle(u - 0.5 * w)) / w;
}

}  // namespace

GroundSurface::GroundSurface(const GroundSettings& settings, const LightSettings& lights, const Vec3& up,
                             const VolumeGrid& grid, const ShadingVolume& volume, const SurfaceShader* occluder,
                             float pixelAngle)
    : mSettings(settings), mLights(lights), mUp(normalize(up)), mSmoke(grid, volume), mFire(volume.fire),
      mOccluder(occluder), mPixelAngle(pixelAngle), mLiftM(float(grid.voxelSize()))
{
    // The checker's axes: the world axis least aligned with up, made perpendicular to it, and the
    // third; for up = +y (or +z) they are world axes, so the squares line up with the scene.
    const Vec3 axes[3] = {Vec3(1.f, 0.f, 0.f), Vec3(0.f, 1.f, 0.f), Vec3(0.f, 0.f, 1.f)};
    int least = 0;
    for (int a = 1; a < 3; ++a)
        if (std::fabs(dot(axes[a], mUp)) < std::fabs(dot(axes[least], mUp))) least = a;
    mTangent = normalize(axes[least] - mUp * dot(axes[least], mUp));
    mBitangent = cross(mTangent, mUp);
}

bool GroundSurface::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    const float above = dot(ray.origin, mUp) - mSettings.height;
    const float rate = dot(ray.dir, mUp);
    if (!(above > 0.f) || !(rate < 0.f)) return false;  // seen from above only
    const float t = above / -rate;
    if (!(t > 0.f) || t > tMax) return false;
    hit->t = t;
    hit->position = ray.origin + ray.dir * t;
    hit->normal = mUp;
    return true;
}

Vec3 GroundSurface::albedoAt(const Vec3& p, float footprintU, float footprintV) const
{
    if (!(mSettings.checkerSize > 0.f)) return mSettings.albedo;
    // The checker is (1 + s(u) s(v)) / 2 of albedo and the rest albedo2, s the square wave of the
    // squares' parity along each axis; a box filter of a product of functions of u and of v is the
    // product of their filtered values.
    const double size = double(mSettings.checkerSize);
    const double su = filteredSquare(double(dot(p, mTangent)) / size, double(footprintU) / size);
    const double sv = filteredSquare(double(dot(p, mBitangent)) / size, double(footprintV) / size);
    const float first = float(0.5 * (1.0 + su * sv));
    return mSettings.albedo * first + mSettings.albedo2 * (1.f - first);
}

bool GroundSurface::occluded(const Vec3& p, const Vec3& toLight, float distance) const
{
    if (!mOccluder) return false;
    SurfaceHit h;
    return mOccluder->intersect(Ray{p + mUp * mLiftM, toLight}, distance, &h);
}

Vec3 GroundSurface::irradiance(const Vec3& p, bool shadowed) const
{
    const float inf = std::numeric_limits<float>::infinity();
    Vec3 e;
    for (const DirectionalLight& l : mLights.directional) {
        const Vec3 toLight = -normalize(l.direction);
        const float c = dot(mUp, toLight);
        if (!(c > 0.f)) continue;
        float visible = 1.f;
        if (shadowed) visible = occluded(p, toLight, inf) ? 0.f : mSmoke.along(p, toLight, inf);
        e += l.color * (l.intensity * c * visible);
    }
    for (const PointLight& l : mLights.point) {
        const Vec3 v = l.position - p;
        const float r = length(v);
        if (!(r > 0.f)) continue;
        const Vec3 toLight = v / r;
        const float c = dot(mUp, toLight);
        if (!(c > 0.f)) continue;
        float visible = 1.f;
        if (shadowed) visible = occluded(p, toLight, r) ? 0.f : mSmoke.along(p, toLight, r);
        e += l.color * (l.intensity * c * visible / (r * r));
    }
    const EnvironmentSettings& env = mLights.environment;
    if (!env.isBlack())
        e += ColliderSurface::skyIrradiance(env, mUp, mUp) * (shadowed ? mSmoke.along(p, mUp, inf) : 1.f);
    if (!shadowed || !mOccluder) return e + mFire.irradiance(p, mUp);
    const auto hidden = [](const void* self, const Vec3& from, const Vec3& to) {
        const GroundSurface& g = *static_cast<const GroundSurface*>(self);
        const Vec3 d = to - from;
        const float r = length(d);
        return r > 0.f && g.occluded(from, d / r, r);
    };
    return e + mFire.irradiance(p, mUp, hidden, this);
}

SurfaceResponse GroundSurface::shade(const Ray& ray, const SurfaceHit& hit) const
{
    SurfaceResponse out;
    out.continuation = Ray{hit.position, ray.dir};
    const Vec3 lit = irradiance(hit.position, true);
    if (mSettings.shadowCatcher) {
        // The plate under the image keeps the fraction of its light the shadows leave.
        const float open = luminance(irradiance(hit.position, false));
        out.transmission = open > 0.f ? std::min(1.f, luminance(lit) / open) : 1.f;
        out.ends = true;
        return out;
    }
    // The ray's footprint on the plane: a pixel's angle times the distance, stretched by 1 / cos
    // along the view's direction in the plane.
    float wu = 0.f, wv = 0.f;
    if (mPixelAngle > 0.f) {
        const float across = hit.t * mPixelAngle;
        const float c = std::max(0.02f, std::fabs(dot(ray.dir, mUp)));
        Vec3 along = ray.dir - mUp * dot(ray.dir, mUp);
        const float len = length(along);
        along = len > 0.f ? along / len : mTangent;
        const float au = dot(along, mTangent), av = dot(along, mBitangent);
        wu = across * std::sqrt(au * au / (c * c) + (1.f - au * au));
        wv = across * std::sqrt(av * av / (c * c) + (1.f - av * av));
    }
    out.radiance = mul(albedoAt(hit.position, wu, wv), lit) * (1.f / kPi);
    out.transmission = 0.f;
    return out;
}

}  // namespace stoke
