/* Deterministic reductions: each work-item adds a contiguous chunk of elements in index order
 * (stoke_reduce_chunk in layout.h), a
 * work-group of STOKE_REDUCE_WG combines them by a fixed tree in local memory, and the host adds
 * the groups' partials in group order in double (solver/cl/cl_reduce.cpp). Launched with exactly
 * stoke_reduce_groups(n) groups of STOKE_REDUCE_WG. */

inline void stoke_tree_sum(__local float* s, __global float* out)
{
    const int l = get_local_id(0);
    for (int h = STOKE_REDUCE_WG / 2; h > 0; h >>= 1) {
        barrier(CLK_LOCAL_MEM_FENCE);
        if (l < h) s[l] += s[l + h];
    }
    if (l == 0) out[get_group_id(0)] = s[0];
}

inline void stoke_tree_max(__local float* s, __global float* out)
{
    const int l = get_local_id(0);
    for (int h = STOKE_REDUCE_WG / 2; h > 0; h >>= 1) {
        barrier(CLK_LOCAL_MEM_FENCE);
        if (l < h) s[l] = stoke_max(s[l], s[l + h]);
    }
    if (l == 0) out[get_group_id(0)] = s[0];
}

/* The work-item's chunk of [0, n): [stoke_b_, stoke_e_). */
#define STOKE_REDUCE_CHUNK(n)                                                                     \
    const ulong stoke_c_ = stoke_reduce_chunk(n), stoke_b_ = get_global_id(0) * stoke_c_;          \
    const ulong stoke_e_ = stoke_b_ + stoke_c_ < (n) ? stoke_b_ + stoke_c_ : (n);

/* m runs over the work-item's chunk in index order. */
#define STOKE_REDUCE_LOOP(n)                                                                      \
    STOKE_REDUCE_CHUNK(n)                                                                         \
    for (ulong m = stoke_b_; m < stoke_e_; ++m)

/* The chunk as 8-wide vectors [stoke_b_, stoke_v_) and a scalar tail [stoke_v_, stoke_e_): eight
 * independent sums instead of one chain of dependent additions (which, a few cycles each, bounded
 * a CG dot product on PoCL at about 1 ms per 2M samples), added in a fixed order, so the bytes stay
 * the same on a given device and size. */
#define STOKE_REDUCE_BOUNDS(n)                                                                    \
    STOKE_REDUCE_CHUNK(n)                                                                         \
    const ulong stoke_v_ = stoke_e_ > stoke_b_ ? stoke_b_ + (stoke_e_ - stoke_b_) / 8 * 8 : stoke_b_;

inline float stoke_lanes_sum(float8 v)
{
    return ((v.s0 + v.s1) + (v.s2 + v.s3)) + ((v.s4 + v.s5) + (v.s6 + v.s7));
}

/* partial[g] = sum of a[m] b[m] over the group's elements. */
__kernel void reduce_dot(__global const float* a, __global const float* b, ulong n, __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    STOKE_REDUCE_BOUNDS(n)
    float8 acc8 = (float8)0.f;
    for (ulong m = stoke_b_; m < stoke_v_; m += 8) acc8 += vload8(0, a + m) * vload8(0, b + m);
    float acc = stoke_lanes_sum(acc8);
    for (ulong m = stoke_v_; m < stoke_e_; ++m) acc += a[m] * b[m];
    s[get_local_id(0)] = acc;
    stoke_tree_sum(s, partial);
}

/* partial[g] = sum of a[m] where label[m] == c. */
__kernel void reduce_masked_sum(__global const float* a, __global const uchar* label, int c, ulong n,
                                __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    float acc = 0.f;
    STOKE_REDUCE_LOOP(n) acc += label[m] == c ? a[m] : 0.f;
    s[get_local_id(0)] = acc;
    stoke_tree_sum(s, partial);
}

/* reduce_masked_sum for the pressure solution (stoke_xreal), the partials rounded to float. */
__kernel void reduce_masked_sum_x(__global const stoke_xreal* a, __global const uchar* label, int c, ulong n,
                                  __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    stoke_xreal acc = 0;
    STOKE_REDUCE_LOOP(n) acc += label[m] == c ? a[m] : 0;
    s[get_local_id(0)] = (float)acc;
    stoke_tree_sum(s, partial);
}

/* partial[g] = sum of a[m]. */
__kernel void reduce_sum(__global const float* a, ulong n, __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    STOKE_REDUCE_BOUNDS(n)
    float8 acc8 = (float8)0.f;
    for (ulong m = stoke_b_; m < stoke_v_; m += 8) acc8 += vload8(0, a + m);
    float acc = stoke_lanes_sum(acc8);
    for (ulong m = stoke_v_; m < stoke_e_; ++m) acc += a[m];
    s[get_local_id(0)] = acc;
    stoke_tree_sum(s, partial);
}

/* partial[g] = max |a[m]|, or +inf where a sample is NaN or Inf (max is exact, so any order
 * gives the same bits). */
