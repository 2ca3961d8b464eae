/* Layout and index math shared by the host (C++) and the OpenCL kernels.
 *
 * Conventions (STYLE.md, conventions 3 and 4): cell (i, j, k) has its centre at
 * origin + (i + 1/2) dx; the x-face u(i, j, k) sits at origin.x + i dx (so u has nx + 1 samples in
 * x); linear index i + nx (j + ny k), x fastest. This header is valid C99, C++17 and OpenCL C, and
 * is the only place that formula is written. */
#ifndef STOKE_KERNELS_LAYOUT_H
#define STOKE_KERNELS_LAYOUT_H

#ifdef __OPENCL_VERSION__
typedef ulong stoke_index_t;
typedef uint stoke_u32;
typedef ulong stoke_u64;
#define STOKE_FN inline
#else
#include <stddef.h>
#include <stdint.h>
typedef size_t stoke_index_t;
typedef uint32_t stoke_u32;
typedef uint64_t stoke_u64;
#define STOKE_FN static inline
#endif

/* Linear index of sample (i, j, k) in an array of nx by ny by nz samples, x fastest. */
STOKE_FN stoke_index_t stoke_linear_index(int i, int j, int k, int nx, int ny)
{
    return (stoke_index_t)i + (stoke_index_t)nx * ((stoke_index_t)j + (stoke_index_t)ny * (stoke_index_t)k);
}

/* Cell flags, one byte a cell, bit flags so a later issue can add kinds (inflow, liquid). */
#define STOKE_CELL_FLUID 1u
#define STOKE_CELL_SOLID 2u

/* Face samples of the MAC velocity: component `axis` has one more sample than cells along `axis`
 * (u: (nx + 1) ny nz). Index of face sample (i, j, k) of that component. */
STOKE_FN stoke_index_t stoke_face_index(int axis, int i, int j, int k, int nx, int ny)
{
    return stoke_linear_index(i, j, k, nx + (axis == 0 ? 1 : 0), ny + (axis == 1 ? 1 : 0));
}

#ifdef __OPENCL_VERSION__
/* The same two formulas for 8 lanes of 32-bit indices (the kernels' row forms, whose fields have
 * fewer than 2^31 samples, checked on the host). */
inline int8 stoke_linear_index8(int8 i, int8 j, int8 k, int nx, int ny) { return i + nx * (j + ny * k); }
inline int8 stoke_face_index8(int axis, int8 i, int8 j, int8 k, int nx, int ny)
{
    return stoke_linear_index8(i, j, k, nx + (axis == 0 ? 1 : 0), ny + (axis == 1 ? 1 : 0));
}
#endif

/* The pressure system's cell byte (solver/step/poisson_system.h, which the host asserts equal):
 * bits 0-2 the diagonal, then the kind. */
#define STOKE_POISSON_DIAGONAL_BITS 7u
#define STOKE_POISSON_UNKNOWN 8u
#define STOKE_POISSON_DIRICHLET 16u
#define STOKE_POISSON_SOLID 32u

/* The device reductions (kernels/reduce.cl): a fixed work-group size and a fixed number of groups
 * for a given length, so a sum has the same bytes on a given device whatever the driver chooses.
 * Global work-item t = g * STOKE_REDUCE_WG + w adds the contiguous chunk [t c, min((t + 1) c, n))
 * in index order, c = stoke_reduce_chunk(n): on a CPU device each work-item then streams through
 * memory instead of striding by the whole launch (groups * STOKE_REDUCE_WG samples) per element. */
#define STOKE_REDUCE_WG 128
#define STOKE_REDUCE_MAX_GROUPS 256
STOKE_FN int stoke_reduce_groups(stoke_index_t n)
{
    stoke_index_t g = (n + STOKE_REDUCE_WG - 1) / STOKE_REDUCE_WG;
    return (int)(g < 1 ? 1 : (g > STOKE_REDUCE_MAX_GROUPS ? STOKE_REDUCE_MAX_GROUPS : g));
}
/* The samples each work-item of a reduction over n samples adds (the last ones may get fewer). */
STOKE_FN stoke_index_t stoke_reduce_chunk(stoke_index_t n)
{
    const stoke_index_t items = (stoke_index_t)stoke_reduce_groups(n) * STOKE_REDUCE_WG;
    return (n + items - 1) / items;
}

#endif
