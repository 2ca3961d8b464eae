// Mesh colliders: the narrow-band distance field against the analytic sphere and against
// OpenVDB's mesh-to-volume on the Blender arm, overlapping parts, thin shells that no face path
// crosses, the solid's velocity from rigid keys and from skinned vertices, a run with the arm
// (no smoke inside the solid, divergence-free, the `collider` level set and the posed meshes
// cached, the same bytes twice), a thin plate that sweeps a smoke layer without leaking,
// emitting colliders, capsules, and the loader's messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <queue>

#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/tools/MeshToVolume.h>

#include "solver/anim/gltf_rig.h"
#include "solver/anim/obj_mesh.h"
#include "solver/core/errors.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/mesh_collider.h"
#include "solver/sim/mesh_sdf.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#include "tests/run_test_support.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kData = std::string(STOKE_SOURCE_DIR) + "/tests/data/";

// A closed UV sphere with outward-facing triangles.
TriangleMesh uvSphere(Vec3d c, double r, int slices, int stacks)
{
    TriangleMesh m;
    m.positions.push_back({c.x, c.y + r, c.z});
    for (int s = 1; s < stacks; ++s) {
        const double phi = kPi * s / stacks;
        for (int l = 0; l < slices; ++l) {
            const double th = 2 * kPi * l / slices;
            m.positions.push_back({c.x + r * std::sin(phi) * std::cos(th), c.y + r * std::cos(phi),
                                   c.z + r * std::sin(phi) * std::sin(th)});
        }
    }
    m.positions.push_back({c.x, c.y - r, c.z});
    const uint32_t south = uint32_t(m.positions.size() - 1);
    auto ring = [&](int s, int l) { return uint32_t(1 + (s - 1) * slices + (l % slices)); };
    for (int l = 0; l < slices; ++l) m.triangles.push_back({0, ring(1, l + 1), ring(1, l)});
    for (int s = 1; s + 1 < stacks; ++s)
        for (int l = 0; l < slices; ++l) {
            m.triangles.push_back({ring(s, l), ring(s, l + 1), ring(s + 1, l)});
            m.triangles.push_back({ring(s, l + 1), ring(s + 1, l + 1), ring(s + 1, l)});
        }
    for (int l = 0; l < slices; ++l) m.triangles.push_back({south, ring(stacks - 1, l), ring(stacks - 1, l + 1)});
    return m;
}

// A closed axis-aligned box mesh, outward-facing.
TriangleMesh boxMesh(Vec3d lo, Vec3d hi)
{
    TriangleMesh m;
    for (int c = 0; c < 8; ++c) m.positions.push_back({c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z});
    const uint32_t q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (const auto& f : q) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
    }
    return m;
}

