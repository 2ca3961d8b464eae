// The collider's level set, traced and shaded (see collider_surface.h). Rays are clipped to the
// box of the level set's active voxels (the narrow band: the zero crossing lies inside it) and
// marched in its index space, where the signed distance divided by the voxel size is the distance
// in voxels to the nearest surface; outside the band the value is the band's half-width, still a
// safe step. The 0.9 factor keeps trilinear reconstruction errors from stepping across a surface.
#include "render/collider_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "render/volume_grid.h"
#include "solver/core/errors.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kBisections = 12;
constexpr float kMaxOpticalDepth = 9.3f;  // T < 1e-4: a light this far behind smoke is gone

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }

// The parameter range [t0, t1] of o + t d inside the box [lo, hi]; false when it misses.
bool clipToBox(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double* t0, double* t1)
{
    double a = *t0, b = *t1;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.f) {
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
        }
        const double inv = 1.0 / double(d[k]);
        double n = (double(lo[k]) - double(o[k])) * inv, f = (double(hi[k]) - double(o[k])) * inv;
        if (n > f) std::swap(n, f);
        a = std::max(a, n);
        b = std::min(b, f);
    }
    *t0 = a;
    *t1 = b;
    return a <= b;
}

}  // namespace

struct ColliderSurface::Impl {
    openvdb::FloatGrid::Ptr levelSet;
    float voxelSize = 0.f;           // m
    double worldToIndex[3][4] = {};  // index = A world + b
    Vec3 boxLo, boxHi;               // index space: where the zero crossing can be

    const VolumeGrid* grid = nullptr;
    const ShadingVolume* volume = nullptr;
    bool smoke = false;              // the volume has blocks
    Vec3 smokeLo, smokeHi;           // the density grid's index space: sigma is 0 outside
    LightSettings lights;
    Vec3 skyUp, albedo;

    using Accessor = openvdb::FloatGrid::ConstUnsafeAccessor;

    Vec3 toIndex(const Vec3& p) const
    {
        Vec3 out;
        for (int r = 0; r < 3; ++r)
            out[r] = float(worldToIndex[r][0] * p.x + worldToIndex[r][1] * p.y + worldToIndex[r][2] * p.z +
                           worldToIndex[r][3]);
        return out;
    }
    Vec3 toIndexDirection(const Vec3& d) const
    {
        Vec3 out;
        for (int r = 0; r < 3; ++r)
            out[r] = float(worldToIndex[r][0] * d.x + worldToIndex[r][1] * d.y + worldToIndex[r][2] * d.z);
        return out;
    }
    // The signed distance in voxels at index-space point p.
    float sdfVoxels(Accessor& acc, const Vec3& p) const
    {
        return openvdb::tools::BoxSampler::sample(acc, openvdb::Vec3R(p.x, p.y, p.z)) / voxelSize;
    }

    // The first entering zero crossing of the index-space ray o + t d (unit d) with t in (0, tEnd].
    bool trace(const Vec3& o, const Vec3& d, double tEnd, double* tHit) const
    {
        double t = 0.0, tb = tEnd;
        if (!clipToBox(o, d, boxLo, boxHi, &t, &tb)) return false;
        Accessor acc = levelSet->getConstUnsafeAccessor();
        float f = sdfVoxels(acc, o + d * float(t));
        while (t < tb) {
            const double tn = std::min(tb, t + double(std::max(0.9f * std::fabs(f), kMinStepVoxels)));
            const float fn = sdfVoxels(acc, o + d * float(tn));
            if (f > 0.f && fn <= 0.f) {
                // Bisection keeps the bracket [a (outside), b (inside)], then one secant step.
                double a = t, b = tn;
                float fa = f, fb = fn;
                for (int n = 0; n < kBisections; ++n) {
                    const double m = 0.5 * (a + b);
                    const float fm = sdfVoxels(acc, o + d * float(m));
                    if (fm > 0.f) {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                        fb = fm;
                    }
                }
                *tHit = a + (b - a) * double(fa / (fa - fb));
                return true;
            }
            t = tn;
            f = fn;
        }
        return false;
    }

