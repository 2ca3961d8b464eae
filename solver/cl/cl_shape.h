// A scene shape as the device measures distances to it (StokeShape, kernels/params.h; kernels/shape.cl).
#pragma once

#include "kernels/params.h"
#include "solver/sim/scene.h"

namespace stoke {

// The box's corners, or a capsule's end points in min/max.
inline StokeShape shapeParams(const Shape& s)
{
    StokeShape p{};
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
