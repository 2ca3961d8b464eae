/* Implicit viscous diffusion, the twin of ViscositySolver (solver/step/viscosity.cpp; Stam 1999,
 * sec. 3.3; Bridson 2015, ch. 10): backward Euler, (I - nu dt L) u_new = u_old per MAC component
 * on its own faces, solved by conjugate gradients driven from the host (solver/cl/cl_viscosity.cpp).
 * A face is fixed (a Dirichlet unknown held at its value) where it lies on a prescribed domain face
 * normal to its axis or touches a solid cell. A link across the domain edge along another axis has
 * weight 2 with a ghost term (no-slip wall, inflow: u_ghost = 2 u_wall - u) or weight 0
 * (free-slip wall, open face: zero gradient); the host passes both per side as
 * weight.s[2 d + side] and ghost.s[2 d + side], the ghost already scaled by c = nu dt / dx^2.
 * The sums are added in the CPU's order (FP_CONTRACT off), so the operator repeats its bits.
 * Per sample, one work-item per x-row on CPU devices (STOKE_EACH, common.cl).
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ (cells). */

#define VNX STOKE_NX
#define VNY STOKE_NY
#define VNZ STOKE_NZ

/* Whether face (i, j, k) of component `axis` is fixed: on a prescribed domain face normal to the
 * axis (lowSet, highSet), or beside a solid cell (the cells on either side, clamped at the edge). */
inline int visc_fixed(int axis, int i, int j, int k, __global const uchar* flags, int lowSet, int highSet)
{
    const int a = axis == 0 ? i : (axis == 1 ? j : k);
    const int na = axis == 0 ? VNX : (axis == 1 ? VNY : VNZ);
    if ((a == 0 && lowSet) || (a == na && highSet)) return 1;
    const int iL = axis == 0 ? max(i - 1, 0) : i, iH = axis == 0 ? min(i, VNX - 1) : i;
    const int jL = axis == 1 ? max(j - 1, 0) : j, jH = axis == 1 ? min(j, VNY - 1) : j;
    const int kL = axis == 2 ? max(k - 1, 0) : k, kH = axis == 2 ? min(k, VNZ - 1) : k;
    const uchar lo = flags[stoke_linear_index(iL, jL, kL, VNX, VNY)];
    const uchar hi = flags[stoke_linear_index(iH, jH, kH, VNX, VNY)];
    return ((lo | hi) & STOKE_CELL_SOLID) != 0;
}

/* The edge links of face (i, j, k) of a component with SX by SY by SZ samples: the weight sum w
 * (1 per neighbour inside, weight.s[2 d + side] per missing one) and the ghost sum g, in the CPU's
 * order (the y pair, the z pair, then x low, x high), so that they repeat its bits. */
inline float2 visc_links(int i, int j, int k, int SX, int SY, int SZ, float8 weight, float8 ghostTab)
{
    const int hasXm = i > 0, hasXp = i < SX - 1, hasYm = j > 0, hasYp = j < SY - 1;
    const int hasZm = k > 0, hasZp = k < SZ - 1;
    float w = (hasYm ? 1.f : weight.s2) + (hasYp ? 1.f : weight.s3);
    w += (hasZm ? 1.f : weight.s4) + (hasZp ? 1.f : weight.s5);
    w += hasXm ? 1.f : weight.s0;
    w += hasXp ? 1.f : weight.s1;
    float g = (hasYm ? 0.f : ghostTab.s2) + (hasYp ? 0.f : ghostTab.s3);
    g += (hasZm ? 0.f : ghostTab.s4) + (hasZp ? 0.f : ghostTab.s5);
    g += hasXm ? 0.f : ghostTab.s0;
    g += hasXp ? 0.f : ghostTab.s1;
    return (float2)(w, g);
}

/* The sum of the six neighbours of face n = (i, j, k) of a component with SX by SY by SZ samples,
 * in the CPU's order (x low, x high, y low, ..., 0 beyond the domain); with `diag`, only the free
 * ones (diag != 0). */
inline float visc_neighbour_sum(__global const float* x, __global const float* diag, int i, int j, int k, int SX,
                                int SY, int SZ, size_t n)
{
    const size_t dy = (size_t)SX, dz = (size_t)SX * (size_t)SY;
#define VISC_N(inside, m) ((inside) && (!diag || diag[m] != 0.f) ? x[m] : 0.f)
    const float s = VISC_N(i > 0, n - 1) + VISC_N(i < SX - 1, n + 1) + VISC_N(j > 0, n - dy) +
                    VISC_N(j < SY - 1, n + dy) + VISC_N(k > 0, n - dz) + VISC_N(k < SZ - 1, n + dz);
#undef VISC_N
    return s;
}

/* The operator's diagonal 1 + c w on free faces, 0 on fixed ones: the free-face mask every later
 * kernel reads (a free diagonal is at least 1). */
