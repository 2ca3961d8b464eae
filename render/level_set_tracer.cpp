// The level-set tracer (see level_set_tracer.h). Rays are clipped to the box of the level set's
// active voxels (the narrow band: every zero crossing lies inside it) and marched in its index
// space, where the signed distance divided by the voxel size is the distance in voxels to the
// nearest surface; outside the band the value is the band's half-width, still a safe step. The
// 0.9 factor keeps trilinear reconstruction errors from stepping across a surface. A search for a
// leaving crossing marches the negated distance, so both kinds share one loop.
#include "render/level_set_tracer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include "render/ray_box.h"
#include "solver/core/errors.h"
#include "solver/io/openvdb_init.h"
#include "solver/io/vdb_structure.h"
#include "solver/io/vdb_up_axis.h"

namespace stoke {
namespace {

constexpr int kBisections = 12;

}  // namespace

struct LevelSetTracer::Impl {
    openvdb::FloatGrid::Ptr levelSet;
    float voxelSize = 0.f;           // m
    double worldToIndex[3][4] = {};  // index = A world + b
    Vec3 boxLo, boxHi;               // index space: where the zero crossings can be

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

    // The first crossing of the index-space ray o + t d (unit d) with t in (0, tEnd] where
    // sign * sdf goes from positive to non-positive.
    bool march(const Vec3& o, const Vec3& d, double tEnd, float sign, double* tHit) const
    {
        double t = 0.0, tb = tEnd;
        if (!clipToBox(o, d, boxLo, boxHi, &t, &tb)) return false;
        Accessor acc = levelSet->getConstUnsafeAccessor();
        float f = sign * sdfVoxels(acc, o + d * float(t));
        while (t < tb) {
            const double tn = std::min(tb, t + double(std::max(0.9f * std::fabs(f), kMinStepVoxels)));
            const float fn = sign * sdfVoxels(acc, o + d * float(tn));
            if (f > 0.f && fn <= 0.f) {
                // Bisection keeps the bracket [a (before), b (after)], then one secant step.
                double a = t, b = tn;
                float fa = f, fb = fn;
                for (int n = 0; n < kBisections; ++n) {
                    const double m = 0.5 * (a + b);
                    const float fm = sign * sdfVoxels(acc, o + d * float(m));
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
        const float len = length(w);
        return len > 0.f ? w / len : Vec3();
    }
};

LevelSetTracer::LevelSetTracer(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
LevelSetTracer::~LevelSetTracer() = default;

std::unique_ptr<LevelSetTracer> LevelSetTracer::load(const std::string& path, const std::string& name,
                                                     const Role& role)
{
    initializeOpenVdb();
    openvdb::GridBase::Ptr base;
    checkVdbStructure(path);
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/false);
        if (!file.hasGrid(name)) return nullptr;
        base = file.readGrid(name);
        file.close();
    } catch (const std::exception& e) {
        throw IoError(path + ": could not read " + role.what + " (" + e.what() + ")");
    }
    openvdb::FloatGrid::Ptr ls = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!ls)
        throw IoError(path + ": " + role.what + " holds " + base->valueType() + " values; " + role.one +
                      " needs a float level set (signed distance in m, negative inside)");
    if (ls->getGridClass() == openvdb::GRID_FOG_VOLUME)
        throw IoError(path + ": " + role.what + " is a fog volume; " + role.one +
                      " needs a level set (signed distance in m, negative inside)");
    if (!(ls->background() > 0.f))
        throw IoError(path + ": " + role.what + " has background " + std::to_string(ls->background()) +
                      "; a level set's background is its positive narrow-band half-width (m)");
    if (!ls->transform().isLinear() || !ls->hasUniformVoxels())
        throw IoError(path + ": " + role.what + " has a non-linear or non-uniform transform; " + role.many +
                      " need cubic voxels");

    auto impl = std::make_unique<Impl>();
    impl->levelSet = ls;
    impl->voxelSize = float(ls->voxelSize()[0]);
    const openvdb::Mat4d inv = solverIndexToWorld(*ls).inverse();  // Y-up either way (vdb_up_axis.h)
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) impl->worldToIndex[r][c] = inv(c, r);  // OpenVDB multiplies row vectors
        impl->worldToIndex[r][3] = inv(3, r);
    }
    const openvdb::CoordBBox box = ls->evalActiveVoxelBoundingBox();
    if (box.empty()) return nullptr;  // no band, no surface
    for (int a = 0; a < 3; ++a) {
        // One voxel beyond the band: trilinear samples there still see its values.
        impl->boxLo[a] = float(box.min()[a] - 1);
        impl->boxHi[a] = float(box.max()[a] + 1);
    }
    return std::unique_ptr<LevelSetTracer>(new LevelSetTracer(std::move(impl)));
}

bool LevelSetTracer::fileHasGrid(const std::string& path, const std::string& name)
{
    initializeOpenVdb();
    checkVdbStructure(path);
    try {
        openvdb::io::File file(path);
        file.open(/*delayLoad=*/true);
        const bool has = file.hasGrid(name);
        file.close();
        return has;
    } catch (const std::exception&) {
        return false;
    }
}

bool LevelSetTracer::trace(const Ray& ray, float tMax, Crossing crossing, float* tWorld, Vec3* normal) const
{
    const Impl& m = *mImpl;
    const Vec3 raw = m.toIndexDirection(ray.dir);
    const float perMetre = length(raw);
    if (!(perMetre > 0.f)) return false;
    const Vec3 o = m.toIndex(ray.origin), d = raw / perMetre;
    const double tEnd = std::isinf(tMax) ? std::numeric_limits<double>::infinity() : double(tMax) * perMetre;
    double t = 0.0;
    if (!m.march(o, d, tEnd, crossing == Crossing::Entering ? 1.f : -1.f, &t)) return false;
    *tWorld = float(t / double(perMetre));
    if (!(*tWorld > 0.f)) return false;
    if (normal) *normal = m.normalAt(o + d * float(double(*tWorld) * double(perMetre)));
    return true;
}

float LevelSetTracer::boxExit(const Ray& ray) const
{
    const Impl& m = *mImpl;
    const Vec3 raw = m.toIndexDirection(ray.dir);
    const float perMetre = length(raw);
    if (!(perMetre > 0.f)) return 0.f;
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    if (!clipToBox(m.toIndex(ray.origin), raw / perMetre, m.boxLo, m.boxHi, &t0, &t1)) return 0.f;
    return float(t1 / double(perMetre));
}

Vec3 LevelSetTracer::outwardNormal(const Vec3& world) const { return mImpl->normalAt(mImpl->toIndex(world)); }

float LevelSetTracer::signedDistance(const Vec3& world) const
{
    Impl::Accessor acc = mImpl->levelSet->getConstUnsafeAccessor();
    return mImpl->sdfVoxels(acc, mImpl->toIndex(world)) * mImpl->voxelSize;
}

float LevelSetTracer::voxelSize() const { return mImpl->voxelSize; }

}  // namespace stoke
