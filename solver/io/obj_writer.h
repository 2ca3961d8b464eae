// Writing a triangle mesh as Wavefront OBJ (what Blender, Houdini and every DCC import), with
// per-vertex normals when given, atomically (atomic_file.h) so a killed run leaves no half mesh.
#pragma once

#include <string>
#include <vector>

#include "solver/core/triangle_mesh.h"
#include "solver/core/vec3.h"

namespace stoke {

// Throws IoError naming `path`. normals: empty, or one unit vector per vertex.
void writeObjFile(const std::string& path, const TriangleMesh& mesh, const std::vector<Vec3>& normals = {},
                  const std::string& comment = "");

}  // namespace stoke
