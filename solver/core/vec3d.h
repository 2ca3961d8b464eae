// A 3-vector of doubles for mesh vertices and rigid poses, where a substep's finite differences
// need more than float's 7 digits (keyframes.h, triangle_mesh.h).
#pragma once

namespace stoke {

struct Vec3d {
    double x = 0.0, y = 0.0, z = 0.0;
};

}  // namespace stoke
