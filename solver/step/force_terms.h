// The per-cell formulas of the gas's body forces (forces.h), named once: forces.cpp's row ends call
// them, and its vectorised interiors repeat them operation for operation. (The sparse domain runs
// forces.cpp itself over its bricks: sparse_forces.h.)
#pragma once

#include <cmath>

namespace stoke::force {

// Buoyant acceleration along up (m/s^2) of a cell (Fedkiw, Stam and Jensen 2001, eq. 8).
inline float buoyancy(float alpha, float beta, float density, float temperatureK, float ambientK)
{
    return -alpha * density + beta * (temperatureK - ambientK);
}

// omega = curl u (1/s) from the cell-centred velocities of a cell's six neighbours (central
// differences scaled by sx, sy, sz: 1 / the distance each spans); returns |omega|.
inline float curl(float wcJp, float wcJm, float vcKp, float vcKm, float ucKp, float ucKm, float wcIp, float wcIm,
                  float vcIp, float vcIm, float ucJp, float ucJm, float sx, float sy, float sz, float* a, float* b,
                  float* c)
{
    *a = (wcJp - wcJm) * sy - (vcKp - vcKm) * sz;
    *b = (ucKp - ucKm) * sz - (wcIp - wcIm) * sx;
    *c = (vcIp - vcIm) * sx - (ucJp - ucJm) * sy;
    return std::sqrt(*a * *a + *b * *b + *c * *c);
}

// The confinement force s (N x omega), N = grad|omega| / |grad|omega|| (eq. 11), written over omega
// (a, b, c); (ex, ey, ez) is grad|omega| in 1/s per cell, so the 1e-20 guard does not depend on dx.
inline void confinement(float ex, float ey, float ez, float s, float* a, float* b, float* c)
{
    const float inv = 1.f / (std::sqrt(ex * ex + ey * ey + ez * ez) + 1e-20f);
    const float nX = ex * inv, nY = ey * inv, nZ = ez * inv;
    const float x = *a, y = *b, z = *c;
    *a = s * (nY * z - nZ * y);
    *b = s * (nZ * x - nX * z);
    *c = s * (nX * y - nY * x);
}

}  // namespace stoke::force
