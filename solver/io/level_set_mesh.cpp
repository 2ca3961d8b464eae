#include "solver/io/level_set_mesh.h"

#include <cmath>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "solver/io/openvdb_init.h"

namespace stoke {

TriangleMesh levelSetToMesh(const GridSpec& g, const Array3f& phi, float band, std::vector<Vec3>* normals)
{
    initializeOpenVdb();
    const double h = g.dx;
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
    xform->postTranslate(openvdb::Vec3d(g.origin.x + 0.5 * h, g.origin.y + 0.5 * h, g.origin.z + 0.5 * h));
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(band);
    grid->setTransform(xform);
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    {
        auto acc = grid->getAccessor();
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const float v = phi(i, j, k);
                    if (std::fabs(v) < band) acc.setValue(openvdb::Coord(i, j, k), v);
                }
    }
    openvdb::tools::signedFloodFill(grid->tree());
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> tris;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*grid, points, tris, quads, 0.0, 0.0);

    TriangleMesh mesh;
    mesh.positions.reserve(points.size());
    for (const openvdb::Vec3s& p : points) mesh.positions.push_back({p.x(), p.y(), p.z()});
    // OpenVDB winds its faces so that they face the negative (inside) side; OBJ readers expect
    // counter-clockwise faces seen from outside, so the order is reversed.
    for (const openvdb::Vec3I& t : tris) mesh.triangles.push_back({t[2], t[1], t[0]});
    for (const openvdb::Vec4I& q : quads) {
        mesh.triangles.push_back({q[3], q[2], q[1]});
        mesh.triangles.push_back({q[3], q[1], q[0]});
    }
    if (normals) {
        normals->resize(mesh.positions.size());
        const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sample(*grid);
        for (size_t v = 0; v < points.size(); ++v) {
            const openvdb::Vec3d p = points[v];
            const double e = 0.5 * h;
            openvdb::Vec3d n(
                sample.wsSample(p + openvdb::Vec3d(e, 0, 0)) - sample.wsSample(p - openvdb::Vec3d(e, 0, 0)),
                sample.wsSample(p + openvdb::Vec3d(0, e, 0)) - sample.wsSample(p - openvdb::Vec3d(0, e, 0)),
                sample.wsSample(p + openvdb::Vec3d(0, 0, e)) - sample.wsSample(p - openvdb::Vec3d(0, 0, e)));
            const double len = n.length();
            (*normals)[v] =
                len > 0.0 ? Vec3(float(n.x() / len), float(n.y() / len), float(n.z() / len)) : Vec3(0.f, 1.f, 0.f);
        }
    }
    return mesh;
}

}  // namespace stoke
