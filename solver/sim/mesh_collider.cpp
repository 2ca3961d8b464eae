#include "solver/sim/mesh_collider.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "solver/anim/gltf_rig.h"
#include "solver/anim/mesh_file.h"
#include "solver/anim/obj_mesh.h"
#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/sim/mesh_sdf.h"

namespace stoke {
namespace {

// Narrow-band half-width in cells each side of the surface: the faces next to a solid cell are
// half a cell from its centre, MacCormack's backtrace reaches about one more, and the `collider`
// cache grid is a level set of three cells each side as OpenVDB's tools expect.
constexpr float kBandVoxels = 3.f;

}  // namespace

struct MeshCollider::Impl {
    GridSpec grid;
    std::string file;
    std::optional<Rig> rig;
    int clip = -1;
    ClipSpec clipSpec;
    std::vector<Vec3d> objPositions;  // a static OBJ's vertices
    ColliderAnimation animation;
    float thickness = 0.f;

    TriangleMesh mesh;               // posed at the end of the substep
    std::vector<Vec3d> velocity;     // per vertex, m/s, over the substep
    std::vector<uint32_t> ringStart, ringTriangles;  // the triangles around each vertex

    MeshSdf sdf;  // the distance field and closest triangle per cell, dense over the mesh's box

    float sample(int i, int j, int k) const
    {
        return sdf.contains(i, j, k) ? sdf.distance[sdf.index(i, j, k)] : sdf.band;
    }

    void voxelize();
};

MeshCollider::MeshCollider(const ColliderSpec& spec, const GridSpec& grid, double t) : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    m.grid = grid;
    m.file = spec.meshFile;
    m.animation = spec.animation;
    m.thickness = spec.thickness;
    if (meshFileKind(spec.meshFile) != MeshFileKind::Obj) {  // the loader admits .obj, .gltf, .glb
        m.rig = Rig::load(spec.meshFile);
        m.mesh.triangles = m.rig->restMesh().triangles;
        if (spec.clip) {
            m.clipSpec = *spec.clip;
            m.clip = m.rig->findClip(spec.clip->name);
            if (m.clip < 0) throw SceneError(spec.meshFile + ": no animation clip named \"" + spec.clip->name + "\"");
        }
    } else {
        TriangleMesh obj = readObjMesh(spec.meshFile);
        m.objPositions = std::move(obj.positions);
        m.mesh.triangles = std::move(obj.triangles);
    }
    // Vertex-to-triangle adjacency (CSR), for choosing the closest triangle deterministically.
    const size_t nv = m.rig ? m.rig->restMesh().positions.size() : m.objPositions.size();
    m.ringStart.assign(nv + 1, 0);
    for (const auto& tri : m.mesh.triangles)
        for (uint32_t v : tri) ++m.ringStart[v + 1];
    for (size_t v = 0; v < nv; ++v) m.ringStart[v + 1] += m.ringStart[v];
    m.ringTriangles.resize(m.ringStart[nv]);
    std::vector<uint32_t> fill(m.ringStart.begin(), m.ringStart.end() - 1);
    for (size_t f = 0; f < m.mesh.triangles.size(); ++f)
        for (uint32_t v : m.mesh.triangles[f]) m.ringTriangles[fill[v]++] = uint32_t(f);
    update(t, 0.0);
}

MeshCollider::~MeshCollider() = default;

void MeshCollider::poseAt(double t, std::vector<Vec3d>* positions) const
{
    const Impl& m = *mImpl;
    if (m.rig) {
        const double clipTime = m.clipSpec.offsetSeconds + m.clipSpec.speed * t;
        m.rig->pose(m.clip, m.clip >= 0 ? clipTime : 0.0, positions);
    } else {
        *positions = m.objPositions;
    }
    if (!m.animation.keys.empty()) {
        const RigidPose pose = samplePose(m.animation, t);
        for (Vec3d& p : *positions) p = pose.apply(p);
    }
}

bool MeshCollider::moves() const { return mImpl->clip >= 0 || !mImpl->animation.keys.empty(); }

void MeshCollider::update(double t, double dt)
{
    Impl& m = *mImpl;
    std::vector<Vec3d> before;
    const bool first = m.mesh.positions.empty();
    if (dt > 0.0) poseAt(t - dt, &before);
    poseAt(t, &m.mesh.positions);
    m.velocity.assign(m.mesh.positions.size(), Vec3d{});
    if (dt > 0.0)
        for (size_t v = 0; v < before.size(); ++v) {
            const Vec3d& a = before[v];
            const Vec3d& b = m.mesh.positions[v];
            m.velocity[v] = {(b.x - a.x) / dt, (b.y - a.y) / dt, (b.z - a.z) / dt};
        }
    if (first || moves()) m.voxelize();
}

void MeshCollider::Impl::voxelize() { buildMeshSdf(grid, mesh, kBandVoxels, thickness, &sdf); }

