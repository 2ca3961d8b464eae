/* Evaluates the shared headers on the device (layout.h, params.h, noise.h, random.h, which come
 * first), for the tests that host and kernels agree (tests/test_opencl_runtime.cpp). */
__kernel void layout_check(__global const int* ijk, __global ulong* out, int count)
{
    const int n = get_global_id(0);
    if (n >= count) return;
    const int i = ijk[6 * n], j = ijk[6 * n + 1], k = ijk[6 * n + 2];
    const int nx = ijk[6 * n + 3], ny = ijk[6 * n + 4], axis = ijk[6 * n + 5];
    out[4 * n] = stoke_linear_index(i, j, k, nx, ny);
    out[4 * n + 1] = stoke_face_index(axis, i, j, k, nx, ny);
    out[4 * n + 2] = (ulong)stoke_reduce_groups((ulong)(nx) * (ulong)(ny));
    out[4 * n + 3] = stoke_reduce_chunk((ulong)(nx) * (ulong)(ny));
}

/* The 8-lane forms at lanes (i - l, j - (l & 1), k - ((l >> 1) & 1)), clamped at 0: 8 cell indices
 * then 8 face indices per case (fields of fewer than 2^31 samples). */
__kernel void layout_lanes_check(__global const int* ijk, __global int* out, int count)
{
    const int n = get_global_id(0);
    if (n >= count) return;
    const int8 l = (int8)(0, 1, 2, 3, 4, 5, 6, 7);
    const int8 i = max((int8)ijk[6 * n] - l, (int8)0);
    const int8 j = max((int8)ijk[6 * n + 1] - (l & 1), (int8)0);
    const int8 k = max((int8)ijk[6 * n + 2] - ((l >> 1) & 1), (int8)0);
    const int nx = ijk[6 * n + 3], ny = ijk[6 * n + 4], axis = ijk[6 * n + 5];
    vstore8(stoke_linear_index8(i, j, k, nx, ny), 0, out + 16 * n);
    vstore8(stoke_face_index8(axis, i, j, k, nx, ny), 0, out + 16 * n + 8);
}

/* sizeof of each parameter block, then the offset of each field, in params.h's order. */
__kernel void params_layout(__global ulong* out)
{
    int n = 0;
#define STOKE_WRITE_SIZE(T) out[n++] = sizeof(T);
#define STOKE_WRITE_OFFSET(T, f)                                                                      \
    {                                                                                                 \
        T probe;                                                                                      \
        out[n++] = (ulong)((__private char*)&probe.f - (__private char*)&probe);                      \
    }
    STOKE_PARAM_BLOCKS(STOKE_WRITE_SIZE)
    STOKE_PARAM_FIELDS(STOKE_WRITE_OFFSET)
#undef STOKE_WRITE_SIZE
#undef STOKE_WRITE_OFFSET
}

/* Value noise at (x, y, z, t) = p[4 n ..], seed[n]: the noise's bits and the hash of the point's
 * floors. */
__kernel void noise_check(__global const float* p, __global const uint* seed, __global uint* out, int count)
{
    const int n = get_global_id(0);
    if (n >= count) return;
    const float x = p[4 * n], y = p[4 * n + 1], z = p[4 * n + 2], t = p[4 * n + 3];
    out[2 * n] = as_uint(stoke_value_noise(x, y, z, t, seed[n]));
    out[2 * n + 1] = stoke_hash4((int)floor(x), (int)floor(y), (int)floor(z), (int)floor(t), seed[n]);
}

/* random.h for (seed, step, cell, draw) = in[4 n ..]: mix64(cell), the embers' cell key, the bits
 * of their draw, and the bits of the liquid's uniform of the low words (cell, draw, seed). */
__kernel void random_check(__global const ulong* in, __global ulong* out, int count)
{
    const int n = get_global_id(0);
    if (n >= count) return;
    const uint seed = (uint)in[4 * n];
    const ulong step = in[4 * n + 1], cell = in[4 * n + 2], draw = in[4 * n + 3];
    const ulong key = stoke_ember_cell_key(seed, step, cell);
    out[4 * n] = stoke_mix64(cell);
    out[4 * n + 1] = key;
    out[4 * n + 2] = as_uint(stoke_ember_uniform(key, draw));
    out[4 * n + 3] = as_uint(stoke_uniform((uint)cell, (uint)draw, seed));
}

/* The shapes' distances (kernels/shape_distance.h) at points p (3 floats each), one shape a point. */
__kernel void shape_distance_check(__global const StokeShape* shapes, __global const float* p, __global float* out,
                                   int count)
{
    const int n = get_global_id(0);
    if (n >= count) return;
    const StokeShape s = shapes[n];
    out[n] = stoke_shape_distance(&s, p[3 * n], p[3 * n + 1], p[3 * n + 2]);
}