    // World ray to the level set's index space, then trace; the hit's distance in metres.
    bool traceWorld(const Ray& ray, float tMax, float* tWorld, Vec3* oIndex, Vec3* dIndex) const
    {
        const Vec3 raw = toIndexDirection(ray.dir);
        const float perMetre = length(raw);
        if (!(perMetre > 0.f)) return false;
        const Vec3 o = toIndex(ray.origin), d = raw / perMetre;
        const double tEnd = std::isinf(tMax) ? std::numeric_limits<double>::infinity() : double(tMax) * perMetre;
        double t = 0.0;
        if (!trace(o, d, tEnd, &t)) return false;
        *tWorld = float(t / double(perMetre));
        if (oIndex) *oIndex = o;
        if (dIndex) *dIndex = d;
        return *tWorld > 0.f;
    }

    // The world normal at index-space point p: the SDF's gradient by central differences one voxel
    // wide, carried to world space by the transposed linear map (gradients are covectors).
    Vec3 normalAt(const Vec3& p) const
    {
        Accessor acc = levelSet->getConstUnsafeAccessor();
        Vec3 g;
        for (int a = 0; a < 3; ++a) {
            Vec3 e;
            e[a] = 1.f;
            g[a] = sdfVoxels(acc, p + e) - sdfVoxels(acc, p - e);
        }
        Vec3 w;
        for (int c = 0; c < 3; ++c)
            w[c] = float(worldToIndex[0][c] * g.x + worldToIndex[1][c] * g.y + worldToIndex[2][c] * g.z);
        return normalize(w);
    }

    // The smoke's transmittance from world point p along unit direction dir for `maxDistance` m:
    // a march of one-voxel midpoint steps through the extinction channel, as the point lights' bake.
    float smokeTransmittance(const Vec3& p, const Vec3& dir, float maxDistance) const
    {
        if (!smoke) return 1.f;
        const Vec3 raw = grid->worldToIndexDirection(dir);
        const float perMetre = length(raw);
        const Vec3 o = grid->worldToIndex(p), d = raw / perMetre;
        double t0 = 0.0;
        double t1 = std::isinf(maxDistance) ? std::numeric_limits<double>::infinity() : double(maxDistance) * perMetre;
        if (!clipToBox(o, d, smokeLo, smokeHi, &t0, &t1) || t1 <= t0) return 1.f;
        const int steps = std::max(1, int(std::ceil(t1 - t0)));
        const double h = (t1 - t0) / double(steps);
        const float hMetres = float(h / double(perMetre));
        float tau = 0.f;
        for (int s = 0; s < steps && tau < kMaxOpticalDepth; ++s)
            tau += volume->blocks.sample1(o + d * float(t0 + (double(s) + 0.5) * h), ShadingVolume::kSigma) * hMetres;
        return std::exp(-tau);
    }

    // Whether the collider hides a light from the surface point p with normal n.
    bool occluded(const Vec3& p, const Vec3& n, const Vec3& toLight, float distance) const
    {
        // Leaving from one voxel above the surface keeps the shadow ray off the hit's own crossing.
        const Ray shadow{p + n * voxelSize, toLight};
        float t = 0.f;
        return traceWorld(shadow, distance, &t, nullptr, nullptr);
    }
};