void writeObj(const std::string& path, const TriangleMesh& m)
{
    std::ofstream os(path);
    os.precision(9);
    for (const Vec3d& p : m.positions) os << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    for (const auto& t : m.triangles) os << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

GridSpec cubeGrid(int n, float size, Vec3 origin = Vec3(0.f, 0.f, 0.f)) { return {n, n, n, size / float(n), origin}; }

TEST(MeshSdfTest, SphereMeshMatchesTheAnalyticDistance)
{
    const GridSpec g = cubeGrid(32, 1.f);
    const double r = 0.3;
    const TriangleMesh m = uvSphere({0.5, 0.5, 0.5}, r, 96, 48);
    MeshSdf sdf;
    buildMeshSdf(g, m, 3.f, 0.f, &sdf);
    ASSERT_FALSE(sdf.empty());
    // The facets sit inside the true sphere by at most its sagitta, r (1 - cos(pi / 48)) = 0.0021 h.
    double worst = 0.0;
    int wrongSign = 0;
    for (int k = sdf.lo[2]; k <= sdf.hi[2]; ++k)
        for (int j = sdf.lo[1]; j <= sdf.hi[1]; ++j)
            for (int i = sdf.lo[0]; i <= sdf.hi[0]; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                const double exact =
                    std::sqrt(std::pow(p.x - 0.5, 2) + std::pow(p.y - 0.5, 2) + std::pow(p.z - 0.5, 2)) - r;
                const double d = sdf.distance[sdf.index(i, j, k)];
                if (std::fabs(exact) < 2.5 * g.dx) worst = std::max(worst, std::fabs(d - exact));
                if (std::fabs(exact) > 0.05 * g.dx && (d < 0) != (exact < 0)) ++wrongSign;
                if (std::fabs(exact) > 3.5 * g.dx) {
                    EXPECT_FLOAT_EQ(std::fabs(d), sdf.band) << i << ' ' << j << ' ' << k;
                }
            }
    EXPECT_LT(worst, 0.01 * g.dx) << "largest error in the band, m";
    EXPECT_EQ(0, wrongSign);
}

TEST(MeshSdfTest, AgreesWithOpenVdbMeshToVolumeOnTheBlenderArm)
{
    const Rig rig = Rig::load(kData + "arm_wave.gltf");
    TriangleMesh arm = rig.restMesh();
    rig.pose(rig.findClip("Wave"), 0.5, &arm.positions);
    const GridSpec g{20, 40, 50, 0.025f, Vec3(-0.25f, -0.25f, -0.3f)};
    MeshSdf mine;
    buildMeshSdf(g, arm, 3.f, 0.f, &mine);

    openvdb::initialize();
    const double h = g.dx;
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
    xform->postTranslate(openvdb::Vec3d(g.origin.x + 0.5 * h, g.origin.y + 0.5 * h, g.origin.z + 0.5 * h));
    std::vector<openvdb::Vec3s> points;  // mesh-to-volume takes index-space points
    for (const Vec3d& p : arm.positions) points.push_back(xform->worldToIndex(openvdb::Vec3d(p.x, p.y, p.z)));
    std::vector<openvdb::Vec3I> tris;
    for (const auto& t : arm.triangles) tris.emplace_back(t[0], t[1], t[2]);
    openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(points, tris);
    const openvdb::FloatGrid::Ptr vdb = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
        mesh, *xform, 3.f, 3.f, openvdb::tools::DISABLE_RENORMALIZATION);
    const auto acc = vdb->getConstAccessor();

    double worst = 0.0;
    size_t compared = 0, signDisagree = 0, solid = 0, theirSolid = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const float theirs = acc.getValue(openvdb::Coord(i, j, k));
                const float ours = mine.contains(i, j, k) ? mine.distance[mine.index(i, j, k)] : mine.band;
                if (ours < 0.f) ++solid;
                if (theirs < 0.f) ++theirSolid;
                // Near the surface both are the exact distance to the closest triangle; further out
                // OpenVDB grows the band from neighbours' closest triangles, an upper bound.
                if (std::fabs(theirs) < 1.5f * g.dx) {
                    // Magnitudes: inside the fold of the skin at the bent elbow, where the surface
                    // passes through itself, the winding number counts the fold as solid and
                    // OpenVDB's flood fill as outside; the sign check below is away from it.
                    worst = std::max(worst, double(std::fabs(std::fabs(ours) - std::fabs(theirs))));
                    ++compared;
                } else if (std::fabs(theirs) < 2.5f * g.dx) {
                    EXPECT_LE(std::fabs(ours), std::fabs(theirs) + 1e-3f * g.dx) << i << ' ' << j << ' ' << k;
                }
                if (std::fabs(theirs) > 0.5f * g.dx && (ours < 0.f) != (theirs < 0.f)) ++signDisagree;
            }
    EXPECT_GT(compared, 1000u);
    EXPECT_LT(worst, 1e-3 * g.dx) << "largest difference within 1.5 cells of the surface, m";
    EXPECT_EQ(0u, signDisagree) << "cells over half a cell from the surface with opposite signs";
    EXPECT_NEAR(double(solid), double(theirSolid), 0.01 * double(theirSolid)) << "solid cells";
    // The tube (radius 0.08 m, 1 m long, 16-sided) holds at most pi r^2 L: 1287 cells of 25 mm.
    EXPECT_NEAR(double(solid), 1287.0 * 0.95, 0.05 * 1287.0);
}

