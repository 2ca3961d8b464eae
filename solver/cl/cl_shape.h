// The host's block for StokeShape (kernels/shape.cl): a scene shape the device measures distances to.
#pragma once

#include <cstdint>

#include "solver/sim/scene.h"

namespace stoke {

struct ShapeParams {
    float cx, cy, cz, radius;
    float minx, miny, minz, pad0;
    float maxx, maxy, maxz, pad1;
    int32_t type, pad2, pad3, pad4;
};
static_assert(sizeof(ShapeParams) == 64, "ShapeParams must match StokeShape in kernels/shape.cl");

// The box's corners, or a capsule's end points in min/max (as StokeSource carries them).
inline ShapeParams shapeParams(const Shape& s)
{
    ShapeParams p{};
    p.type = s.type == ShapeType::Sphere ? 0 : (s.type == ShapeType::Box ? 1 : 2);
    p.cx = s.center.x;
    p.cy = s.center.y;
    p.cz = s.center.z;
    p.radius = s.radius;
    const Vec3& lo = s.type == ShapeType::Capsule ? s.a : s.min;
    const Vec3& hi = s.type == ShapeType::Capsule ? s.b : s.max;
    p.minx = lo.x;
    p.miny = lo.y;
    p.minz = lo.z;
    p.maxx = hi.x;
    p.maxy = hi.y;
    p.maxz = hi.z;
    return p;
}

}  // namespace stoke
