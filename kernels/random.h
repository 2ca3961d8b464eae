/* Counter-based random numbers shared by the host (C++) and the OpenCL kernels, so that both
 * backends seed, emit and reseed the liquid's particles at the same points. Valid C99, C++17 and
 * OpenCL C; kernels/layout.h comes first (STOKE_FN). */
#ifndef STOKE_KERNELS_RANDOM_H
#define STOKE_KERNELS_RANDOM_H

typedef unsigned int stoke_u32;

/* A uniform number in [0, 1) from (a, b, seed): Wellons' lowbias32 mix of a hash of the three. */
STOKE_FN float stoke_uniform(stoke_u32 a, stoke_u32 b, stoke_u32 seed)
{
    stoke_u32 h = a * 0x9E3779B9u ^ (b + 0x7F4A7C15u + (seed << 6) + (seed >> 2));
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
    return (float)(h >> 8) * (1.f / 16777216.f);
}

#endif
