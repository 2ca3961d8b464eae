// Points as small emitting spheres with analytic motion blur (see points_surface.h).
#include "render/points_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <openvdb/io/File.h>
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointDataGrid.h>

#include "render/blackbody.h"
#include "render/collider_surface.h"
#include "render/ray_box.h"
#include "render/smoke_transmittance.h"
#include "solver/core/errors.h"
#include "solver/core/up_axis.h"
#include "solver/io/openvdb_init.h"
#include "solver/io/vdb_structure.h"
#include "solver/io/vdb_up_axis.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265358979f;
// A continuation ray leaves this far past the point it met, so that it does not meet it again.
constexpr float kPastM = 1e-5f;
// The bins' grid holds at most this many bins a side.
constexpr int kMaxBinsPerAxis = 256;

Vec3 mul(const Vec3& a, const Vec3& b) { return Vec3(a.x * b.x, a.y * b.y, a.z * b.z); }

// A uniform grid of bins over the points' swept boxes, each bin listing the points whose box
// overlaps it (compressed rows: bin b holds items[start[b] .. start[b + 1])).
struct Bins {
    Vec3 lo, hi, cell;
    int dims[3] = {0, 0, 0};
    std::vector<uint32_t> start, items;

    int index(int i, int j, int k) const { return i + dims[0] * (j + dims[1] * k); }
    int cellOf(float x, int a) const
    {
        return std::min(dims[a] - 1, std::max(0, int(std::floor((x - lo[a]) / cell[a]))));
    }

    void build(const std::vector<Vec3>& p, const std::vector<float>& reach)
    {
        const float big = std::numeric_limits<float>::max();
        lo = Vec3(big, big, big);
        hi = Vec3(-big, -big, -big);
        for (size_t n = 0; n < p.size(); ++n)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], p[n][a] - reach[n]);
                hi[a] = std::max(hi[a], p[n][a] + reach[n]);
            }
        // About one point per bin, never bins smaller than the median reach's diameter.
        std::vector<float> sorted(reach);
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
        const float median = sorted[sorted.size() / 2];
        const Vec3 size = hi - lo;
        const double volume = std::max(1e-30, double(size.x) * double(size.y) * double(size.z));
        const float side = std::max(2.f * median, float(std::cbrt(volume / double(p.size()))));
        size_t total = 1;
        for (int a = 0; a < 3; ++a) {
            dims[a] = std::max(1, std::min(kMaxBinsPerAxis, int(std::ceil(size[a] / side))));
            cell[a] = std::max(size[a] / float(dims[a]), 1e-9f);
            total *= size_t(dims[a]);
        }
        start.assign(total + 1, 0);
        auto forEachBin = [&](size_t n, auto f) {
            int b0[3], b1[3];
            for (int a = 0; a < 3; ++a) {
                b0[a] = cellOf(p[n][a] - reach[n], a);
                b1[a] = cellOf(p[n][a] + reach[n], a);
            }
            for (int k = b0[2]; k <= b1[2]; ++k)
                for (int j = b0[1]; j <= b1[1]; ++j)
                    for (int i = b0[0]; i <= b1[0]; ++i) f(index(i, j, k));
        };
        for (size_t n = 0; n < p.size(); ++n) forEachBin(n, [&](int b) { ++start[size_t(b) + 1]; });
        for (size_t b = 0; b < total; ++b) start[b + 1] += start[b];
        items.resize(start[total]);
        std::vector<uint32_t> fill(start.begin(), start.end() - 1);
        for (size_t n = 0; n < p.size(); ++n) forEachBin(n, [&](int b) { items[fill[size_t(b)]++] = uint32_t(n); });
    }
};

}  // namespace

struct PointsSurface::Impl {
    std::vector<Vec3> p, v, emitted;
    std::vector<float> reach;  // radius + |v| x half the shutter: the swept sphere's box half-size
    Bins bins;
    float radius = 0.f, halfShutter = 0.f;
    std::optional<Vec3> scatter;
    LightSettings lights;
    Vec3 skyUp;
    std::unique_ptr<SmokeTransmittance> smoke;