#define STOKE_VISC_DIAGONAL(name, AXIS)                                                               \
    __kernel void name(__global const uchar* flags, int lowSet, int highSet, float c, float8 weight,  \
                       __global float* diag)                                                          \
    {                                                                                                 \
        const int SX = VNX + (AXIS == 0), SY = VNY + (AXIS == 1), SZ = VNZ + (AXIS == 2);             \
        STOKE_EACH(SX)                                                                                \
        {                                                                                             \
            const size_t n = stoke_face_index(AXIS, i, j, k, VNX, VNY);                               \
            const float w = visc_links(i, j, k, SX, SY, SZ, weight, (float8)(0.f)).x;                 \
            diag[n] = visc_fixed(AXIS, i, j, k, flags, lowSet, highSet) ? 0.f : 1.f + c * w;          \
        }                                                                                             \
    }

/* The start of CG from x0 = u_old: r = p = b - A x0 on free faces and b = u_old + ghosts +
 * c (fixed neighbours), formed as the CPU does: r0 + A_ff x0, A the full operator (fixed
 * neighbours included) and A_ff its free-face part (a neighbour with diag 0 counts 0). Every
 * output is 0 on fixed faces, which is what lets visc_apply drop them from the neighbour sums. */
#define STOKE_VISC_INIT(name, AXIS)                                                                   \
    __kernel void name(__global const float* x, __global const float* diag, float c, float8 weight,   \
                       float8 ghostTab, __global float* r, __global float* p, __global float* b)      \
    {                                                                                                 \
        const int SX = VNX + (AXIS == 0), SY = VNY + (AXIS == 1), SZ = VNZ + (AXIS == 2);             \
        STOKE_EACH(SX)                                                                                \
        {                                                                                             \
            const size_t n = stoke_face_index(AXIS, i, j, k, VNX, VNY);                               \
            const float d = diag[n];                                                                  \
            const float g = visc_links(i, j, k, SX, SY, SZ, weight, ghostTab).y;                      \
            /* The neighbours (a missing one adds 0): all, and the free ones. */                      \
            const float all = visc_neighbour_sum(x, 0, i, j, k, SX, SY, SZ, n);                       \
            const float freeSum = visc_neighbour_sum(x, diag, i, j, k, SX, SY, SZ, n);                \
            const float res = x[n] + g - (d * x[n] - c * all);                                        \
            const int isFree = d != 0.f;                                                              \
            r[n] = isFree ? res : 0.f;                                                                \
            p[n] = isFree ? res : 0.f;                                                                \
            b[n] = isFree ? res + (d * x[n] - c * freeSum) : 0.f;                                     \
        }                                                                                             \
    }

/* out = A_ff p, CG's operator: diag is 0 on fixed faces and p is 0 there, so a fixed neighbour adds
 * nothing; a missing neighbour (the domain edge) adds 0 as well. */
#define STOKE_VISC_APPLY(name, AXIS)                                                                  \
    __kernel void name(__global const float* diag, __global const float* p, float c, __global float* out) \
    {                                                                                                 \
        const int SX = VNX + (AXIS == 0), SY = VNY + (AXIS == 1), SZ = VNZ + (AXIS == 2);             \
        STOKE_EACH(SX)                                                                                \
        {                                                                                             \
            const size_t n = stoke_face_index(AXIS, i, j, k, VNX, VNY);                               \
            const float sum = visc_neighbour_sum(p, 0, i, j, k, SX, SY, SZ, n);                       \
            const float d = diag[n];                                                                  \
            out[n] = d != 0.f ? d * p[n] - c * sum : 0.f;                                             \
        }                                                                                             \
    }

STOKE_VISC_DIAGONAL(visc_diagonal_u, 0)
STOKE_VISC_DIAGONAL(visc_diagonal_v, 1)
STOKE_VISC_DIAGONAL(visc_diagonal_w, 2)
STOKE_VISC_INIT(visc_init_u, 0)
STOKE_VISC_INIT(visc_init_v, 1)
STOKE_VISC_INIT(visc_init_w, 2)
STOKE_VISC_APPLY(visc_apply_u, 0)
STOKE_VISC_APPLY(visc_apply_v, 1)
STOKE_VISC_APPLY(visc_apply_w, 2)

/* x += alpha p, r -= alpha ap (fixed faces have p = ap = 0 and keep their x). */
__kernel void visc_update(__global float* x, __global float* r, __global const float* p, __global const float* ap,
                          float alpha)
{
    const size_t n = get_global_id(0);
    x[n] += alpha * p[n];
    r[n] -= alpha * ap[n];
}

/* p = r + beta p. */
__kernel void visc_direction(__global float* p, __global const float* r, float beta)
{
    const size_t n = get_global_id(0);
    p[n] = r[n] + beta * p[n];
}

/* b = 0: the solution is 0 on every free face (diag != 0), fixed faces keep their value. */
__kernel void visc_clear_free(__global float* x, __global const float* diag)
{
    const size_t n = get_global_id(0);
    if (diag[n] != 0.f) x[n] = 0.f;
}
