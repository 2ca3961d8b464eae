// A triangle mesh as a narrow-band signed distance field on the simulation grid, dense over the
// mesh's bounding box: the exact distance to the closest triangle within `band` of the surface
// (each triangle visits the cells of its bounding box grown by the band, as Bridson's SDFGen and
// mantaflow's meshSDF do), the sign from the winding number of the surface along +x rows of cell
// centres (so overlapping closed parts, as characters are built, stay solid where they overlap),
// and the closest triangle of each cell in the band. Ties go to the lowest triangle index and
// every cell is written by one task, so the result does not depend on threading.
// OpenVDB's mesh-to-volume gives the same field (tests/test_mesh_collider.cpp checks it) but
// costs about ten times as much on character-sized meshes, re-voxelised every substep.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/core/grid_spec.h"
#include "solver/core/triangle_mesh.h"

namespace stoke {

struct MeshSdf {
    int lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};  // the cell index box, inclusive; empty when lo > hi
    float band = 0.f;                             // m: distances are clamped to [-band, band]
    std::vector<float> distance;                  // m, negative inside, dense over the box (x fastest)
    std::vector<int32_t> closest;                 // the closest triangle within the band, else -1

    bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
    bool contains(int i, int j, int k) const
    {
        return i >= lo[0] && i <= hi[0] && j >= lo[1] && j <= hi[1] && k >= lo[2] && k <= hi[2];
    }
    size_t index(int i, int j, int k) const
    {
        const size_t sx = size_t(hi[0] - lo[0] + 1), sy = size_t(hi[1] - lo[1] + 1);
        return size_t(i - lo[0]) + sx * (size_t(j - lo[1]) + sy * size_t(k - lo[2]));
    }
};

// bandVoxels: the half-width of the band in cells. thickness > 0 (m): the mesh is a shell of that
// thickness, but at least one cell (unsigned distance less half of it), for open surfaces; 0: the
// mesh is closed and its inside is solid.
void buildMeshSdf(const GridSpec& grid, const TriangleMesh& mesh, float bandVoxels, float thickness, MeshSdf* out);

// The closest point to p on triangle (a, b, c) as barycentric weights w (Ericson, Real-Time
// Collision Detection, 5.1.5); returns its squared distance.
double closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double w[3]);

}  // namespace stoke