ColliderSurface::ColliderSurface(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
ColliderSurface::~ColliderSurface() = default;

std::unique_ptr<ColliderSurface> ColliderSurface::load(const std::string& path, const RenderSettings& settings,
                                                       const VolumeGrid& grid, const ShadingVolume& volume,
                                                       const Vec3& skyUp)
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    const std::string& name = settings.grids.collider;
    const std::string what = "grid '" + name + "' (render block grids.collider)";
    openvdb::GridBase::Ptr base;
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        if (!file.hasGrid(name)) return nullptr;
        base = file.readGrid(name);
        file.close();
    } catch (const std::exception& e) {
        throw IoError(path + ": could not read " + what + " (" + e.what() + ")");
    }
    openvdb::FloatGrid::Ptr ls = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!ls)
        throw IoError(path + ": " + what + " holds " + base->valueType() +
                      " values; a collider needs a float level set (signed distance in m, negative inside)");
    if (ls->getGridClass() == openvdb::GRID_FOG_VOLUME)
        throw IoError(path + ": " + what +
                      " is a fog volume; a collider needs a level set (signed distance in m, negative inside)");
    if (!(ls->background() > 0.f))
        throw IoError(path + ": " + what + " has background " + std::to_string(ls->background()) +
                      "; a level set's background is its positive narrow-band half-width (m)");
    if (!ls->transform().isLinear() || !ls->hasUniformVoxels())
        throw IoError(path + ": " + what + " has a non-linear or non-uniform transform; colliders need cubic voxels");

    auto impl = std::make_unique<Impl>();
    impl->levelSet = ls;
    impl->voxelSize = float(ls->voxelSize()[0]);
    const openvdb::Mat4d inv = ls->transform().baseMap()->getAffineMap()->getMat4().inverse();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) impl->worldToIndex[r][c] = inv(c, r);  // OpenVDB multiplies row vectors
        impl->worldToIndex[r][3] = inv(3, r);
    }
    const openvdb::CoordBBox box = ls->evalActiveVoxelBoundingBox();
    if (box.empty()) {
        // No band, no surface: the frame renders as if it had no collider.
        return nullptr;
    }
    for (int a = 0; a < 3; ++a) {
        // One voxel beyond the band: trilinear samples there still see its values.
        impl->boxLo[a] = float(box.min()[a] - 1);
        impl->boxHi[a] = float(box.max()[a] + 1);
    }

    impl->grid = &grid;
    impl->volume = &volume;
    const VoxelBlocks& b = volume.blocks;
    impl->smoke = b.blockCount() > 0;
    for (int a = 0; a < 3; ++a) {
        // sigma is 0 beyond one voxel outside the blocks' table (trilinear support).
        impl->smokeLo[a] = float(b.blockMin[size_t(a)] * VoxelBlocks::kDim - 1);
        impl->smokeHi[a] = float((b.blockMin[size_t(a)] + b.blockDims[size_t(a)]) * VoxelBlocks::kDim);
    }
    impl->lights = settings.lights;
    impl->skyUp = normalize(skyUp);
    impl->albedo = settings.colliders.albedo;
    return std::unique_ptr<ColliderSurface>(new ColliderSurface(std::move(impl)));
}

bool ColliderSurface::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    float t = 0.f;
    Vec3 o, d;
    if (!mImpl->traceWorld(ray, tMax, &t, &o, &d)) return false;
    const double tIndex = double(t) * double(length(mImpl->toIndexDirection(ray.dir)));
    hit->t = t;
    hit->position = ray.origin + ray.dir * t;
    Vec3 n = mImpl->normalAt(o + d * float(tIndex));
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

    SurfaceResponse out;
    out.radiance = mul(m.albedo, irradiance) * (1.f / kPi);
    out.transmission = 0.f;
    out.continuation = Ray{p, ray.dir};  // opaque: only its direction is used, for the background
    return out;
}

float ColliderSurface::signedDistance(const Vec3& world) const
{
    Impl::Accessor acc = mImpl->levelSet->getConstUnsafeAccessor();
    return mImpl->sdfVoxels(acc, mImpl->toIndex(world)) * mImpl->voxelSize;
}

Vec3 ColliderSurface::skyIrradiance(const EnvironmentSettings& env, const Vec3& normal, const Vec3& skyUp)
{
    const float c = std::max(-1.f, std::min(1.f, dot(normal, skyUp)));
    const float a = std::acos(c), s = std::sqrt(std::max(0.f, 1.f - c * c));
    const float clampedCosines = (2.f / 3.f) * ((kPi - a) * c + s);
    return env.horizon * kPi + (env.zenith - env.horizon) * clampedCosines;
}

}  // namespace stoke
