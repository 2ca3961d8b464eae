// Exact signed distances of the primitives (Quilez's "distance functions"; the box's interior
// term makes it exact inside as well as outside, the capsule's is the distance to its axis segment
// less the radius).
#include "solver/core/shape.h"

#include <algorithm>
#include <cmath>

namespace stoke {

float Shape::signedDistance(const Vec3& p) const
{
    // Double inside: a point a few metres from the origin keeps ~1e-15 m of resolution here, so
    // the result is the float nearest the exact distance.
    if (type == ShapeType::Sphere) {
        const double dx = double(p.x) - center.x;
        const double dy = double(p.y) - center.y;
        const double dz = double(p.z) - center.z;
        return float(std::sqrt(dx * dx + dy * dy + dz * dz) - double(radius));
    }
    if (type == ShapeType::Capsule) {
        // Distance to the closest point of the axis segment, less the radius.
        double ab[3], ap[3], ab2 = 0.0, apab = 0.0;
        for (int c = 0; c < 3; ++c) {
            ab[c] = double(b[c]) - double(a[c]);
            ap[c] = double(p[c]) - double(a[c]);
            ab2 += ab[c] * ab[c];
            apab += ap[c] * ab[c];
        }
        const double s = ab2 > 0.0 ? std::clamp(apab / ab2, 0.0, 1.0) : 0.0;
        double d2 = 0.0;
        for (int c = 0; c < 3; ++c) d2 += (ap[c] - s * ab[c]) * (ap[c] - s * ab[c]);
        return float(std::sqrt(d2) - double(radius));
    }
    // q: per-axis distance outside the box's slab (negative inside the slab).
    double q[3];
    for (int a = 0; a < 3; ++a) {
        const double c = 0.5 * (double(min[a]) + double(max[a]));
        const double h = 0.5 * (double(max[a]) - double(min[a]));
        q[a] = std::fabs(double(p[a]) - c) - h;
    }
    double outside = 0.0;
    for (double qa : q) {
        const double o = std::max(qa, 0.0);
        outside += o * o;
    }
    const double inside = std::min(std::max(q[0], std::max(q[1], q[2])), 0.0);
    return float(std::sqrt(outside) + inside);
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