    Vec3 scattered(const Vec3& at, const Vec3& toViewer) const
    {
        const float inf = std::numeric_limits<float>::infinity();
        Vec3 in;
        for (const DirectionalLight& l : lights.directional) {
            const Vec3 toLight = -normalize(l.direction);
            in += l.color * (l.intensity * smoke->along(at, toLight, inf) *
                             lambertSpherePhase(dot(toLight, toViewer)));
        }
        for (const PointLight& l : lights.point) {
            const Vec3 d = l.position - at;
            const float r = length(d);
            if (!(r > 0.f)) continue;
            in += l.color *
                  (l.intensity / (r * r) * smoke->along(at, d / r, r) * lambertSpherePhase(dot(d / r, toViewer)));
        }
        const EnvironmentSettings& env = lights.environment;
        if (!env.isBlack()) {
            // The sphere's mean over its normals of the sky's irradiance, halfway between facing up
            // and facing down (exact for a constant sky: radiance albedo x L).
            const Vec3 e = ColliderSurface::skyIrradiance(env, skyUp, skyUp) +
                           ColliderSurface::skyIrradiance(env, -skyUp, skyUp);
            in += e * (smoke->along(at, skyUp, inf) / (2.f * kPi));
        }
        return mul(*scatter, in);
    }
};

PointsSurface::PointsSurface(std::vector<Vec3> positions, std::vector<Vec3> velocities, std::vector<float> kelvin,
                             const PointsSettings& points, const RenderSettings& settings, const VolumeGrid& grid,
                             const ShadingVolume& volume, const Vec3& skyUp)
    : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    velocities.resize(positions.size(), Vec3());
    kelvin.resize(positions.size(), 0.f);
    // Non-finite points (a blown-up simulation's) are dropped: they cannot be binned or drawn.
    auto finite = [](const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); };
    size_t kept = 0;
    for (size_t n = 0; n < positions.size(); ++n) {
        if (!finite(positions[n]) || !finite(velocities[n]) || !std::isfinite(kelvin[n])) continue;
        positions[kept] = positions[n];
        velocities[kept] = velocities[n];
        kelvin[kept] = kelvin[n];
        ++kept;
    }
    positions.resize(kept);
    velocities.resize(kept);
    kelvin.resize(kept);
    m.p = std::move(positions);
    m.v = std::move(velocities);
    m.radius = points.radius;
    m.halfShutter = float(0.5 * settings.motionBlur.seconds());
    m.scatter = points.scatter;
    m.lights = settings.lights;
    m.skyUp = normalize(skyUp);
    m.smoke = std::make_unique<SmokeTransmittance>(grid, volume);
    const BlackbodyTable& table = BlackbodyTable::instance();
    m.emitted.resize(m.p.size());
    m.reach.resize(m.p.size());
    for (size_t n = 0; n < m.p.size(); ++n) {
        m.emitted[n] = points.blackbody
                           ? table.color(kelvin[n]) * (points.intensity * table.luminanceRatio(kelvin[n]))
                           : points.color * points.intensity;
        m.reach[n] = m.radius + length(m.v[n]) * m.halfShutter;
    }
    if (!m.p.empty()) m.bins.build(m.p, m.reach);
}

PointsSurface::~PointsSurface() = default;

size_t PointsSurface::size() const { return mImpl->p.size(); }

float PointsSurface::lambertSpherePhase(float cosAlpha)
{
    const float c = std::max(-1.f, std::min(1.f, cosAlpha));
    const float a = std::acos(c);
    return (2.f / (3.f * kPi)) * (std::sqrt(std::max(0.f, 1.f - c * c)) + (kPi - a) * c) / kPi;
}

