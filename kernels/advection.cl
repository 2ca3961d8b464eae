/* Advection (Stam 1999; Selle et al. 2008): the device twin of solver/step/advection.cpp and the
 * scalar reference samplers of solver/step/interp_trilinear.h, repeated operation for operation
 * (the same clamps, lerps and operand order, FP_CONTRACT off) so that a sample gets the CPU's bits.
 * RK2 departure points in each field's own index space, trilinear sampling with constant
 * extrapolation, and MacCormack's correction reverting to the forward value outside the extrema of
 * the 8 samples the forward step read. Scalars advected together share one backtrace (up to
 * STOKE_GROUP fields per launch, as the CPU's groups do); the forward pass stores each field's
 * bounds beside its forward value, since on a CPU device retracing costs far more than two more
 * fields to write and read.
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ (cells); STOKE_ROWS (1: one work-item per x-row, the fast
 * form on CPU devices, docs/toolchain.md; 0: one per sample, for GPUs).
 * Layouts: -1 cell centred, 0/1/2 the u/v/w faces. */

#define NX STOKE_NX
#define NY STOKE_NY
#define NZ STOKE_NZ

/* The lower sample of the bracket of coordinate g on an axis of n samples; *t the upper weight. */
STOKE_INLINE int stoke_bracket(int n, float g, float* t)
{
    g = g > 0.f ? g : 0.f; /* a NaN reads sample 0 */
    g = stoke_min(g, (float)(n - 1));
    const int i = (int)stoke_min(g, (float)(n > 1 ? n - 2 : 0));
    *t = g - (float)i;
    return i;
}

typedef struct {
    int i, j, k;
    float tx, ty, tz;
} Corner;

/* The 8 samples around the bracketed point, as interp::Corners orders them. */
STOKE_INLINE void stoke_corners(__global const float* f, int sx, int sy, int sz, const Corner* c, float s[8])
{
    const size_t ys = sy > 1 ? (size_t)sx : 0, zs = sz > 1 ? (size_t)sx * (size_t)sy : 0;
    const size_t xs = sx > 1 ? 1 : 0;
    const size_t p00 = stoke_linear_index(c->i, c->j, c->k, sx, sy);
    const size_t p10 = p00 + ys, p01 = p00 + zs, p11 = p01 + ys;
    s[0] = f[p00];
    s[1] = f[p00 + xs];
    s[2] = f[p10];
    s[3] = f[p10 + xs];
    s[4] = f[p01];
    s[5] = f[p01 + xs];
    s[6] = f[p11];
    s[7] = f[p11 + xs];
}

STOKE_INLINE float stoke_blend(const float s[8], const Corner* c)
{
    const float c00 = stoke_lerp(s[0], s[1], c->tx);
    const float c10 = stoke_lerp(s[2], s[3], c->tx);
    const float c01 = stoke_lerp(s[4], s[5], c->tx);
    const float c11 = stoke_lerp(s[6], s[7], c->tx);
    return stoke_lerp(stoke_lerp(c00, c10, c->ty), stoke_lerp(c01, c11, c->ty), c->tz);
}

STOKE_INLINE Corner stoke_bracket3(int sx, int sy, int sz, float gx, float gy, float gz)
{
    Corner c;
    c.i = stoke_bracket(sx, gx, &c.tx);
    c.j = stoke_bracket(sy, gy, &c.ty);
    c.k = stoke_bracket(sz, gz, &c.tz);
    return c;
}

STOKE_INLINE float stoke_trilinear(__global const float* f, int sx, int sy, int sz, float gx, float gy, float gz)
{
    const Corner c = stoke_bracket3(sx, sy, sz, gx, gy, gz);
    float s[8];
    stoke_corners(f, sx, sy, sz, &c, s);
    return stoke_blend(s, &c);
}

/* Velocity at a point q in cell-index space (interp::velocityAtCellIndex). */
STOKE_INLINE void stoke_velocity_at(__global const float* u, __global const float* v, __global const float* w,
                              float qx, float qy, float qz, float* ux, float* uy, float* uz)
{
    Corner c;
    float tcx, tfx, tcy, tfy, tcz, tfz;
    const int cx = stoke_bracket(NX, qx, &tcx), fx = stoke_bracket(NX + 1, qx + 0.5f, &tfx);
    const int cy = stoke_bracket(NY, qy, &tcy), fy = stoke_bracket(NY + 1, qy + 0.5f, &tfy);
    const int cz = stoke_bracket(NZ, qz, &tcz), fz = stoke_bracket(NZ + 1, qz + 0.5f, &tfz);
    float s[8];
    c.i = fx; c.tx = tfx; c.j = cy; c.ty = tcy; c.k = cz; c.tz = tcz;
    stoke_corners(u, NX + 1, NY, NZ, &c, s);
    *ux = stoke_blend(s, &c);
    c.i = cx; c.tx = tcx; c.j = fy; c.ty = tfy; c.k = cz; c.tz = tcz;
    stoke_corners(v, NX, NY + 1, NZ, &c, s);
    *uy = stoke_blend(s, &c);
    c.i = cx; c.tx = tcx; c.j = cy; c.ty = tcy; c.k = fz; c.tz = tfz;
    stoke_corners(w, NX, NY, NZ + 1, &c, s);
    *uz = stoke_blend(s, &c);
}