TEST(MeshSdfTest, OverlappingClosedPartsStaySolidWhereTheyOverlap)
{
    const GridSpec g = cubeGrid(24, 1.2f);
    TriangleMesh m = boxMesh({0.2, 0.2, 0.2}, {0.7, 0.7, 0.7});
    const TriangleMesh b = boxMesh({0.5, 0.4, 0.4}, {1.0, 0.9, 0.9});
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (auto t : b.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    MeshSdf sdf;
    buildMeshSdf(g, m, 3.f, 0.f, &sdf);
    auto at = [&](double x, double y, double z) {
        const Vec3 q = g.worldToCellIndex(Vec3(float(x), float(y), float(z)));
        return sdf.distance[sdf.index(int(std::lround(q.x)), int(std::lround(q.y)), int(std::lround(q.z)))];
    };
    EXPECT_LT(at(0.6, 0.55, 0.55), 0.f) << "inside both boxes";
    EXPECT_LT(at(0.3, 0.3, 0.3), 0.f) << "inside the first only";
    EXPECT_LT(at(0.9, 0.8, 0.8), 0.f) << "inside the second only";
    EXPECT_GT(at(0.9, 0.3, 0.3), 0.f) << "outside both";
}

TEST(MeshSdfTest, ThinOpenPlateWithThicknessLeavesNoFacePathAcrossIt)
{
    // An open quad, oblique to every axis, far thinner than a cell: its shell is made one cell
    // thick, so no face-connected path of fluid cells goes from x = 0 to x = 1.
    const GridSpec g = cubeGrid(24, 1.f);
    TriangleMesh plate;
    const double slope[2] = {0.3, -0.2};
    for (int c = 0; c < 4; ++c) {
        const double y = c & 1 ? 1.2 : -0.2, z = c & 2 ? 1.2 : -0.2;
        plate.positions.push_back({0.5 + slope[0] * (y - 0.5) + slope[1] * (z - 0.5), y, z});
    }
    plate.triangles = {{0, 1, 3}, {0, 3, 2}};
    MeshSdf sdf;
    buildMeshSdf(g, plate, 3.f, 0.002f, &sdf);
    auto solid = [&](int i, int j, int k) { return sdf.contains(i, j, k) && sdf.distance[sdf.index(i, j, k)] < 0.f; };
    std::vector<char> seen(g.cellCount(), 0);
    std::queue<std::array<int, 3>> todo;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            if (!solid(0, j, k)) todo.push({0, j, k}), seen[size_t(j * g.nx + k * g.nx * g.ny)] = 1;
    bool crossed = false;
    while (!todo.empty()) {
        const auto c = todo.front();
        todo.pop();
        crossed |= c[0] == g.nx - 1;
        for (int d = 0; d < 6; ++d) {
            std::array<int, 3> n = c;
            n[size_t(d / 2)] += d % 2 ? 1 : -1;
            if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= g.nx || n[1] >= g.ny || n[2] >= g.nz) continue;
            const size_t id = size_t(n[0] + g.nx * (n[1] + g.ny * n[2]));
            if (seen[id] || solid(n[0], n[1], n[2])) continue;
            seen[id] = 1;
            todo.push(n);
        }
    }
    EXPECT_FALSE(crossed);
}

class MeshColliderTest : public test::RunDirTest {};

TEST_F(MeshColliderTest, RigidKeysGiveTheSolidsVelocity)
{
    const std::string obj = dir("cube.obj");
    writeObj(obj, boxMesh({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}));
    ColliderSpec spec;
    spec.meshFile = obj;
    // Half a turn about z each second, while moving along x at 0.4 m/s.
    for (int n = 0; n <= 4; ++n) {
        TransformKey k;
        k.timeSeconds = n * 0.25;
        k.translate = Vec3(0.3f + 0.1f * float(n), 0.5f, 0.5f);
        const Quaternion q = quaternionFromAxisAngle({0, 0, 1}, kPi * 0.5 * n * 0.25 * 2);
        k.rotate[0] = q.w, k.rotate[1] = q.x, k.rotate[2] = q.y, k.rotate[3] = q.z;
        spec.animation.keys.push_back(k);
    }
    const GridSpec g = cubeGrid(32, 1.f);
    MeshCollider c(spec, g, 0.4);
    const double dt = 1e-3;
    c.update(0.5, dt);
    // At a point p near the surface the material velocity is U + omega x (p - centre); p is within
    // a cell of its closest surface point, so the two differ by at most omega h.
    const double omega = kPi;  // rad/s
    int checked = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                if (std::fabs(c.signedDistance(p)) > g.dx) continue;
                const Vec3 u = c.velocityAt(p);
                const double rx = p.x - 0.5, ry = p.y - 0.5;
                EXPECT_NEAR(u.x, 0.4 - omega * ry, omega * g.dx + 1e-3);
                EXPECT_NEAR(u.y, omega * rx, omega * g.dx + 1e-3);
                EXPECT_NEAR(u.z, 0.0, 1e-4);
                ++checked;
            }
    EXPECT_GT(checked, 100);
}