float PointsSurface::coverage(const Ray& ray, const Vec3& p, const Vec3& v, float radius, float halfShutter,
                              float* depth)
{
    const Vec3& d = ray.dir;
    const Vec3 w0 = p - ray.origin;
    const Vec3 a = w0 - d * dot(w0, d), b = v - d * dot(v, d);  // across the ray: offset and its rate
    const float r2 = radius * radius;
    const float A = dot(b, b), B = 2.f * dot(a, b), C = dot(a, a) - r2;
    float fraction = 0.f, tm = 0.f;
    if (!(halfShutter > 0.f) || A * halfShutter * halfShutter <= 1e-8f * r2) {
        if (!(C <= 0.f)) return 0.f;
        fraction = 1.f;
    } else {
        const float disc = B * B - 4.f * A * C;
        if (!(disc >= 0.f)) return 0.f;
        const float sq = std::sqrt(disc);
        const float t0 = std::max(-halfShutter, (-B - sq) / (2.f * A));
        const float t1 = std::min(halfShutter, (-B + sq) / (2.f * A));
        if (!(t1 > t0)) return 0.f;
        fraction = (t1 - t0) / (2.f * halfShutter);
        tm = 0.5f * (t0 + t1);
    }
    const Vec3 q = w0 + v * tm;
    const float along = dot(q, d);
    const Vec3 off = q - d * along;
    *depth = along - std::sqrt(std::max(0.f, r2 - dot(off, off)));
    return fraction;
}

bool PointsSurface::intersect(const Ray& ray, float tMax, SurfaceHit* hit) const
{
    const Impl& m = *mImpl;
    if (m.p.empty()) return false;
    const Bins& g = m.bins;
    double t0 = 0.0, t1 = std::isinf(tMax) ? std::numeric_limits<double>::infinity() : double(tMax);
    if (!clipToBox(ray.origin, ray.dir, g.lo, g.hi, &t0, &t1)) return false;
    // Amanatides and Woo: step bin to bin in the order the ray crosses them.
    const Vec3 start = ray.origin + ray.dir * float(t0);
    int cell[3], step[3];
    double next[3], delta[3];
    for (int a = 0; a < 3; ++a) {
        cell[a] = g.cellOf(start[a], a);
        const float d = ray.dir[a];
        step[a] = d > 0.f ? 1 : (d < 0.f ? -1 : 0);
        const double edge = double(g.lo[a]) + double(g.cell[a]) * double(cell[a] + (d > 0.f ? 1 : 0));
        next[a] = d != 0.f ? t0 + (edge - double(start[a])) / double(d) : std::numeric_limits<double>::infinity();
        delta[a] = d != 0.f ? double(g.cell[a]) / std::fabs(double(d)) : std::numeric_limits<double>::infinity();
    }
    float best = std::numeric_limits<float>::infinity();
    uint32_t bestIndex = 0;
    for (;;) {
        const int b = g.index(cell[0], cell[1], cell[2]);
        for (uint32_t k = g.start[size_t(b)]; k < g.start[size_t(b) + 1]; ++k) {
            const uint32_t n = g.items[k];
            float depth = 0.f;
            if (coverage(ray, m.p[n], m.v[n], m.radius, m.halfShutter, &depth) > 0.f && depth > 0.f &&
                depth <= tMax && depth < best) {
                best = depth;
                bestIndex = n;
            }
        }
        const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
        // A hit is final once it lies before the bin's exit: every nearer one was in a bin crossed.
        if (double(best) <= next[a] || next[a] > t1) break;
        cell[a] += step[a];
        if (cell[a] < 0 || cell[a] >= g.dims[a]) break;
        next[a] += delta[a];
    }
    if (std::isinf(best)) return false;
    hit->t = best;
    hit->position = ray.origin + ray.dir * best;
    hit->normal = -ray.dir;
    hit->primitive = bestIndex;
    return true;
}

SurfaceResponse PointsSurface::shade(const Ray& ray, const SurfaceHit& hit) const
{
    const Impl& m = *mImpl;
    const uint32_t n = hit.primitive;
    SurfaceResponse out;
    out.pointsLayer = true;
    out.continuation = ray;
    out.transmission = 1.f;
    if (n >= m.p.size()) return out;  // not one of this set's hits: let the light pass
    float depth = 0.f;
    const float f = coverage(ray, m.p[n], m.v[n], m.radius, m.halfShutter, &depth);
    Vec3 radiance = m.emitted[n];
    if (m.scatter) radiance += m.scattered(hit.position, -ray.dir);
    out.radiance = radiance * f;
    out.transmission = 1.f - f;
    // Past the point by more than the rounding of its depth at this distance from the origin.
    const float past = std::max(kPastM, 1e-6f * (length(hit.position) + length(ray.origin)));
    out.continuation = Ray{hit.position + ray.dir * past, ray.dir};
    return out;
}