__kernel void reduce_max_abs(__global const float* a, ulong n, __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    float acc = 0.f;
    STOKE_REDUCE_LOOP(n)
    {
        const float v = fabs(a[m]);
        acc = isfinite(v) ? stoke_max(acc, v) : INFINITY;
    }
    s[get_local_id(0)] = acc;
    stoke_tree_max(s, partial);
}

/* first[f] = the smallest index m (fields hold fewer than 2^32 samples) with field f's a[m] NaN, Inf
 * or below lowest[f] (unchanged if none), for the `fields` fields a0.. a7 of n[f] samples: one
 * launch scans them all, dimension 1 numbering the field. The minimum is order-independent, so
 * the answer is deterministic. */
__kernel void find_invalid(__global const float* a0, __global const float* a1, __global const float* a2,
                           __global const float* a3, __global const float* a4, __global const float* a5,
                           __global const float* a6, __global const float* a7, ulong8 n8, float8 lowest8,
                           __global uint* first)
{
    const int f = get_global_id(1);
    __global const float* const as[8] = {a0, a1, a2, a3, a4, a5, a6, a7};
    const ulong ns[8] = {n8.s0, n8.s1, n8.s2, n8.s3, n8.s4, n8.s5, n8.s6, n8.s7};
    const float lows[8] = {lowest8.s0, lowest8.s1, lowest8.s2, lowest8.s3,
                           lowest8.s4, lowest8.s5, lowest8.s6, lowest8.s7};
    __global const float* a = as[f];
    const ulong n = ns[f];
    const float lowest = lows[f];
    /* First a branch-free pass (NaN and Inf have every exponent bit set; below `lowest` is a
     * compare, false for NaN), which vectorises; only a chunk with a bad sample is searched. */
    uint bad = 0;
    STOKE_REDUCE_LOOP(n)
    {
        const float v = a[m];
        bad |= (uint)((as_uint(v) & 0x7f800000u) == 0x7f800000u) | (uint)(v < lowest);
    }
    if (!bad) return;
    for (ulong m = stoke_b_; m < stoke_e_; ++m) {
        const float v = a[m];
        if (!(v >= lowest) || !isfinite(v)) {
            atomic_min(first + f, (uint)m); /* the chunk runs in index order: the first hit is its smallest */
            return;
        }
    }
}

/* partial[3 g + c] = max |a_c[m]| over the group's chunk of component c (a0, a1, a2 of n0, n1, n2
 * samples), +inf where a sample is NaN or Inf: the three MAC velocity components in one launch. */
__kernel void reduce_max_abs3(__global const float* a0, __global const float* a1, __global const float* a2,
                              ulong n0, ulong n1, ulong n2, __global float* partial)
{
    __local float s[3][STOKE_REDUCE_WG];
    const int l = get_local_id(0);
    for (int c = 0; c < 3; ++c) {
        __global const float* a = c == 0 ? a0 : (c == 1 ? a1 : a2);
        const ulong n = c == 0 ? n0 : (c == 1 ? n1 : n2);
        float acc = 0.f;
        STOKE_REDUCE_LOOP(n)
        {
            const float v = fabs(a[m]);
            acc = isfinite(v) ? stoke_max(acc, v) : INFINITY;
        }
        s[c][l] = acc;
    }
    for (int h = STOKE_REDUCE_WG / 2; h > 0; h >>= 1) {
        barrier(CLK_LOCAL_MEM_FENCE);
        if (l < h)
            for (int c = 0; c < 3; ++c) s[c][l] = stoke_max(s[c][l], s[c][l + h]);
    }
    if (l == 0)
        for (int c = 0; c < 3; ++c) partial[3 * get_group_id(0) + c] = s[c][0];
}

/* partial[g] = the number of a[m] > 0 (exact in float below 2^24 per group). */
__kernel void reduce_count_positive(__global const float* a, ulong n, __global float* partial)
{
    __local float s[STOKE_REDUCE_WG];
    float acc = 0.f;
    STOKE_REDUCE_LOOP(n) acc += a[m] > 0.f ? 1.f : 0.f;
    s[get_local_id(0)] = acc;
    stoke_tree_sum(s, partial);
}

/* partial[2 g] = sum of a[m], partial[2 g + 1] = the number of a[m] > 0: both from one pass
 * (the combustion report's fuel burned and burning cells). */
__kernel void reduce_sum_count_positive(__global const float* a, ulong n, __global float* partial)
{
    __local float s[2][STOKE_REDUCE_WG];
    const int l = get_local_id(0);
    float sum = 0.f, count = 0.f;
    STOKE_REDUCE_LOOP(n)
    {
        const float v = a[m];
        sum += v;
        count += v > 0.f ? 1.f : 0.f;
    }
    s[0][l] = sum;
    s[1][l] = count;
    for (int h = STOKE_REDUCE_WG / 2; h > 0; h >>= 1) {
        barrier(CLK_LOCAL_MEM_FENCE);
        if (l < h) {
            s[0][l] += s[0][l + h];
            s[1][l] += s[1][l + h];
        }
    }
    if (l == 0) {
        partial[2 * get_group_id(0)] = s[0][0];
        partial[2 * get_group_id(0) + 1] = s[1][0];
    }
}
