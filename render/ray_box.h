// Clipping a ray to an axis-aligned box (the slab test), shared by the level-set tracer and the
// smoke transmittance march.
#pragma once

#include <algorithm>

#include "solver/core/vec3.h"

namespace stoke {

// The parameter range [t0, t1] of o + t d inside the box [lo, hi]; false when it misses.
inline bool clipToBox(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double* t0, double* t1)
{
    double a = *t0, b = *t1;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.f) {
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
        }
        const double inv = 1.0 / double(d[k]);
        double n = (double(lo[k]) - double(o[k])) * inv, f = (double(hi[k]) - double(o[k])) * inv;
        if (n > f) std::swap(n, f);
        a = std::max(a, n);
        b = std::min(b, f);
    }
    *t0 = a;
    *t1 = b;
    return a <= b;
}

}  // namespace stoke
