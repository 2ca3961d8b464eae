// A triangle mesh: positions (m) and triangles as vertex index triples. What the OBJ and glTF
// readers produce and what mesh colliders voxelise.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/vec3d.h"

namespace stoke {

struct TriangleMesh {
    std::vector<Vec3d> positions;
    std::vector<std::array<uint32_t, 3>> triangles;
};

}  // namespace stoke