#define IU(a, b, c) stoke_face_index(0, (a), (b), (c), NX, NY)
#define IV(a, b, c) stoke_face_index(1, (a), (b), (c), NX, NY)
#define IW(a, b, c) stoke_face_index(2, (a), (b), (c), NX, NY)

STOKE_INLINE float stoke_mean4(__global const float* f, size_t a, size_t b, size_t c, size_t d)
{
    return stoke_lerp(stoke_lerp(f[a], f[b], 0.5f), stoke_lerp(f[c], f[d], 0.5f), 0.5f);
}

/* Velocity at sample (i, j, k) of a field of the given layout (interp::velocityAtSample). */
STOKE_INLINE void stoke_velocity_at_sample(int layout, __global const float* u, __global const float* v,
                                     __global const float* w, int i, int j, int k, float* ux, float* uy,
                                     float* uz)
{
    if (layout < 0) {
        *ux = stoke_lerp(u[IU(i, j, k)], u[IU(i + 1, j, k)], 0.5f);
        *uy = stoke_lerp(v[IV(i, j, k)], v[IV(i, j + 1, k)], 0.5f);
        *uz = stoke_lerp(w[IW(i, j, k)], w[IW(i, j, k + 1)], 0.5f);
    } else if (layout == 0) {
        const int im = max(i - 1, 0), ip = min(i, NX - 1);
        *ux = u[IU(i, j, k)];
        *uy = stoke_mean4(v, IV(im, j, k), IV(ip, j, k), IV(im, j + 1, k), IV(ip, j + 1, k));
        *uz = stoke_mean4(w, IW(im, j, k), IW(ip, j, k), IW(im, j, k + 1), IW(ip, j, k + 1));
    } else if (layout == 1) {
        const int jm = max(j - 1, 0), jp = min(j, NY - 1);
        *ux = stoke_mean4(u, IU(i, jm, k), IU(i + 1, jm, k), IU(i, jp, k), IU(i + 1, jp, k));
        *uy = v[IV(i, j, k)];
        *uz = stoke_mean4(w, IW(i, jm, k), IW(i, jm, k + 1), IW(i, jp, k), IW(i, jp, k + 1));
    } else {
        const int km = max(k - 1, 0), kp = min(k, NZ - 1);
        *ux = stoke_mean4(u, IU(i, j, km), IU(i + 1, j, km), IU(i, j, kp), IU(i + 1, j, kp));
        *uy = stoke_mean4(v, IV(i, j, km), IV(i, j + 1, km), IV(i, j, kp), IV(i, j + 1, kp));
        *uz = w[IW(i, j, k)];
    }
}

/* The RK2 departure point of sample (i, j, k) after s = dt / dx cells per (m/s)
 * (interp::departureAt), in the field's own index space. */
STOKE_INLINE void stoke_departure(int layout, __global const float* u, __global const float* v,
                            __global const float* w, float s, int i, int j, int k, float* gx, float* gy,
                            float* gz)
{
    const float halfS = 0.5f * s;
    const float qx = (float)i + (layout == 0 ? -0.5f : 0.f);
    const float qy = (float)j + (layout == 1 ? -0.5f : 0.f);
    const float qz = (float)k + (layout == 2 ? -0.5f : 0.f);
    float ux, uy, uz;
    stoke_velocity_at_sample(layout, u, v, w, i, j, k, &ux, &uy, &uz);
    float mx, my, mz;
    stoke_velocity_at(u, v, w, qx - halfS * ux, qy - halfS * uy, qz - halfS * uz, &mx, &my, &mz);
    *gx = (float)i - s * mx;
    *gy = (float)j - s * my;
    *gz = (float)k - s * mz;
}

#define STOKE_SIDX(SX, SY) stoke_linear_index(i, j, k, (SX), (SY))

#if STOKE_ROWS
/* The row form: one work-item per x-row, 8 consecutive samples at a time in float8 lanes (the
 * loop vectoriser of PoCL's LLVM judges the gathers not worth it, so the lanes are written out).
 * Lane for lane the same IEEE operations in the same order as the scalar form above, so the same
 * bits; a row's last samples repeat its last lane, whose stores are skipped. Indices are 32-bit
 * (every field has fewer than 2^31 samples, checked on the host). */
typedef float8 F8;
typedef int8 I8;
#define LANES ((I8)(0, 1, 2, 3, 4, 5, 6, 7))

