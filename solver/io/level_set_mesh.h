// A level set (cell-centred signed distance, m, negative inside) meshed with OpenVDB's
// volume-to-mesh (dual contouring of the zero crossing), with per-vertex normals from the level
// set's gradient: the liquid surface as Blender and Houdini import it. OpenVDB stays in the .cpp.
#pragma once

#include <vector>

#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/triangle_mesh.h"

namespace stoke {

// band (m): the level set's half-width (values at +-band are outside the band).
TriangleMesh levelSetToMesh(const GridSpec& grid, const Array3f& phi, float band, std::vector<Vec3>* normals);

}  // namespace stoke