TEST(MeshColliderSkinned, VelocityAtAVertexIsThatVertexsMotion)
{
    ColliderSpec spec;
    spec.meshFile = kData + "arm_wave.gltf";
    spec.clip = ClipSpec{"Wave", 0.0, 1.0};
    const GridSpec g{20, 40, 50, 0.025f, Vec3(-0.25f, -0.25f, -0.3f)};
    MeshCollider c(spec, g, 0.45);
    const double t = 0.5, dt = 1.0 / 96.0;
    c.update(t, dt);
    std::vector<Vec3d> a, b;
    c.poseAt(t - dt, &a);
    c.poseAt(t, &b);
    size_t fastest = 0;
    double top = 0.0;
    for (size_t v = 0; v < a.size(); ++v) {
        const double d = std::hypot(b[v].x - a[v].x, b[v].y - a[v].y, b[v].z - a[v].z);
        if (d > top) top = d, fastest = v;
    }
    ASSERT_GT(top / dt, 0.1) << "the arm moves";
    const Vec3 u = c.velocityAt(Vec3(float(b[fastest].x), float(b[fastest].y), float(b[fastest].z)));
    // The arm's triangles are a fifth of a cell across: the closest triangle is searched among the
    // neighbours of the cells' closest ones, and may be a near neighbour of the vertex's own,
    // whose velocity differs by a fraction of a percent of the speed.
    EXPECT_NEAR(u.x, (b[fastest].x - a[fastest].x) / dt, 0.01 * top / dt);
    EXPECT_NEAR(u.y, (b[fastest].y - a[fastest].y) / dt, 0.01 * top / dt);
    EXPECT_NEAR(u.z, (b[fastest].z - a[fastest].z) / dt, 0.01 * top / dt);
    EXPECT_GT(c.maxSpeed(t - dt, t), 0.99 * float(top / dt));
}

// scenes/arm_through_smoke.json at 40 mm cells, over frames 10 to 13 of the wave.
Scene coarseArm()
{
    Scene sc = loadScene(std::string(STOKE_SOURCE_DIR) + "/scenes/arm_through_smoke.json");
    sc.grid = {15, 30, 35, 0.04f, sc.grid.origin};
    sc.time.startFrame = 10;
    sc.time.endFrame = 13;
    for (Source& s : sc.sources) s.startFrame = 10, s.endFrame = 13;
    sc.output.colliderMeshes = true;
    return sc;
}

TEST_F(MeshColliderTest, ArmRunKeepsSmokeOutOfTheSolidAndCachesTheCollider)
{
    const Scene sc = coarseArm();
    RunOptions run;
    run.outDir = dir("a");
    runSimulation(sc, run);
    RunOptions again = run;
    again.outDir = dir("b");
    runSimulation(sc, again);

    const GridSpec& g = sc.grid;
    const Rig rig = Rig::load(kData + "arm_wave.gltf");
    for (const nlohmann::json& st : test::readStats(dir("a")))
        EXPECT_LT(st["divergence_max"].get<double>(), 1e-3) << "frame " << st["frame"];
    for (int f = 10; f <= 13; ++f) {
        const std::string vdb = cacheFramePath(dir("a"), sc.name, f);
        EXPECT_EQ(test::readBytes(vdb), test::readBytes(cacheFramePath(dir("b"), sc.name, f))) << "frame " << f;
        const Array3f collider = readVdbFloatGrid(vdb, "collider", g);
        const Array3f density = readVdbFloatGrid(vdb, "density", g);
        size_t inside = 0;
        for (size_t n = 0; n < g.cellCount(); ++n)
            if (collider[n] < 0.f) {
                ++inside;
                EXPECT_EQ(0.f, density[n]) << "smoke inside the arm, frame " << f;
            }
        EXPECT_GT(inside, 100u);
        // The posed mesh beside the cache is the rig's pose at the frame's end, t = f / fps.
        const TriangleMesh posed = readObjMesh(meshFramePath(dir("a"), sc.name + "_arm", f));
        std::vector<Vec3d> want;
        rig.pose(rig.findClip("Wave"), double(f) / 24.0, &want);
        ASSERT_EQ(want.size(), posed.positions.size());
        double worst = 0.0;
        for (size_t v = 0; v < want.size(); ++v)
            worst = std::max(worst, std::hypot(want[v].x - posed.positions[v].x, want[v].y - posed.positions[v].y,
                                               want[v].z - posed.positions[v].z));
        EXPECT_LT(worst, 1e-6) << "frame " << f;
    }
    // The grid is a level set that OpenVDB and the DCCs read as one.
    openvdb::initialize();
    openvdb::io::File file(cacheFramePath(dir("a"), sc.name, 13));
    file.open();
    const openvdb::GridBase::Ptr grid = file.readGrid("collider");
    EXPECT_EQ(openvdb::GRID_LEVEL_SET, grid->getGridClass());
    EXPECT_NEAR(3.0 * g.dx, openvdb::gridPtrCast<openvdb::FloatGrid>(grid)->background(), 1e-7);
}

