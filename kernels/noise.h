/* 4D value noise shared by the host (solver/sim/emitter.cpp) and the kernels (kernels/sources.cl),
 * after Perlin's lattice-noise construction: a hashed value in [-1, 1] at each integer lattice point
 * of (x, y, z, t), blended by a quintic fade, so that a source's rates vary smoothly and repeat bit
 * for bit. The same float operations in the same order on both: floor is exact, and a * b + c stays
 * two roundings (no contraction: ISO C++ on x86-64, FP_CONTRACT off here in OpenCL C). Valid C99,
 * C++17 and OpenCL C; kernels/layout.h comes first on the device (STOKE_FN, stoke_u32). */
#ifndef STOKE_KERNELS_NOISE_H
#define STOKE_KERNELS_NOISE_H

#ifdef __OPENCL_VERSION__
#pragma OPENCL FP_CONTRACT OFF
#define stoke_floorf floor
#else
#include <math.h>

#include "layout.h"
#define stoke_floorf floorf
#endif

/* A 32-bit integer mix (Wellons' "lowbias32" finaliser) over the four coordinates. */
STOKE_FN stoke_u32 stoke_hash4(int x, int y, int z, int w, stoke_u32 seed)
{
    stoke_u32 h = seed * 0x9E3779B9u;
    const int c[4] = {x, y, z, w};
    for (int d = 0; d < 4; ++d) {
        h ^= (stoke_u32)c[d] + 0x7F4A7C15u + (h << 6) + (h >> 2);
        h ^= h >> 16;
        h *= 0x7FEB352Du;
        h ^= h >> 15;
        h *= 0x846CA68Bu;
        h ^= h >> 16;
    }
    return h;
}

/* The lattice value at (x, y, z, w), in [-1, 1]. */
STOKE_FN float stoke_lattice(int x, int y, int z, int w, stoke_u32 seed)
{
    return (float)(stoke_hash4(x, y, z, w, seed) >> 8) * (2.f / 16777215.f) - 1.f;
}

/* Perlin's quintic fade 6t^5 - 15t^4 + 10t^3. */
STOKE_FN float stoke_fade(float t) { return t * t * t * (t * (t * 6.f - 15.f) + 10.f); }

/* Smooth value noise in [-1, 1] at (px, py, pz, t): the 16 lattice values around the point, each
 * weighted by the product of its four fades. */
STOKE_FN float stoke_value_noise(float px, float py, float pz, float t, stoke_u32 seed)
{
    const float c[4] = {px, py, pz, t};
    int base[4];
    float f[4];
    for (int d = 0; d < 4; ++d) {
        const float fl = stoke_floorf(c[d]);
        base[d] = (int)fl;
        f[d] = stoke_fade(c[d] - fl);
    }
    float sum = 0.f;
    for (int corner = 0; corner < 16; ++corner) {
        float w = 1.f;
        int q[4];
        for (int d = 0; d < 4; ++d) {
            const int bit = (corner >> d) & 1;
            q[d] = base[d] + bit;
            w *= bit ? f[d] : 1.f - f[d];
        }
        sum += w * stoke_lattice(q[0], q[1], q[2], q[3], seed);
    }
    return sum;
}

#undef stoke_floorf
#endif
