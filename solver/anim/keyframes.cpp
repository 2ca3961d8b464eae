// Keyframe sampling. Smooth: on [t_i, t_i+1] a cubic Hermite segment whose tangents are the
// non-uniform Catmull-Rom ones, (p_i+1 - p_i-1) / (t_i+1 - t_i-1), one-sided at the end keys, so that
// a key sequence on a line at constant speed is reproduced exactly. Rotation uses squad (Shoemake,
// "Animating rotation with quaternion curves", 1985) with control quaternions
// s_i = q_i exp(-(log(q_i^-1 q_i+1) + log(q_i^-1 q_i-1)) / 4), and s = q at the end keys.
#include "solver/anim/keyframes.h"

#include <algorithm>
#include <cmath>

namespace stoke {
namespace {

Vec3d toD(const Vec3& v) { return {double(v.x), double(v.y), double(v.z)}; }
Vec3d add(const Vec3d& a, const Vec3d& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3d mul(const Vec3d& a, double s) { return {a.x * s, a.y * s, a.z * s}; }

Vec3d lerp(const Vec3d& a, const Vec3d& b, double s) { return add(a, mul(sub(b, a), s)); }

// Quaternion on the same hemisphere as `ref` (q and -q are the same rotation).
Quaternion alignTo(const Quaternion& ref, const Quaternion& q)
{
    return dot(ref, q) < 0.0 ? Quaternion{-q.w, -q.x, -q.y, -q.z} : q;
}

// Slerp without choosing the shorter arc (squad's inner interpolation must not flip).
Quaternion slerpDirect(const Quaternion& a, const Quaternion& b, double s)
{
    const double c = std::clamp(dot(a, b), -1.0, 1.0);
    double wa, wb;
    if (c > 0.9995) {
        // Nearly equal: sin(theta) is tiny; lerp then normalise is accurate to O(theta^2).
        wa = 1.0 - s;
        wb = s;
    } else {
        const double theta = std::acos(c), st = std::sin(theta);
        wa = std::sin((1.0 - s) * theta) / st;
        wb = std::sin(s * theta) / st;
    }
    return normalize({wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z});
}

// log of a unit quaternion: (0, theta n) for q = (cos theta, sin theta n).
Quaternion logUnit(const Quaternion& q)
{
    const double v = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (v < 1e-12) return {0.0, 0.0, 0.0, 0.0};
    const double k = std::atan2(v, q.w) / v;
    return {0.0, q.x * k, q.y * k, q.z * k};
}

Quaternion expPure(const Quaternion& q)
{
    const double a = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (a < 1e-12) return {1.0, q.x, q.y, q.z};
    const double k = std::sin(a) / a;
    return normalize({std::cos(a), q.x * k, q.y * k, q.z * k});
}

Quaternion squadControl(const Quaternion& prev, const Quaternion& q, const Quaternion& next)
{
    const Quaternion inv = conjugate(q);
    const Quaternion a = logUnit(inv * alignTo(q, next)), b = logUnit(inv * alignTo(q, prev));
    return normalize(q * expPure({0.0, -(a.x + b.x) / 4, -(a.y + b.y) / 4, -(a.z + b.z) / 4}));
}

// Catmull-Rom tangent at key i of the per-key values `value(i)`.
template <class F>
Vec3d tangent(const ColliderAnimation& anim, size_t i, F value)
{
    const size_t n = anim.keys.size();
    const size_t lo = i == 0 ? 0 : i - 1, hi = std::min(i + 1, n - 1);
    return mul(sub(value(hi), value(lo)), 1.0 / (anim.keys[hi].timeSeconds - anim.keys[lo].timeSeconds));
}

template <class F>
Vec3d hermite(const ColliderAnimation& anim, size_t i, double s, F value)
{
    const double h = anim.keys[i + 1].timeSeconds - anim.keys[i].timeSeconds;
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    return add(add(mul(value(i), h00), mul(tangent(anim, i, value), h10 * h)),
               add(mul(value(i + 1), h01), mul(tangent(anim, i + 1, value), h11 * h)));
}

}  // namespace

Quaternion normalize(const Quaternion& q)
{
    const double n = std::sqrt(dot(q, q));
    return {q.w / n, q.x / n, q.y / n, q.z / n};
}

Quaternion operator*(const Quaternion& a, const Quaternion& b)
{
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

Quaternion conjugate(const Quaternion& q) { return {q.w, -q.x, -q.y, -q.z}; }

double dot(const Quaternion& a, const Quaternion& b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

Quaternion quaternionFromAxisAngle(const Vec3d& axis, double angleRadians)
{
    const double n = std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z);
    const double s = std::sin(angleRadians / 2) / n;
    return normalize({std::cos(angleRadians / 2), axis.x * s, axis.y * s, axis.z * s});
}

Vec3d rotate(const Quaternion& q, const Vec3d& v)
{
    const Quaternion r = q * Quaternion{0.0, v.x, v.y, v.z} * conjugate(q);
    return {r.x, r.y, r.z};
}

Quaternion slerp(const Quaternion& a, const Quaternion& b, double s) { return slerpDirect(a, alignTo(a, b), s); }

Vec3d RigidPose::apply(const Vec3d& p) const
{
    return add(translate, stoke::rotate(rotate, {p.x * scale.x, p.y * scale.y, p.z * scale.z}));
}

Vec3d RigidPose::applyInverse(const Vec3d& world) const
{
    const Vec3d r = stoke::rotate(conjugate(rotate), sub(world, translate));
    return {r.x / scale.x, r.y / scale.y, r.z / scale.z};
}

RigidPose poseOfKey(const TransformKey& k)
{
    return {toD(k.translate), normalize({k.rotate[0], k.rotate[1], k.rotate[2], k.rotate[3]}), toD(k.scale)};
}

RigidPose samplePose(const ColliderAnimation& anim, double t)
{
    const std::vector<TransformKey>& keys = anim.keys;
    if (t <= keys.front().timeSeconds) return poseOfKey(keys.front());
    if (t >= keys.back().timeSeconds) return poseOfKey(keys.back());
    // keys[i].time <= t < keys[i + 1].time
    const auto it = std::upper_bound(keys.begin(), keys.end(), t,
                                     [](double x, const TransformKey& k) { return x < k.timeSeconds; });
    const size_t i = size_t(it - keys.begin()) - 1;
    const RigidPose a = poseOfKey(keys[i]), b = poseOfKey(keys[i + 1]);
    if (anim.interpolation == Interpolation::Step) return a;
    const double s = (t - keys[i].timeSeconds) / (keys[i + 1].timeSeconds - keys[i].timeSeconds);
    if (anim.interpolation == Interpolation::Linear)
        return {lerp(a.translate, b.translate, s), slerp(a.rotate, b.rotate, s), lerp(a.scale, b.scale, s)};

    RigidPose out;
    out.translate = hermite(anim, i, s, [&](size_t n) { return toD(keys[n].translate); });
    out.scale = hermite(anim, i, s, [&](size_t n) { return toD(keys[n].scale); });
    const Quaternion q1 = a.rotate, q2 = alignTo(q1, b.rotate);
    const Quaternion q0 = i == 0 ? q1 : alignTo(q1, poseOfKey(keys[i - 1]).rotate);
    const Quaternion q3 = i + 2 >= keys.size() ? q2 : alignTo(q2, poseOfKey(keys[i + 2]).rotate);
    const Quaternion s1 = i == 0 ? q1 : squadControl(q0, q1, q2);
    const Quaternion s2 = i + 2 >= keys.size() ? q2 : squadControl(q1, q2, q3);
    out.rotate = slerpDirect(slerpDirect(q1, q2, s), slerpDirect(s1, s2, s), 2 * s * (1 - s));
    return out;
}

}  // namespace stoke
