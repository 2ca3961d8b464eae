// Keyframed rigid transforms: translation, rotation as unit quaternions, per-axis scale, sampled
// at any time with step, linear (lerp and shortest-arc slerp, Shoemake 1985) or smooth
// interpolation (cubic Hermite with Catmull-Rom tangents on translation and scale, Shoemake's
// squad on rotation). Computed in double so that finite differences over a substep stay exact.
#pragma once

#include "solver/anim/collider_animation.h"
#include "solver/core/vec3d.h"

namespace stoke {

struct Quaternion {
    double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

Quaternion normalize(const Quaternion& q);
Quaternion operator*(const Quaternion& a, const Quaternion& b);
Quaternion conjugate(const Quaternion& q);
double dot(const Quaternion& a, const Quaternion& b);
// A rotation of angleRadians about axis (any non-zero length), right-handed.
Quaternion quaternionFromAxisAngle(const Vec3d& axis, double angleRadians);
Vec3d rotate(const Quaternion& q, const Vec3d& v);
// Spherical interpolation from a (s = 0) to b (s = 1) along the shorter arc.
Quaternion slerp(const Quaternion& a, const Quaternion& b, double s);

// A pose: a local point p goes to translate + rotate (scale * p).
struct RigidPose {
    Vec3d translate;
    Quaternion rotate;
    Vec3d scale{1.0, 1.0, 1.0};

    Vec3d apply(const Vec3d& local) const;
    Vec3d applyInverse(const Vec3d& world) const;
};

RigidPose poseOfKey(const TransformKey& key);

// The pose at timeSeconds; the first or last key's pose outside the keys. anim.keys is non-empty
// with strictly increasing times (the scene loader checks).
RigidPose samplePose(const ColliderAnimation& anim, double timeSeconds);

}  // namespace stoke
