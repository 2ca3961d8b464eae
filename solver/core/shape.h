// The primitive shapes of colliders, sources and liquid regions (sphere, box, capsule) in world
// space, with their exact signed distances and bounding boxes.
#pragma once

#include "kernels/params.h"
#include "solver/core/vec3.h"

namespace stoke {

enum class ShapeType { Sphere, Box, Capsule };

// A primitive solid or emitter region in world space (m).
struct Shape {
    ShapeType type = ShapeType::Sphere;
    Vec3 center;        // sphere
    float radius = 0.f; // sphere, capsule, m
    Vec3 min, max;      // box, m
    Vec3 a, b;          // capsule: the end points of its axis, m

    // Signed distance (m), negative inside (kernels/shape_distance.h, which the kernels share).
    float signedDistance(const Vec3& p) const;
    // The block the kernels measure the shape by (kernels/params.h): the box's corners, or a
    // capsule's end points, in min/max.
    StokeShape block() const;
    // The axis-aligned bounding box, m.
    void bounds(Vec3* lo, Vec3* hi) const;
};

}  // namespace stoke