/* Lanes whose indices are consecutive samples of one row (lane l at p.s0 + l), as a row's own
 * samples are and as brackets are wherever the flow barely changes over 8 cells (most of a smoke
 * domain): those load as one vector. */
STOKE_INLINE int v_run(I8 p) { return all((p - LANES) == (I8)(p.s0)); }

STOKE_INLINE F8 v_gather(__global const float* f, I8 p)
{
    if (v_run(p)) return vload8(0, f + p.s0);
    return (F8)(f[p.s0], f[p.s1], f[p.s2], f[p.s3], f[p.s4], f[p.s5], f[p.s6], f[p.s7]);
}
#define G8(f, p) v_gather((f), (p))

STOKE_INLINE F8 v_min(F8 a, F8 b) { return select(a, b, b < a); }
STOKE_INLINE F8 v_max(F8 a, F8 b) { return select(a, b, a < b); }
STOKE_INLINE F8 v_lerp(F8 a, F8 b, F8 t) { return a + t * (b - a); }

STOKE_INLINE I8 v_bracket(int n, F8 g, F8* t)
{
    g = select((F8)0.f, g, g > 0.f);
    g = v_min(g, (F8)(float)(n - 1));
    const I8 i = convert_int8(v_min(g, (F8)(float)(n > 1 ? n - 2 : 0)));
    *t = g - convert_float8(i);
    return i;
}

typedef struct {
    I8 i, j, k;
    F8 tx, ty, tz;
} Corner8;

/* A row's samples at the lanes' brackets (lo) and one cell up (hi): two plain vector loads for a
 * run, else each lane's pair as one 64-bit load. The same values either way. */
STOKE_INLINE void v_pairs(__global const float* f, I8 p, int run, F8* lo, F8* hi)
{
    if (run) {
        *lo = vload8(0, f + p.s0);
        *hi = vload8(0, f + p.s0 + 1);
        return;
    }
    const float2 a0 = vload2(0, f + p.s0), a1 = vload2(0, f + p.s1), a2 = vload2(0, f + p.s2),
                 a3 = vload2(0, f + p.s3), a4 = vload2(0, f + p.s4), a5 = vload2(0, f + p.s5),
                 a6 = vload2(0, f + p.s6), a7 = vload2(0, f + p.s7);
    *lo = (F8)(a0.x, a1.x, a2.x, a3.x, a4.x, a5.x, a6.x, a7.x);
    *hi = (F8)(a0.y, a1.y, a2.y, a3.y, a4.y, a5.y, a6.y, a7.y);
}

STOKE_INLINE void v_corners(__global const float* f, int sx, int sy, int sz, const Corner8* c, F8 s[8])
{
    const int ys = sy > 1 ? sx : 0, zs = sz > 1 ? sx * sy : 0, xs = sx > 1 ? 1 : 0;
    const I8 p00 = stoke_linear_index8(c->i, c->j, c->k, sx, sy);
    const I8 p10 = p00 + ys, p01 = p00 + zs, p11 = p01 + ys;
    if (xs) {
        /* p10, p01 and p11 are p00 shifted by constants: one test for all four rows. */
        const int run = v_run(p00);
        v_pairs(f, p00, run, &s[0], &s[1]);
        v_pairs(f, p10, run, &s[2], &s[3]);
        v_pairs(f, p01, run, &s[4], &s[5]);
        v_pairs(f, p11, run, &s[6], &s[7]);
        return;
    }
    s[0] = G8(f, p00);
    s[1] = G8(f, p00 + xs);
    s[2] = G8(f, p10);
    s[3] = G8(f, p10 + xs);
    s[4] = G8(f, p01);
    s[5] = G8(f, p01 + xs);
    s[6] = G8(f, p11);
    s[7] = G8(f, p11 + xs);
}

STOKE_INLINE F8 v_blend(const F8 s[8], const Corner8* c)
{
    const F8 c00 = v_lerp(s[0], s[1], c->tx);
    const F8 c10 = v_lerp(s[2], s[3], c->tx);
    const F8 c01 = v_lerp(s[4], s[5], c->tx);
    const F8 c11 = v_lerp(s[6], s[7], c->tx);
    return v_lerp(v_lerp(c00, c10, c->ty), v_lerp(c01, c11, c->ty), c->tz);
}

STOKE_INLINE Corner8 v_bracket3(int sx, int sy, int sz, F8 gx, F8 gy, F8 gz)
{
    Corner8 c;
    c.i = v_bracket(sx, gx, &c.tx);
    c.j = v_bracket(sy, gy, &c.ty);
    c.k = v_bracket(sz, gz, &c.tz);
    return c;
}

