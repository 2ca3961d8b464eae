// A 4x4 affine transform in double, stored column-major as glTF stores matrices, so that a node's
// `matrix` and a skin's inverse bind matrices copy in as they are. Skinning's accumulated matrices
// are products of many of these; double keeps the posed vertices within 1e-6 m of the exporter's.
#pragma once

#include "solver/anim/keyframes.h"

namespace stoke {

struct Mat4 {
    double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // column-major, identity

    double& at(int row, int col) { return m[col * 4 + row]; }
    double at(int row, int col) const { return m[col * 4 + row]; }

    // The point transform (w = 1).
    Vec3d transformPoint(const Vec3d& p) const
    {
        return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
                m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
    }
};

inline Mat4 operator*(const Mat4& a, const Mat4& b)
{
    Mat4 c;
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            double s = 0.0;
            for (int k = 0; k < 4; ++k) s += a.at(row, k) * b.at(k, col);
            c.at(row, col) = s;
        }
    return c;
}

// T * R * S, glTF's order for a node's translation, rotation and scale.
inline Mat4 composeTrs(const Vec3d& t, const Quaternion& q, const Vec3d& s)
{
    const double w = q.w, x = q.x, y = q.y, z = q.z;
    const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
    const double sc[3] = {s.x, s.y, s.z};
    Mat4 out;
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) out.at(row, col) = r[row][col] * sc[col];
    out.at(0, 3) = t.x;
    out.at(1, 3) = t.y;
    out.at(2, 3) = t.z;
    return out;
}

}  // namespace stoke
