// The caches' up axis (output.up_axis, docs/scenes.md). The solver's world is Y-up (Houdini's
// convention); Blender's is Z-up and its OpenVDB import keeps a file's coordinates as they are, so
// a Z-up cache maps the solver's world by a quarter turn about +X: (x, y, z) -> (x, -z, y), which
// takes +Y to +Z and keeps the frame right-handed. Points, vectors and grid transforms all turn.
#pragma once

#include "solver/core/vec3.h"

namespace stoke {

constexpr Vec3 toZUp(const Vec3& v) { return Vec3(v.x, -v.z, v.y); }
constexpr Vec3 fromZUp(const Vec3& v) { return Vec3(v.x, v.z, -v.y); }

}  // namespace stoke