STOKE_INLINE F8 v_trilinear(__global const float* f, int sx, int sy, int sz, F8 gx, F8 gy, F8 gz)
{
    const Corner8 c = v_bracket3(sx, sy, sz, gx, gy, gz);
    F8 s[8];
    v_corners(f, sx, sy, sz, &c, s);
    return v_blend(s, &c);
}

STOKE_INLINE void v_velocity_at(__global const float* u, __global const float* v, __global const float* w, F8 qx,
                          F8 qy, F8 qz, F8* ux, F8* uy, F8* uz)
{
    Corner8 c;
    F8 tcx, tfx, tcy, tfy, tcz, tfz;
    const I8 cx = v_bracket(NX, qx, &tcx), fx = v_bracket(NX + 1, qx + 0.5f, &tfx);
    const I8 cy = v_bracket(NY, qy, &tcy), fy = v_bracket(NY + 1, qy + 0.5f, &tfy);
    const I8 cz = v_bracket(NZ, qz, &tcz), fz = v_bracket(NZ + 1, qz + 0.5f, &tfz);
    F8 s[8];
    c.i = fx; c.tx = tfx; c.j = cy; c.ty = tcy; c.k = cz; c.tz = tcz;
    v_corners(u, NX + 1, NY, NZ, &c, s);
    *ux = v_blend(s, &c);
    c.i = cx; c.tx = tcx; c.j = fy; c.ty = tfy; c.k = cz; c.tz = tcz;
    v_corners(v, NX, NY + 1, NZ, &c, s);
    *uy = v_blend(s, &c);
    c.i = cx; c.tx = tcx; c.j = cy; c.ty = tcy; c.k = fz; c.tz = tfz;
    v_corners(w, NX, NY, NZ + 1, &c, s);
    *uz = v_blend(s, &c);
}

#define VU(a, b, c) stoke_face_index8(0, (a), (b), (c), NX, NY)
#define VV(a, b, c) stoke_face_index8(1, (a), (b), (c), NX, NY)
#define VW(a, b, c) stoke_face_index8(2, (a), (b), (c), NX, NY)

STOKE_INLINE F8 v_mean4(__global const float* f, I8 a, I8 b, I8 c, I8 d)
{
    return v_lerp(v_lerp(G8(f, a), G8(f, b), (F8)0.5f), v_lerp(G8(f, c), G8(f, d), (F8)0.5f), (F8)0.5f);
}

STOKE_INLINE void v_velocity_at_sample(int layout, __global const float* u, __global const float* v,
                                 __global const float* w, I8 i, int j, int k, F8* ux, F8* uy, F8* uz)
{
    const F8 h = (F8)0.5f;
    if (layout < 0) {
        *ux = v_lerp(G8(u, VU(i, j, k)), G8(u, VU(i + 1, j, k)), h);
        *uy = v_lerp(G8(v, VV(i, j, k)), G8(v, VV(i, j + 1, k)), h);
        *uz = v_lerp(G8(w, VW(i, j, k)), G8(w, VW(i, j, k + 1)), h);
    } else if (layout == 0) {
        const I8 im = max(i - 1, (I8)0), ip = min(i, (I8)(NX - 1));
        *ux = G8(u, VU(i, j, k));
        *uy = v_mean4(v, VV(im, j, k), VV(ip, j, k), VV(im, j + 1, k), VV(ip, j + 1, k));
        *uz = v_mean4(w, VW(im, j, k), VW(ip, j, k), VW(im, j, k + 1), VW(ip, j, k + 1));
    } else if (layout == 1) {
        const int jm = max(j - 1, 0), jp = min(j, NY - 1);
        *ux = v_mean4(u, VU(i, jm, k), VU(i + 1, jm, k), VU(i, jp, k), VU(i + 1, jp, k));
        *uy = G8(v, VV(i, j, k));
        *uz = v_mean4(w, VW(i, jm, k), VW(i, jm, k + 1), VW(i, jp, k), VW(i, jp, k + 1));
    } else {
        const int km = max(k - 1, 0), kp = min(k, NZ - 1);
        *ux = v_mean4(u, VU(i, j, km), VU(i + 1, j, km), VU(i, j, kp), VU(i + 1, j, kp));
        *uy = v_mean4(v, VV(i, j, km), VV(i, j + 1, km), VV(i, j, kp), VV(i, j + 1, kp));
        *uz = G8(w, VW(i, j, k));
    }
}

STOKE_INLINE void v_departure(int layout, __global const float* u, __global const float* v, __global const float* w,
                        float s, I8 i, int j, int k, F8* gx, F8* gy, F8* gz)
{
    const float halfS = 0.5f * s;
    const F8 fi = convert_float8(i);
    const F8 qx = fi + (layout == 0 ? -0.5f : 0.f);
    const F8 qy = (F8)((float)j + (layout == 1 ? -0.5f : 0.f));
    const F8 qz = (F8)((float)k + (layout == 2 ? -0.5f : 0.f));
    F8 ux, uy, uz;
    v_velocity_at_sample(layout, u, v, w, i, j, k, &ux, &uy, &uz);
    F8 mx, my, mz;
    v_velocity_at(u, v, w, qx - halfS * ux, qy - halfS * uy, qz - halfS * uz, &mx, &my, &mz);
    *gx = fi - s * mx;
    *gy = (F8)(float)j - s * my;
    *gz = (F8)(float)k - s * mz;
}

