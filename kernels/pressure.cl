/* The matrix-free 7-point Poisson stencil on one multigrid level (solver/step/poisson_system.h):
 * the row of a fluid cell has the diagonal from its cell byte and -1 for each neighbour; every
 * vector is zero outside the fluid cells, so a stencil sums all six neighbours and reads zero
 * beyond the domain. Red-black Gauss-Seidel half-sweeps are launched over half the x extent, one
 * colour at a time, so no work-item idles. CG's vector updates live here too.
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ (this level's cells). */

#define NX STOKE_NX
#define NY STOKE_NY
#define NZ STOKE_NZ
#define SXY ((size_t)NX * (size_t)NY)

inline float stoke_unknown(uchar t) { return (t & STOKE_POISSON_UNKNOWN) ? 1.f : 0.f; }
inline float stoke_diagonal(uchar t) { return (float)(t & STOKE_POISSON_DIAGONAL_BITS); }
inline float stoke_inverse_diagonal(uchar t)
{
    const int d = t & STOKE_POISSON_DIAGONAL_BITS;
    return d ? 1.f / (float)d : 0.f;
}

/* The sum of the six neighbours of cell n = (i, j, k), zero beyond the domain, for x of type T. */
#define STOKE_NEIGHBOURS(name, T)                                                                     \
    inline T name(__global const T* x, int i, int j, int k, size_t n)                                 \
    {                                                                                                 \
        const T xm = i > 0 ? x[n - 1] : (T)0, xp = i + 1 < NX ? x[n + 1] : (T)0;                      \
        const T ym = j > 0 ? x[n - NX] : (T)0, yp = j + 1 < NY ? x[n + NX] : (T)0;                    \
        const T zm = k > 0 ? x[n - SXY] : (T)0, zp = k + 1 < NZ ? x[n + SXY] : (T)0;                  \
        return ((ym + yp) + (zm + zp)) + (xm + xp);                                                   \
    }
STOKE_NEIGHBOURS(stoke_neighbours, float)
STOKE_NEIGHBOURS(stoke_neighbours_x, stoke_xreal)

/* Cell n = (i, j, k) of A x, of b - A x, of b - A x with x in stoke_xreal, and its Gauss-Seidel
 * value: what the per-sample kernels compute, and the row forms at a row's ends. */
inline float stoke_apply_at(__global const float* x, __global const uchar* type, int i, int j, int k, size_t n)
{
    const uchar t = type[n];
    return stoke_unknown(t) * (stoke_diagonal(t) * x[n] - stoke_neighbours(x, i, j, k, n));
}
inline float stoke_residual_at(__global const float* b, __global const float* x, __global const uchar* type, int i,
                               int j, int k, size_t n)
{
    const uchar t = type[n];
    return stoke_unknown(t) * (b[n] - stoke_diagonal(t) * x[n] + stoke_neighbours(x, i, j, k, n));
}
inline float stoke_true_residual_at(__global const float* b, __global const stoke_xreal* x, __global const uchar* type,
                                    int i, int j, int k, size_t n)
{
    const uchar t = type[n];
    const stoke_xreal s = stoke_neighbours_x(x, i, j, k, n);
    return (t & STOKE_POISSON_UNKNOWN) ? (float)((stoke_xreal)b[n] - (stoke_xreal)stoke_diagonal(t) * x[n] + s) : 0.f;
}
inline float stoke_gauss_seidel_at(__global const float* b, __global const uchar* type, __global const float* x, int i,
                                   int j, int k, size_t n)
{
    return stoke_inverse_diagonal(type[n]) * (b[n] + stoke_neighbours(x, i, j, k, n));
}

#if STOKE_ROWS
/* The row forms of the stencils for CPU devices: one work-item per row (j, k), blocks of 8 cells
 * as vectors (the neighbour rows' presence tested once a row), the row's two end cells scalar. The
 * same IEEE operations in the same order as the per-sample forms below. T is float or double. */