std::unique_ptr<PointsSurface> PointsSurface::load(const std::string& path, const PointsSettings& points,
                                                   const RenderSettings& settings, const VolumeGrid& grid,
                                                   const ShadingVolume& volume, const Vec3& skyUp)
{
    using openvdb::points::PointDataGrid;
    initializeOpenVdb();
    checkVdbStructure(path);
    const std::string what = "grid '" + points.grid + "' (render block points." + points.grid + ")";
    openvdb::GridBase::Ptr base;
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        if (!file.hasGrid(points.grid)) return nullptr;
        base = file.readGrid(points.grid);
        file.close();
    } catch (const std::exception& e) {
        throw IoError(path + ": could not read " + what + " (" + e.what() + ")");
    }
    const PointDataGrid::Ptr pts = openvdb::gridPtrCast<PointDataGrid>(base);
    if (!pts)
        throw IoError(path + ": " + what + " holds " + base->valueType() +
                      " values; points need a points grid (an OpenVDB PointDataGrid)");
    const openvdb::Mat4d m = solverIndexToWorld(*pts);
    const openvdb::Metadata::ConstPtr up = (*pts)["up_axis"];
    const bool zUp = up && up->str() == "z";
    const EmissionSettings& em = settings.volume.emission;
    std::vector<Vec3> p, v;
    std::vector<float> kelvin;
    for (auto leaf = pts->tree().cbeginLeaf(); leaf; ++leaf) {
        const openvdb::points::AttributeSet::Descriptor& desc = leaf->attributeSet().descriptor();
        const size_t pi = desc.find("P"), vi = desc.find("v"), ti = desc.find("temperature");
        const size_t none = openvdb::points::AttributeSet::INVALID_POS;
        const bool hasV = vi != none && desc.valueType(vi) == openvdb::typeNameAsString<openvdb::Vec3f>();
        const bool hasT = ti != none && desc.valueType(ti) == openvdb::typeNameAsString<float>();
        if (points.blackbody && !hasT)
            throw IoError(path + ": " + what + " has no float attribute 'temperature'; blackbody points need it "
                          "(or give \"blackbody\": false)");
        openvdb::points::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray(pi));
        std::unique_ptr<openvdb::points::AttributeHandle<openvdb::Vec3f>> V;
        std::unique_ptr<openvdb::points::AttributeHandle<float>> T;
        if (hasV) V = std::make_unique<openvdb::points::AttributeHandle<openvdb::Vec3f>>(leaf->constAttributeArray(vi));
        if (hasT) T = std::make_unique<openvdb::points::AttributeHandle<float>>(leaf->constAttributeArray(ti));
        for (auto it = leaf->beginIndexOn(); it; ++it) {
            const openvdb::Vec3d ijk = it.getCoord().asVec3d() + openvdb::Vec3d(P.get(*it));
            Vec3 w;
            for (int c = 0; c < 3; ++c) w[c] = float(ijk[0] * m(0, c) + ijk[1] * m(1, c) + ijk[2] * m(2, c) + m(3, c));
            p.push_back(w);
            Vec3 vel;
            if (V) {
                const openvdb::Vec3f x = V->get(*it);
                vel = Vec3(x[0], x[1], x[2]);
                if (zUp) vel = fromZUp(vel);
            }
            v.push_back(vel);
            kelvin.push_back(T ? T->get(*it) * em.temperatureScale + em.temperatureOffset : 0.f);
        }
    }
    return std::make_unique<PointsSurface>(std::move(p), std::move(v), std::move(kelvin), points, settings, grid,
                                           volume, skyUp);
}

}  // namespace stoke