/* Stores the lanes of x that lie in the row (i0 .. i0 + 7 clipped to SX). */
STOKE_INLINE void v_store(__global float* f, size_t row, int i0, int sx, F8 x)
{
    if (i0 + 8 <= sx) {
        vstore8(x, 0, f + row + (size_t)i0);
        return;
    }
    float t[8];
    vstore8(x, 0, t);
    for (int l = 0; l < 8; ++l)
        if (i0 + l < sx) f[row + (size_t)(i0 + l)] = t[l];
}
STOKE_INLINE F8 v_load(__global const float* f, size_t row, I8 i) { return G8(f + row, i); }

STOKE_INLINE F8 v_lo8(const F8 q[8])
{
    return v_min(v_min(v_min(q[0], q[1]), v_min(q[2], q[3])), v_min(v_min(q[4], q[5]), v_min(q[6], q[7])));
}
STOKE_INLINE F8 v_hi8(const F8 q[8])
{
    return v_max(v_max(v_max(q[0], q[1]), v_max(q[2], q[3])), v_max(v_max(q[4], q[5]), v_max(q[6], q[7])));
}

#define STOKE_ROW_LOOP(SX, SY)                                                                        \
    const int j = get_global_id(0), k = get_global_id(1);                                             \
    const size_t row = stoke_linear_index(0, j, k, (SX), (SY));                                       \
    for (int i0 = 0; i0 < (SX); i0 += 8)

#define STOKE_LANES(SX) const I8 i = min(i0 + LANES, (I8)((SX) - 1));

#define STOKE_ADVECT_SL(name, LAYOUT, SX, SY, SZ)                                                     \
    __kernel void name(__global const float* src, __global float* dst, __global const float* u,       \
                       __global const float* v, __global const float* w, float s)                     \
    {                                                                                                 \
        STOKE_ROW_LOOP(SX, SY)                                                                        \
        {                                                                                             \
            STOKE_LANES(SX)                                                                           \
            F8 gx, gy, gz;                                                                            \
            v_departure(LAYOUT, u, v, w, s, i, j, k, &gx, &gy, &gz);                                  \
            v_store(dst, row, i0, SX, v_trilinear(src, SX, SY, SZ, gx, gy, gz));                      \
        }                                                                                             \
    }

#define STOKE_ADVECT_FWD(name, LAYOUT, SX, SY, SZ)                                                    \
    __kernel void name(__global const float* src, __global float* fwd, __global float* lo,            \
                       __global float* hi, __global const float* u, __global const float* v,          \
                       __global const float* w, float s)                                              \
    {                                                                                                 \
        STOKE_ROW_LOOP(SX, SY)                                                                        \
        {                                                                                             \
            STOKE_LANES(SX)                                                                           \
            F8 gx, gy, gz;                                                                            \
            v_departure(LAYOUT, u, v, w, s, i, j, k, &gx, &gy, &gz);                                  \
            const Corner8 c = v_bracket3(SX, SY, SZ, gx, gy, gz);                                     \
            F8 q[8];                                                                                  \
            v_corners(src, SX, SY, SZ, &c, q);                                                        \
            v_store(fwd, row, i0, SX, v_blend(q, &c));                                                \
            v_store(lo, row, i0, SX, v_lo8(q));                                                       \
            v_store(hi, row, i0, SX, v_hi8(q));                                                       \
        }                                                                                             \
    }

#define STOKE_ADVECT_MC(name, LAYOUT, SX, SY, SZ)                                                     \
    __kernel void name(__global const float* src, __global const float* fwd, __global const float* lo,\
                       __global const float* hi, __global float* dst, __global const float* u,        \
                       __global const float* v, __global const float* w, float s)                     \
    {                                                                                                 \
        STOKE_ROW_LOOP(SX, SY)                                                                        \
        {                                                                                             \
            STOKE_LANES(SX)                                                                           \
            F8 gx, gy, gz;                                                                            \
            v_departure(LAYOUT, u, v, w, -s, i, j, k, &gx, &gy, &gz);                                 \
            const F8 back = v_trilinear(fwd, SX, SY, SZ, gx, gy, gz);                                 \
            const F8 f = v_load(fwd, row, i);                                                         \
            const F8 phi = f + 0.5f * (v_load(src, row, i) - back);                                   \
            const I8 out = (phi < v_load(lo, row, i)) | (phi > v_load(hi, row, i));                   \
            v_store(dst, row, i0, SX, select(phi, f, out));                                           \
        }                                                                                             \
    }