#define STOKE_STENCIL_ROW(T, TV, W, x, CELL, BLOCK)                                                  \
    const int j = get_global_id(0), k = get_global_id(1);                                           \
    const size_t row = stoke_linear_index(0, j, k, NX, NY);                                         \
    __global const T* c = x + row;                                                                  \
    __global const T* ym = j > 0 ? c - NX : 0;                                                      \
    __global const T* yp = j + 1 < NY ? c + NX : 0;                                                 \
    __global const T* zm = k > 0 ? c - SXY : 0;                                                     \
    __global const T* zp = k + 1 < NZ ? c + SXY : 0;                                                \
    __global const uchar* t = type + row;                                                           \
    int i = 0;                                                                                      \
    for (; i < 1 && i < NX; ++i) CELL;                                                              \
    for (; i + W <= NX - 1; i += W) {                                                               \
        const TV zero = (TV)0;                                                                      \
        const TV cc = vload##W(0, c + i);                                                                \
        const TV s = ((ym ? vload##W(0, ym + i) : zero) + (yp ? vload##W(0, yp + i) : zero)) +            \
                     ((zm ? vload##W(0, zm + i) : zero) + (zp ? vload##W(0, zp + i) : zero)) +            \
                     (vload##W(0, c + i - 1) + vload##W(0, c + i + 1));                                   \
        const int##W ti = convert_int##W(vload##W(0, t + i));                                             \
        BLOCK;                                                                                      \
    }                                                                                               \
    for (; i < NX; ++i) CELL;

#define STOKE_UNKNOWN8(ti) convert_float8(((ti) >> 3) & (int8)1)
#define STOKE_DIAGONAL8(ti) convert_float8((ti) & (int8)((int)STOKE_POISSON_DIAGONAL_BITS))

/* out = A x. */
__kernel void stencil_apply(__global const float* x, __global const uchar* type, __global float* out){
    STOKE_STENCIL_ROW(float, float8, 8, x, out[row + i] = stoke_apply_at(x, type, i, j, k, row + i),
                      vstore8(STOKE_UNKNOWN8(ti) * (STOKE_DIAGONAL8(ti) * cc - s), 0, out + row + i))}

/* res = b - A x. */
__kernel void stencil_residual(__global const float* b, __global const float* x, __global const uchar* type,
                               __global float* res){
    STOKE_STENCIL_ROW(float, float8, 8, x, res[row + i] = stoke_residual_at(b, x, type, i, j, k, row + i),
                      vstore8(STOKE_UNKNOWN8(ti) * (vload8(0, b + row + i) - STOKE_DIAGONAL8(ti) * cc + s), 0,
                              res + row + i))}

/* r = b - A x in stoke_xreal from the solution itself (CG's check of its recursive residual). */
__kernel void true_residual(__global const float* b, __global const stoke_xreal* x, __global const uchar* type,
                            __global float* r)
{
    /* 4 wide: a double8 would be a 512-bit vector, which the CPU device's ABI has only with AVX-512. */
    STOKE_STENCIL_ROW(stoke_xreal, STOKE_XREAL4, 4, x,
                      r[row + i] = stoke_true_residual_at(b, x, type, i, j, k, row + i),
                      {
                          const float4 d = convert_float4(ti & (int4)((int)STOKE_POISSON_DIAGONAL_BITS));
                          const STOKE_XREAL4 v = STOKE_XCONVERT4(vload4(0, b + row + i)) - STOKE_XCONVERT4(d) * cc + s;
                          vstore4(select((float4)0.f, convert_float4(v), ((ti >> 3) & (int4)1) != (int4)0), 0,
                                  r + row + i);
                      })
}
#else
/* out = A x. */
__kernel void stencil_apply(__global const float* x, __global const uchar* type, __global float* out)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    out[n] = stoke_apply_at(x, type, i, j, k, n);
}

/* res = b - A x. */
__kernel void stencil_residual(__global const float* b, __global const float* x, __global const uchar* type,
                               __global float* res)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    res[n] = stoke_residual_at(b, x, type, i, j, k, n);
}
#endif

/* x = b / diag everywhere: the red half-sweep from x = 0 (the black one then overwrites black). */
__kernel void smooth_scale(__global const float* b, __global const uchar* type, __global float* x)
{
    const size_t n = get_global_id(0);
    x[n] = b[n] * stoke_inverse_diagonal(type[n]);
}

#if STOKE_ROWS
/* Samples p[0], p[2], ..., p[14], from two 8-wide loads (a float16 would be a 512-bit vector, which
 * the CPU device's ABI has only with AVX-512). */
#define STOKE_EVEN16(p) ((float8)(vload8(0, (p)).even, vload8(0, (p) + 8).even))

/* One Gauss-Seidel half-sweep over the cells with (i + j + k) % 2 == colour (red 0, black 1): each
 * reads only cells of the other colour. The row form for CPU devices: one work-item per row (j, k)
 * steps through the row's cells of the colour, with the neighbour rows' tests made once. */
__kernel void smooth_colour(__global const float* b, __global const uchar* type, __global float* x, int colour)
{
    const int j = get_global_id(0), k = get_global_id(1);
    const size_t row = stoke_linear_index(0, j, k, NX, NY);
    __global const float* ym = j > 0 ? x + row - NX : 0;
    __global const float* yp = j + 1 < NY ? x + row + NX : 0;
    __global const float* zm = k > 0 ? x + row - SXY : 0;
    __global const float* zp = k + 1 < NZ ? x + row + SXY : 0;
    __global float* c = x + row;
    __global const float* bb = b + row;
    __global const uchar* t = type + row;
    const int first = (j + k + colour) & 1;
    /* The row's ends and remainder per cell, as the per-sample form. */
#define STOKE_GS_CELL(i) c[i] = stoke_gauss_seidel_at(b, type, x, (i), j, k, row + (i))
    int i = first;
    if (i == 0) {
        STOKE_GS_CELL(0);
        i = 2;
    }
    /* Blocks of 8 cells of the colour (i, i + 2, ..., i + 14) as float8: each stream's 16
     * consecutive samples loaded once and split into even and odd lanes. The same IEEE operations
     * in the same order as the scalar form; only the colour's cells are stored. */
    for (; i + 16 <= NX - 1; i += 16) {
        const float8 zero = (float8)0.f;
        const float8 left = STOKE_EVEN16(c + i - 1), right = STOKE_EVEN16(c + i + 1);
        const float8 a = ym ? STOKE_EVEN16(ym + i) : zero, bq = yp ? STOKE_EVEN16(yp + i) : zero;
        const float8 e = zm ? STOKE_EVEN16(zm + i) : zero, f = zp ? STOKE_EVEN16(zp + i) : zero;
        const float8 sum = ((a + bq) + (e + f)) + (left + right);
        const float8 d =
            convert_float8(convert_int8(vload16(0, t + i).even) & (int8)((int)STOKE_POISSON_DIAGONAL_BITS));
        const float8 inv = select((float8)0.f, (float8)1.f / d, d != 0.f);
        const float8 out = inv * (STOKE_EVEN16(bb + i) + sum);
        c[i] = out.s0;
        c[i + 2] = out.s1;
        c[i + 4] = out.s2;
        c[i + 6] = out.s3;
        c[i + 8] = out.s4;
        c[i + 10] = out.s5;
        c[i + 12] = out.s6;
        c[i + 14] = out.s7;
    }
    for (; i < NX; i += 2) STOKE_GS_CELL(i);
#undef STOKE_GS_CELL
}
#else
/* One Gauss-Seidel half-sweep over the cells with (i + j + k) % 2 == colour (red 0, black 1):
 * each reads only cells of the other colour. Global size ((NX + 1) / 2, NY, NZ). */
__kernel void smooth_colour(__global const float* b, __global const uchar* type, __global float* x, int colour)
{
    const int j = get_global_id(1), k = get_global_id(2);
    const int i = 2 * (int)get_global_id(0) + ((j + k + colour) & 1);
    if (i >= NX) return;
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    x[n] = stoke_gauss_seidel_at(b, type, x, i, j, k, n);
}
#endif

/* x += alpha d, r -= alpha q (x in stoke_xreal). */
__kernel void cg_update(__global stoke_xreal* x, __global float* r, __global const float* d, __global const float* q,
                        float alpha)
{
    const size_t n = get_global_id(0);
    x[n] += (stoke_xreal)alpha * (stoke_xreal)d[n];
    r[n] -= alpha * q[n];
}

/* The true residual r = b - A x, formed in stoke_xreal from the solution. */
#if !STOKE_ROWS
__kernel void true_residual(__global const float* b, __global const stoke_xreal* x, __global const uchar* type,
                            __global float* r)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    r[n] = stoke_true_residual_at(b, x, type, i, j, k, n);
}
#endif

/* subtract_means for the solution. */
__kernel void subtract_means_x(__global stoke_xreal* a, __global const uchar* label, __constant const float* means)
{
    const size_t n = get_global_id(0);
    const int c = label[n];
    if (c > 0) a[n] -= (stoke_xreal)means[c - 1];
}

/* d = z + beta d. */
__kernel void cg_direction(__global float* d, __global const float* z, float beta)
{
    const size_t n = get_global_id(0);
    d[n] = z[n] + beta * d[n];
}

/* a -= mean[label - 1] in cells of a singular component (label > 0). */
__kernel void subtract_means(__global float* a, __global const uchar* label, __constant const float* means)
{
    const size_t n = get_global_id(0);
    const int c = label[n];
    if (c > 0) a[n] -= means[c - 1];
}

/* The initial guess from the previous pressure: x = p dt / dx on unknowns, 0 elsewhere. */
__kernel void pressure_to_x(__global const float* p, __global const uchar* type, float toX, __global stoke_xreal* x)
{
    const size_t n = get_global_id(0);
    x[n] = (type[n] & STOKE_POISSON_UNKNOWN) ? (stoke_xreal)p[n] * (stoke_xreal)toX : 0;
}

__kernel void x_to_pressure(__global const stoke_xreal* x, float toP, __global float* p)
{
    const size_t n = get_global_id(0);
    p[n] = (float)(x[n] * (stoke_xreal)toP);
}

/* The coarsest level: x from 0 by `sweeps` symmetric Gauss-Seidel sweeps (forward then backward),
 * in one work-item: the level has at most a few dozen cells. */
__kernel void coarsest_solve(__global const float* b, __global const uchar* type, __global float* x, int sweeps)
{
    const int count = NX * NY * NZ;
    for (int n = 0; n < count; ++n) x[n] = 0.f;
    for (int s = 0; s < sweeps; ++s)
        for (int dir = 0; dir < 2; ++dir)
            for (int m = 0; m < count; ++m) {
                const int n = dir == 0 ? m : count - 1 - m;
                const int i = n % NX, j = (n / NX) % NY, k = n / (NX * NY);
                x[n] = stoke_inverse_diagonal(type[n]) * (b[n] + stoke_neighbours(x, i, j, k, (size_t)n));
            }
}