TEST_F(MeshColliderTest, ThinFastPlateSweepsASmokeLayerWithoutLeaking)
{
    // A plate 2 mm thick (a twelfth of a cell), an open quad spanning the tube, moves along x at
    // 2 cells per frame-CFL substep; the substep planner keeps it within a cell a substep and the
    // shell is at least a cell thick, so the smoke ahead of it is pushed out of the x+ face and
    // the swept tube behind it fills with clean air from x-.
    const std::string obj = dir("plate.obj");
    {
        std::ofstream os(obj);
        os << "v 0 -0.1 -0.1\nv 0 0.6 -0.1\nv 0 0.6 0.6\nv 0 -0.1 0.6\nf 1 2 3 4\n";
    }
    const std::string scenePath = dir("plate.json");
    std::ofstream(scenePath) << R"({
      "name": "plate",
      "domain": {"min": [0, 0, 0], "max": [1.2, 0.5, 0.5], "voxel_size": 0.025,
                 "boundary": {"default": {"type": "wall"}, "x-": {"type": "open"}, "x+": {"type": "open"}}},
      "time": {"fps": 24, "start_frame": 1, "end_frame": 14, "cfl": 2.0, "max_substeps": 40},
      "gas": {"buoyancy": {"density": 0, "temperature": 0}, "vorticity": 0},
      "sources": [{"shape": {"type": "box", "min": [0.35, 0, 0], "max": [0.6, 0.5, 0.5]},
                    "density": 24, "frames": [1, 1]}],
      "colliders": [{"name": "plate", "shape": {"type": "mesh", "file": "plate.obj"}, "thickness": 0.002,
                     "animation": {"keys": [{"time": 0.0417, "translate": [0.1, 0, 0]},
                                            {"time": 0.5833, "translate": [0.9, 0, 0]}]}}]
    })";
    const Scene sc = loadScene(scenePath);
    EXPECT_NEAR(0.8 / 0.5416, double(SmokeSolver(sc).speedBound(2)) / 2.0, 0.02)
        << "the plate's speed, times the CFL number";
    RunOptions run;
    run.outDir = dir("out");
    runSimulation(sc, run);
    const GridSpec& g = sc.grid;
    const Array3f first = readVdbFloatGrid(cacheFramePath(dir("out"), sc.name, 1), "density", g);
    const Array3f last = readVdbFloatGrid(cacheFramePath(dir("out"), sc.name, 14), "density", g);
    double total = 0.0, behind = 0.0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                total += first(i, j, k);
                // The plate ends at x = 0.9 m: the swept region behind it, clear of the wall by a cell.
                if (g.cellCentreWorld(i, j, k).x < 0.85f) behind += last(i, j, k);
            }
    ASSERT_GT(total, 0.0);
    EXPECT_LT(behind / total, 0.01) << "fraction of the smoke left behind the plate";
}

TEST(ColliderEmit, ASphereEmitsInAShellJustOutsideItsSurface)
{
    Scene sc = parseScene(R"({
      "domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [20, 20, 20]},
      "time": {"fps": 24, "end_frame": 1},
      "colliders": [{"shape": {"type": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.2},
                     "emit": {"density": 10, "temperature": 600}}]
    })", "emit.json");
    SmokeSolver s(sc);
    const float dt = 0.01f;
    s.step(dt, dt, 1);
    const GridSpec& g = sc.grid;
    double total = 0.0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                const float d = length(p - Vec3(0.5f, 0.5f, 0.5f)) - 0.2f;
                const float rho = s.density()(i, j, k);
                if (d < 0.f) {
                    EXPECT_EQ(0.f, rho) << "inside the solid";
                }
                if (d > 2.5f * g.dx) {
                    EXPECT_LT(rho, 1e-3f) << "far from the surface";
                }
                total += rho;
            }
    // A shell one cell thick outside a sphere of radius 0.2 m: 4 pi r^2 h of 10 units/s for 0.01 s,
    // carried a little by the step's own buoyant flow.
    const double shell = 4.0 * kPi * 0.2 * 0.2 * g.dx * std::pow(g.dx, 0);
    EXPECT_NEAR(total * std::pow(g.dx, 3), shell * 10.0 * dt, 0.25 * shell * 10.0 * dt);
}

