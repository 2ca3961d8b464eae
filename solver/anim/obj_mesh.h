// Wavefront OBJ geometry (`v` and `f` records; polygons are fanned into triangles; texture and
// normal indices are ignored; negative indices count back from the last vertex, as the format says).
#pragma once

#include <string>

#include "solver/core/triangle_mesh.h"

namespace stoke {

// Throws SceneError "FILE:LINE: ..." for a file that cannot be read or parsed.
TriangleMesh readObjMesh(const std::string& path);

}  // namespace stoke
