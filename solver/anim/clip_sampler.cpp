#include "solver/anim/clip_sampler.h"

#include <algorithm>
#include <cmath>

#include "solver/anim/keyframes.h"

namespace stoke {
namespace {

void normalizeRotation(double* q)
{
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0.0)
        for (int c = 0; c < 4; ++c) q[c] /= n;
}

}  // namespace

void ClipSampler::sample(double t, double* out) const
{
    const bool cubic = interpolation == SamplerInterpolation::CubicSpline;
    const size_t stride = size_t(width) * (cubic ? 3 : 1);
    const size_t keyOffset = cubic ? size_t(width) : 0;  // the value sits between the tangents
    auto value = [&](size_t key) { return &values[key * stride + keyOffset]; };
    const size_t n = times.size();

    if (n == 1 || t <= times.front() || t >= times.back()) {
        const double* v = value(n == 1 || t <= times.front() ? 0 : n - 1);
        std::copy(v, v + width, out);
        return;
    }
    // The key interval [times[k], times[k+1]) holding t.
    const size_t k = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    const double t0 = times[k], t1 = times[k + 1], td = t1 - t0;
    const double s = (t - t0) / td;
    const double* a = value(k);
    const double* b = value(k + 1);

    switch (interpolation) {
    case SamplerInterpolation::Step:
        std::copy(a, a + width, out);
        return;
    case SamplerInterpolation::Linear:
        if (width == 4) {
            // glTF stores x, y, z, w; keyframes.h's slerp takes the shorter arc.
            const Quaternion q = slerp({a[3], a[0], a[1], a[2]}, {b[3], b[0], b[1], b[2]}, s);
            out[0] = q.x;
            out[1] = q.y;
            out[2] = q.z;
            out[3] = q.w;
        } else {
            for (int c = 0; c < width; ++c) out[c] = a[c] + s * (b[c] - a[c]);
        }
        return;
    case SamplerInterpolation::CubicSpline: {
        const double* outTangentA = &values[k * stride + 2 * size_t(width)];
        const double* inTangentB = &values[(k + 1) * stride];
        const double s2 = s * s, s3 = s2 * s;
        const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
        for (int c = 0; c < width; ++c)
            out[c] = h00 * a[c] + h10 * td * outTangentA[c] + h01 * b[c] + h11 * td * inTangentB[c];
        if (width == 4) normalizeRotation(out);
        return;
    }
    }
}

}  // namespace stoke