float MeshCollider::signedDistance(const Vec3& world) const
{
    const Impl& m = *mImpl;
    const Vec3 q = m.grid.worldToCellIndex(world);
    const int i = int(std::floor(q.x)), j = int(std::floor(q.y)), k = int(std::floor(q.z));
    const MeshSdf& f = m.sdf;
    if (i + 1 < f.lo[0] || i > f.hi[0] || j + 1 < f.lo[1] || j > f.hi[1] || k + 1 < f.lo[2] || k > f.hi[2])
        return f.band;
    const float fx = q.x - float(i), fy = q.y - float(j), fz = q.z - float(k);
    auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
    auto row = [&](int jj, int kk) { return lerp(m.sample(i, jj, kk), m.sample(i + 1, jj, kk), fx); };
    return lerp(lerp(row(j, k), row(j + 1, k), fy), lerp(row(j, k + 1), row(j + 1, k + 1), fy), fz);
}

Vec3 MeshCollider::velocityAt(const Vec3& world) const
{
    const Impl& m = *mImpl;
    const MeshSdf& f = m.sdf;
    if (f.empty()) return {};
    // Candidates: the closest triangles of the eight cells around the point and the triangles
    // around the best of them. The true closest triangle of a point within a cell of the surface is
    // among them unless the mesh is much finer than the grid, and then the next best lies within
    // a fraction of a cell of it, where the velocity differs by as little.
    const Vec3 q = m.grid.worldToCellIndex(world);
    const int i0 = int(std::floor(q.x)), j0 = int(std::floor(q.y)), k0 = int(std::floor(q.z));
    int32_t seeds[8];
    int count = 0;
    for (int c = 0; c < 8; ++c) {
        const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
        if (!f.contains(i, j, k)) continue;
        const int32_t s = f.closest[f.index(i, j, k)];
        if (s >= 0 && std::find(seeds, seeds + count, s) == seeds + count) seeds[count++] = s;
    }
    if (count == 0) return {};

    // The best of the seeds, then the triangles around its vertices. Ties go to the lowest
    // triangle index, so the answer does not depend on the visiting order.
    const Vec3d p{world.x, world.y, world.z};
    double best = std::numeric_limits<double>::infinity(), w[3] = {0, 0, 0};
    uint32_t bestTri = 0;
    auto consider = [&](uint32_t tri) {
        const auto& t = m.mesh.triangles[tri];
        double bw[3];
        const double d2 =
            closestPointOnTriangle(p, m.mesh.positions[t[0]], m.mesh.positions[t[1]], m.mesh.positions[t[2]], bw);
        if (d2 < best || (d2 == best && tri < bestTri)) {
            best = d2;
            bestTri = tri;
            std::copy(bw, bw + 3, w);
        }
    };
    for (int s = 0; s < count; ++s) consider(uint32_t(seeds[s]));
    const auto seedTri = m.mesh.triangles[bestTri];
    for (uint32_t v : seedTri)
        for (uint32_t r = m.ringStart[v]; r < m.ringStart[v + 1]; ++r) consider(m.ringTriangles[r]);
    const auto& t = m.mesh.triangles[bestTri];
    Vec3d u;
    for (int c = 0; c < 3; ++c) {
        const Vec3d& vv = m.velocity[t[size_t(c)]];
        u.x += w[c] * vv.x;
        u.y += w[c] * vv.y;
        u.z += w[c] * vv.z;
    }
    return Vec3(float(u.x), float(u.y), float(u.z));
}

float MeshCollider::maxSpeed(double t0, double t1) const
{
    if (!moves()) return 0.f;
    // Eight sub-intervals follow the clip's and the keys' accelerations closely enough for
    // choosing a substep.
    constexpr int kPieces = 8;
    const double h = (t1 - t0) / kPieces;
    if (!(h > 0.0)) return 0.f;
    std::vector<Vec3d> a, b;
    poseAt(t0, &a);
    double best = 0.0;
    for (int n = 1; n <= kPieces; ++n) {
        poseAt(t0 + h * n, &b);
        for (size_t v = 0; v < a.size(); ++v) {
            const double dx = b[v].x - a[v].x, dy = b[v].y - a[v].y, dz = b[v].z - a[v].z;
            best = std::max(best, dx * dx + dy * dy + dz * dz);
        }
        a.swap(b);
    }
    return float(std::sqrt(best) / h);
}

void MeshCollider::cellBounds(const GridSpec&, int lo[3], int hi[3]) const
{
    std::copy(mImpl->sdf.lo, mImpl->sdf.lo + 3, lo);
    std::copy(mImpl->sdf.hi, mImpl->sdf.hi + 3, hi);
}

const TriangleMesh* MeshCollider::posedMesh() const { return &mImpl->mesh; }

}  // namespace stoke