TEST(CapsuleShape, SignedDistanceToASegmentLessTheRadius)
{
    Shape c;
    c.type = ShapeType::Capsule;
    c.a = Vec3(0.f, 0.f, 0.f);
    c.b = Vec3(1.f, 0.f, 0.f);
    c.radius = 0.25f;
    EXPECT_NEAR(-0.25, c.signedDistance(Vec3(0.5f, 0.f, 0.f)), 1e-7);
    EXPECT_NEAR(0.25, c.signedDistance(Vec3(0.5f, 0.5f, 0.f)), 1e-7);
    EXPECT_NEAR(0.75, c.signedDistance(Vec3(2.f, 0.f, 0.f)), 1e-7) << "beyond an end: the cap";
    EXPECT_NEAR(0.25, c.signedDistance(Vec3(-0.3f, 0.4f, 0.f)), 1e-6);
    Vec3 lo, hi;
    c.bounds(&lo, &hi);
    EXPECT_FLOAT_EQ(-0.25f, lo.x);
    EXPECT_FLOAT_EQ(1.25f, hi.x);
}

std::string sceneError(const std::string& text, const std::string& path)
{
    try {
        parseScene(text, path);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "no error";
}

TEST_F(MeshColliderTest, LoaderNamesTheMeshFileInItsMessages)
{
    const std::string scenePath = dir("s.json");
    const std::string head = R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1], "resolution": [8, 8, 8]},
                                  "colliders": [)";
    fs::copy_file(kData + "arm_wave.gltf", dir("arm.gltf"));
    writeObj(dir("cube.obj"), boxMesh({0.2, 0.2, 0.2}, {0.4, 0.4, 0.4}));
    std::ofstream(dir("static.gltf")) << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"byteLength": 36, "uri": ")"
                                    "data:application/octet-stream;base64,"
                                    "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"
                                    R"("}]})";

    EXPECT_EQ(scenePath + ": /colliders/0/shape/file: no such mesh file " + dir("missing.gltf"),
              sceneError(head + R"({"shape": {"type": "mesh", "file": "missing.gltf"}}]})", scenePath));
    EXPECT_EQ(scenePath + ": /colliders/0/clip/name: " + dir("arm.gltf") +
                  " has no animation clip named \"Walk\" (it has \"Wave\")",
              sceneError(head + R"({"shape": {"type": "mesh", "file": "arm.gltf"}, "clip": {"name": "Walk"}}]})",
                         scenePath));
    EXPECT_EQ(
        scenePath + ": /colliders/0/clip: " + dir("static.gltf") + " has no skin, so clip \"Wave\" cannot pose it",
        sceneError(head + R"({"shape": {"type": "mesh", "file": "static.gltf"}, "clip": {"name": "Wave"}}]})",
                   scenePath));
    EXPECT_EQ(scenePath + ": /colliders/0/clip: " + dir("cube.obj") +
                  " is an OBJ mesh, which has no skin or clips: a clip needs glTF",
              sceneError(head + R"({"shape": {"type": "mesh", "file": "cube.obj"}, "clip": {"name": "Wave"}}]})",
                         scenePath));
    EXPECT_EQ(
        scenePath + ": /colliders/0/clip: a clip poses a glTF mesh: give the collider a shape {\"type\": \"mesh\"}",
        sceneError(head + R"({"shape": {"type": "sphere", "center": [0.5, 0.5, 0.5], "radius": 0.1},
                                   "clip": {"name": "Wave"}}]})",
                   scenePath));
    std::ofstream(dir("broken.obj")) << "v 0 0 0\nf 1 2 3\n";
    EXPECT_EQ(scenePath + ": /colliders/0/shape/file: " + dir("broken.obj") +
                  ":2: vertex index 2 is out of range (1 vertices so far)",
              sceneError(head + R"({"shape": {"type": "mesh", "file": "broken.obj"}}]})", scenePath));
}

}  // namespace
}  // namespace stoke
