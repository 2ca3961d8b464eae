/* Counter-based random numbers shared by the host (C++) and the OpenCL kernels, so that both
 * backends seed, emit and reseed the liquid's particles and emit the embers at the same points.
 * No generator state: a number is a hash of its counters, so any thread count, work-item order
 * and resume draw the same. Valid C99, C++17 and OpenCL C; kernels/layout.h comes first on the
 * device (STOKE_FN, stoke_u32, stoke_u64). */
#ifndef STOKE_KERNELS_RANDOM_H
#define STOKE_KERNELS_RANDOM_H

#ifndef __OPENCL_VERSION__
#include <math.h>

#include "layout.h"
#endif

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

/* The embers' numbers (solver/sim/embers.cpp, kernels/embers.cl): SplitMix64's finaliser (Steele,
 * Lea and Flood 2014) of seed, substep, cell and draw. */
STOKE_FN stoke_u64 stoke_mix64(stoke_u64 z)
{
    z += 0x9e3779b97f4a7c15ul;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ul;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebul;
    return z ^ (z >> 31);
}

/* The key of one cell in one substep; draws are numbered within it. */
STOKE_FN stoke_u64 stoke_ember_cell_key(stoke_u32 seed, stoke_u64 step, stoke_u64 cell)
{
    return stoke_mix64(stoke_mix64(stoke_mix64((stoke_u64)seed) ^ step) ^ cell);
}

/* Uniform in [0, 1): the top 24 bits, so every value is exact in float. */
STOKE_FN float stoke_ember_uniform(stoke_u64 key, stoke_u64 draw)
{
    return (float)(stoke_mix64(key ^ stoke_mix64(draw)) >> 40) * (1.f / 16777216.f);
}

/* Draw numbers: 0 is the cell's count; particle m of the cell uses 1 + 8 m + d, d < 8. */
#define STOKE_EMBER_DRAWS_PER_PARTICLE 8

/* The embers a cell emits in a substep: floor(expected + u) with expected = perUnit * burned (its
 * mean is `expected` exactly), at most cap. In double on the host and on a device with fp64
 * (stoke_xreal, kernels/common.cl), so both get the same count. */
#ifdef __OPENCL_VERSION__
typedef stoke_xreal stoke_ember_real;
#else
typedef double stoke_ember_real;
#endif
STOKE_FN stoke_u64 stoke_ember_cell_count(stoke_u32 seed, stoke_u64 step, stoke_u64 cell, float burned,
                                          stoke_ember_real perUnit, stoke_u64 cap)
{
    if (!(burned > 0.f)) return 0; /* NaN burns nothing */
    const stoke_ember_real expected = perUnit * (stoke_ember_real)burned;
    const stoke_ember_real u = (stoke_ember_real)stoke_ember_uniform(stoke_ember_cell_key(seed, step, cell), 0);
    const stoke_ember_real c = floor(expected + u);
    return c < (stoke_ember_real)cap ? (stoke_u64)c : cap;
}

#endif
