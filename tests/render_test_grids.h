// Analytic VDB grids for the renderer's tests, at 1 cm voxels (voxel centres at i h): density
// boxes (a fog volume of 1 inside), level-set spheres (OpenVDB's createLevelSetSphere) and boxes
// (the exact signed distance), and a file of them.
#pragma once

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "solver/core/vec3.h"

namespace stoke_test {

constexpr float kGridVoxel = 0.01f;  // m

inline openvdb::FloatGrid::Ptr densityBoxes(const std::vector<openvdb::CoordBBox>& boxes)
{
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(kGridVoxel));
    g->setName("density");
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    for (const openvdb::CoordBBox& b : boxes) g->fill(b, 1.f, true);
    g->tree().voxelizeActiveTiles();
    return g;
}

inline openvdb::FloatGrid::Ptr sphereLevelSet(const stoke::Vec3& centre, float radius, const std::string& name)
{
    openvdb::FloatGrid::Ptr ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        radius, openvdb::Vec3f(centre.x, centre.y, centre.z), kGridVoxel, /*halfWidth=*/3.f);
    ls->setName(name);
    return ls;
}

// The exact signed distance to the box [lo, hi] (negative inside) as a narrow-band level set,
// three voxels each side.
inline openvdb::FloatGrid::Ptr boxLevelSet(const stoke::Vec3& lo, const stoke::Vec3& hi, const std::string& name)
{
    const float h = kGridVoxel, band = 3.f * h;
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(band);
    g->setTransform(openvdb::math::Transform::createLinearTransform(h));
    g->setName(name);
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    openvdb::FloatGrid::Accessor acc = g->getAccessor();
    const openvdb::Coord a(int(std::floor(lo.x / h)) - 4, int(std::floor(lo.y / h)) - 4, int(std::floor(lo.z / h)) - 4);
    const openvdb::Coord b(int(std::ceil(hi.x / h)) + 4, int(std::ceil(hi.y / h)) + 4, int(std::ceil(hi.z / h)) + 4);
    for (int i = a.x(); i <= b.x(); ++i)
        for (int j = a.y(); j <= b.y(); ++j)
            for (int k = a.z(); k <= b.z(); ++k) {
                const stoke::Vec3 p(float(i) * h, float(j) * h, float(k) * h);
                stoke::Vec3 q;
                for (int c = 0; c < 3; ++c) q[c] = std::fabs(p[c] - 0.5f * (lo[c] + hi[c])) - 0.5f * (hi[c] - lo[c]);
                const stoke::Vec3 qp(std::max(q.x, 0.f), std::max(q.y, 0.f), std::max(q.z, 0.f));
                const float sd = length(qp) + std::min(0.f, std::max(q.x, std::max(q.y, q.z)));
                if (std::fabs(sd) < band)
                    acc.setValueOn(openvdb::Coord(i, j, k), sd);
                else if (sd < 0.f)
                    acc.setValueOff(openvdb::Coord(i, j, k), -band);
            }
    return g;
}

inline void writeGrids(const std::string& path, const openvdb::GridPtrVec& grids)
{
    openvdb::io::File file(path);
    file.write(grids);
    file.close();
}

}  // namespace stoke_test