STOKE_ADVECT_SL(advect_sl_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_SL(advect_sl_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_SL(advect_sl_w, 2, NX, NY, NZ + 1)
STOKE_ADVECT_FWD(advect_fwd_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_FWD(advect_fwd_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_FWD(advect_fwd_w, 2, NX, NY, NZ + 1)
STOKE_ADVECT_MC(advect_mc_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_MC(advect_mc_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_MC(advect_mc_w, 2, NX, NY, NZ + 1)

#define STOKE_SCALAR_ARGS(q) __global const float* q##0, __global const float* q##1, \
                             __global const float* q##2, __global const float* q##3
#define STOKE_SCALAR_OUT(q) __global float* q##0, __global float* q##1, __global float* q##2, __global float* q##3

__kernel void advect_sl_cells(STOKE_SCALAR_ARGS(src), STOKE_SCALAR_OUT(dst), __global const float* u,
                              __global const float* v, __global const float* w, float s, int count)
{
    __global const float* srcs[4] = {src0, src1, src2, src3};
    __global float* dsts[4] = {dst0, dst1, dst2, dst3};
    STOKE_ROW_LOOP(NX, NY)
    {
        STOKE_LANES(NX)
        F8 gx, gy, gz;
        v_departure(-1, u, v, w, s, i, j, k, &gx, &gy, &gz);
        const Corner8 c = v_bracket3(NX, NY, NZ, gx, gy, gz);
        for (int f = 0; f < 4; ++f) {
            if (f >= count) break;
            F8 q[8];
            v_corners(srcs[f], NX, NY, NZ, &c, q);
            v_store(dsts[f], row, i0, NX, v_blend(q, &c));
        }
    }
}

__kernel void advect_fwd_cells(STOKE_SCALAR_ARGS(src), STOKE_SCALAR_OUT(fwd), STOKE_SCALAR_OUT(lo),
                               STOKE_SCALAR_OUT(hi), __global const float* u, __global const float* v,
                               __global const float* w, float s, int count)
{
    /* The fields one by one, written out (no arrays of pointers: PoCL then keeps them in registers). */
#define STOKE_FWD_FIELD(f)                                                                            \
    if (count > f) {                                                                                  \
        F8 q[8];                                                                                      \
        v_corners(src##f, NX, NY, NZ, &c, q);                                                         \
        v_store(fwd##f, row, i0, NX, v_blend(q, &c));                                                 \
        v_store(lo##f, row, i0, NX, v_lo8(q));                                                        \
        v_store(hi##f, row, i0, NX, v_hi8(q));                                                        \
    }
    STOKE_ROW_LOOP(NX, NY)
    {
        STOKE_LANES(NX)
        F8 gx, gy, gz;
        v_departure(-1, u, v, w, s, i, j, k, &gx, &gy, &gz);
        const Corner8 c = v_bracket3(NX, NY, NZ, gx, gy, gz);
        STOKE_FWD_FIELD(0)
        STOKE_FWD_FIELD(1)
        STOKE_FWD_FIELD(2)
        STOKE_FWD_FIELD(3)
    }
#undef STOKE_FWD_FIELD
}

__kernel void advect_mc_cells(STOKE_SCALAR_OUT(field), STOKE_SCALAR_ARGS(fwd), STOKE_SCALAR_ARGS(lo),
                              STOKE_SCALAR_ARGS(hi), __global const float* u, __global const float* v,
                              __global const float* w, float s, int count)
{
#define STOKE_MC_FIELD(f)                                                                             \
    if (count > f) {                                                                                  \
        F8 q[8];                                                                                      \
        v_corners(fwd##f, NX, NY, NZ, &c, q);                                                         \
        const F8 back = v_blend(q, &c);                                                               \
        const F8 fw = v_load(fwd##f, row, i);                                                         \
        const F8 phi = fw + 0.5f * (v_load(field##f, row, i) - back);                                 \
        const I8 out = (phi < v_load(lo##f, row, i)) | (phi > v_load(hi##f, row, i));                 \
        v_store(field##f, row, i0, NX, select(phi, fw, out));                                         \
    }
    STOKE_ROW_LOOP(NX, NY)
    {
        STOKE_LANES(NX)
        F8 gx, gy, gz;
        v_departure(-1, u, v, w, -s, i, j, k, &gx, &gy, &gz);
        const Corner8 c = v_bracket3(NX, NY, NZ, gx, gy, gz);
        STOKE_MC_FIELD(0)
        STOKE_MC_FIELD(1)
        STOKE_MC_FIELD(2)
        STOKE_MC_FIELD(3)
    }
#undef STOKE_MC_FIELD
}

#else
/* The per-sample form (GPUs): one work-item per sample. */
#define STOKE_SAMPLES(SX)                                                                             \
    const int j = get_global_id(1), k = get_global_id(2);                                             \
    for (int i = get_global_id(0); i < (SX); i += (SX))

/* The bounds of the 8 samples a forward step read. */
STOKE_INLINE float stoke_lo8(const float q[8])
{
    return stoke_min(stoke_min(stoke_min(q[0], q[1]), stoke_min(q[2], q[3])),
                     stoke_min(stoke_min(q[4], q[5]), stoke_min(q[6], q[7])));
}
STOKE_INLINE float stoke_hi8(const float q[8])
{
    return stoke_max(stoke_max(stoke_max(q[0], q[1]), stoke_max(q[2], q[3])),
                     stoke_max(stoke_max(q[4], q[5]), stoke_max(q[6], q[7])));
}


/* Semi-Lagrangian: dst = src at the departure point, for one face component. */
#define STOKE_ADVECT_SL(name, LAYOUT, SX, SY, SZ)                                                     \
    __kernel void name(__global const float* src, __global float* dst, __global const float* u,       \
                       __global const float* v, __global const float* w, float s)                     \
    {                                                                                                 \
        STOKE_SAMPLES(SX)                                                                             \
        {                                                                                             \
            float gx, gy, gz;                                                                         \
            stoke_departure(LAYOUT, u, v, w, s, i, j, k, &gx, &gy, &gz);                              \
            dst[STOKE_SIDX(SX, SY)] = stoke_trilinear(src, SX, SY, SZ, gx, gy, gz);                   \
        }                                                                                             \
    }

/* MacCormack's forward step for one face component: the semi-Lagrangian value and the bounds of
 * its 8 samples. */
#define STOKE_ADVECT_FWD(name, LAYOUT, SX, SY, SZ)                                                    \
    __kernel void name(__global const float* src, __global float* fwd, __global float* lo,            \
                       __global float* hi, __global const float* u, __global const float* v,          \
                       __global const float* w, float s)                                              \
    {                                                                                                 \
        STOKE_SAMPLES(SX)                                                                             \
        {                                                                                             \
            float gx, gy, gz;                                                                         \
            stoke_departure(LAYOUT, u, v, w, s, i, j, k, &gx, &gy, &gz);                              \
            const Corner c = stoke_bracket3(SX, SY, SZ, gx, gy, gz);                                  \
            float q[8];                                                                               \
            stoke_corners(src, SX, SY, SZ, &c, q);                                                    \
            const size_t n = STOKE_SIDX(SX, SY);                                                      \
            fwd[n] = stoke_blend(q, &c);                                                              \
            lo[n] = stoke_lo8(q);                                                                     \
            hi[n] = stoke_hi8(q);                                                                     \
        }                                                                                             \
    }

/* MacCormack's correction: fwd traced back gives back; phi = fwd + (src - back) / 2, kept only
 * within [lo, hi]. Reads src at its own sample only, so dst may be src. */
#define STOKE_ADVECT_MC(name, LAYOUT, SX, SY, SZ)                                                     \
    __kernel void name(__global const float* src, __global const float* fwd, __global const float* lo,\
                       __global const float* hi, __global float* dst, __global const float* u,        \
                       __global const float* v, __global const float* w, float s)                     \
    {                                                                                                 \
        STOKE_SAMPLES(SX)                                                                             \
        {                                                                                             \
            float gx, gy, gz;                                                                         \
            stoke_departure(LAYOUT, u, v, w, -s, i, j, k, &gx, &gy, &gz);                             \
            const size_t n = STOKE_SIDX(SX, SY);                                                      \
            const float back = stoke_trilinear(fwd, SX, SY, SZ, gx, gy, gz);                         \
            const float f = fwd[n];                                                                   \
            const float phi = f + 0.5f * (src[n] - back);                                             \
            dst[n] = (phi < lo[n] || phi > hi[n]) ? f : phi;                                          \
        }                                                                                             \
    }

STOKE_ADVECT_SL(advect_sl_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_SL(advect_sl_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_SL(advect_sl_w, 2, NX, NY, NZ + 1)
STOKE_ADVECT_FWD(advect_fwd_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_FWD(advect_fwd_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_FWD(advect_fwd_w, 2, NX, NY, NZ + 1)
STOKE_ADVECT_MC(advect_mc_u, 0, NX + 1, NY, NZ)
STOKE_ADVECT_MC(advect_mc_v, 1, NX, NY + 1, NZ)
STOKE_ADVECT_MC(advect_mc_w, 2, NX, NY, NZ + 1)

/* Cell-centred scalars, `count` (1..4) of them sharing one backtrace. The pointers of unused
 * slots repeat a used one and are never touched. */
#define STOKE_SCALAR_ARGS(q) __global const float* q##0, __global const float* q##1, \
                             __global const float* q##2, __global const float* q##3
#define STOKE_SCALAR_OUT(q) __global float* q##0, __global float* q##1, __global float* q##2, __global float* q##3

/* Semi-Lagrangian: dst_c = src_c at the departure point. */
__kernel void advect_sl_cells(STOKE_SCALAR_ARGS(src), STOKE_SCALAR_OUT(dst), __global const float* u,
                              __global const float* v, __global const float* w, float s, int count)
{
    __global const float* srcs[4] = {src0, src1, src2, src3};
    __global float* dsts[4] = {dst0, dst1, dst2, dst3};
    STOKE_SAMPLES(NX)
    {
        float gx, gy, gz;
        stoke_departure(-1, u, v, w, s, i, j, k, &gx, &gy, &gz);
        const Corner c = stoke_bracket3(NX, NY, NZ, gx, gy, gz);
        const size_t n = STOKE_SIDX(NX, NY);
        for (int f = 0; f < 4; ++f) {
            if (f >= count) break;
            float q[8];
            stoke_corners(srcs[f], NX, NY, NZ, &c, q);
            dsts[f][n] = stoke_blend(q, &c);
        }
    }
}

/* MacCormack's forward step: values and bounds. */
__kernel void advect_fwd_cells(STOKE_SCALAR_ARGS(src), STOKE_SCALAR_OUT(fwd), STOKE_SCALAR_OUT(lo),
                               STOKE_SCALAR_OUT(hi), __global const float* u, __global const float* v,
                               __global const float* w, float s, int count)
{
    __global const float* srcs[4] = {src0, src1, src2, src3};
    __global float* fwds[4] = {fwd0, fwd1, fwd2, fwd3};
    __global float* los[4] = {lo0, lo1, lo2, lo3};
    __global float* his[4] = {hi0, hi1, hi2, hi3};
    STOKE_SAMPLES(NX)
    {
        float gx, gy, gz;
        stoke_departure(-1, u, v, w, s, i, j, k, &gx, &gy, &gz);
        const Corner c = stoke_bracket3(NX, NY, NZ, gx, gy, gz);
        const size_t n = STOKE_SIDX(NX, NY);
        for (int f = 0; f < 4; ++f) {
            if (f >= count) break;
            float q[8];
            stoke_corners(srcs[f], NX, NY, NZ, &c, q);
            fwds[f][n] = stoke_blend(q, &c);
            los[f][n] = stoke_lo8(q);
            his[f][n] = stoke_hi8(q);
        }
    }
}

/* MacCormack's correction, in place: field_c = the limited fwd_c + (field_c - back_c) / 2. */
__kernel void advect_mc_cells(STOKE_SCALAR_OUT(field), STOKE_SCALAR_ARGS(fwd), STOKE_SCALAR_ARGS(lo),
                              STOKE_SCALAR_ARGS(hi), __global const float* u, __global const float* v,
                              __global const float* w, float s, int count)
{
    __global float* fields[4] = {field0, field1, field2, field3};
    __global const float* fwds[4] = {fwd0, fwd1, fwd2, fwd3};
    __global const float* los[4] = {lo0, lo1, lo2, lo3};
    __global const float* his[4] = {hi0, hi1, hi2, hi3};
    STOKE_SAMPLES(NX)
    {
        float gx, gy, gz;
        stoke_departure(-1, u, v, w, -s, i, j, k, &gx, &gy, &gz);
        const Corner c = stoke_bracket3(NX, NY, NZ, gx, gy, gz);
        const size_t n = STOKE_SIDX(NX, NY);
        for (int f = 0; f < 4; ++f) {
            if (f >= count) break;
            float q[8];
            stoke_corners(fwds[f], NX, NY, NZ, &c, q);
            const float back = stoke_blend(q, &c);
            const float fw = fwds[f][n];
            const float phi = fw + 0.5f * (fields[f][n] - back);
            fields[f][n] = (phi < los[f][n] || phi > his[f][n]) ? fw : phi;
        }
    }
}

#endif /* STOKE_ROWS */

/* Dissipation (exact decay over dt) and the inside of solids cleared, in one pass; with fire
 * (hasFire) fuel and flame are cleared in solids too. One work-item per x-row on CPU devices. */
__kernel void dissipate(__global float* density, __global float* temperature, __global float* fuel,
                        __global float* flame, __global const uchar* flags, float keepDensity, float keepHeat,
                        float ambient, int hasFire)
{
    STOKE_EACH(NX)
    {
        const size_t n = STOKE_SIDX(NX, NY);
        const int solid = (flags[n] & STOKE_CELL_SOLID) != 0;
        density[n] = solid ? 0.f : density[n] * keepDensity;
        temperature[n] = solid ? ambient : ambient + (temperature[n] - ambient) * keepHeat;
        if (hasFire && solid) {
            fuel[n] = 0.f;
            flame[n] = 0.f;
        }
    }
}
