// The primitives' signed distances (kernels/shape_distance.h, the formula the kernels share) and
// bounding boxes.
#include "solver/core/shape.h"

#include "kernels/shape_distance.h"

#include <algorithm>
#include <cmath>

namespace stoke {

float Shape::signedDistance(const Vec3& p) const
{
    const StokeShape s = block();
    return stoke_shape_distance(&s, p.x, p.y, p.z);
}

StokeShape Shape::block() const
{
    StokeShape p{};
    p.type = type == ShapeType::Sphere ? 0 : (type == ShapeType::Box ? 1 : 2);
    p.cx = center.x;
    p.cy = center.y;
    p.cz = center.z;
    p.radius = radius;
    const Vec3& lo = type == ShapeType::Capsule ? a : min;
    const Vec3& hi = type == ShapeType::Capsule ? b : max;
    p.minx = lo.x;
    p.miny = lo.y;
    p.minz = lo.z;
    p.maxx = hi.x;
    p.maxy = hi.y;
    p.maxz = hi.z;
    return p;
}

void Shape::bounds(Vec3* lo, Vec3* hi) const
{
    const Vec3 r(radius, radius, radius);
    switch (type) {
    case ShapeType::Sphere:
        *lo = center - r;
        *hi = center + r;
        return;
    case ShapeType::Box:
        *lo = min;
        *hi = max;
        return;
    case ShapeType::Capsule:
        for (int c = 0; c < 3; ++c) {
            (*lo)[c] = std::min(a[c], b[c]) - radius;
            (*hi)[c] = std::max(a[c], b[c]) + radius;
        }
        return;
    }
}

}  // namespace stoke
