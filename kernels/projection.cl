/* The velocity side of the projection (solver/step/pressure.cpp): prescribed faces set (faces
 * touching a solid take the solid's velocity; wall and inflow domain faces their velocity's normal
 * component), and u -= x_plus - x_minus on every face whose velocity is free, x = p dt / dx being 0
 * outside the fluid cells and beyond open domain faces. One kernel per component; the boundary
 * tests here are per face and cheap next to the stencils. Defines: STOKE_NX, STOKE_NY, STOKE_NZ. */

#define STOKE_FACE_SETUP(AXIS)                                                                        \
    STOKE_FACE_CELLS(AXIS)                                                                            \
    const int a = AXIS == 0 ? i : (AXIS == 1 ? j : k);                                                \
    const int na = AXIS == 0 ? STOKE_NX : (AXIS == 1 ? STOKE_NY : STOKE_NZ);

/* solidMoves 0: every solid is at rest and `solid` is a one-sample placeholder, never read. */
#define STOKE_ENFORCE(name, AXIS)                                                                     \
    __kernel void name(__global float* vel, __global const float* solid, __global const uchar* flags, \
                       int lowSet, int highSet, float lowVel, float highVel, int solidMoves)          \
    {                                                                                                 \
        STOKE_FACE_SETUP(AXIS)                                                                        \
        if (a == 0 && lowSet) vel[f] = lowVel;                                                        \
        else if (a == na && highSet) vel[f] = highVel;                                                \
        else if ((flags[lo] | flags[hi]) & STOKE_CELL_SOLID) vel[f] = solidMoves ? solid[f] : 0.0f;   \
    }

#define STOKE_SUBTRACT_GRADIENT(name, AXIS)                                                           \
    __kernel void name(__global float* vel, __global const stoke_xreal* x, __global const uchar* type,\
                       int lowSet, int highSet)                                                       \
    {                                                                                                 \
        STOKE_FACE_SETUP(AXIS)                                                                        \
        if ((a == 0 && lowSet) || (a == na && highSet)) return;                                       \
        if ((type[lo] | type[hi]) & STOKE_POISSON_SOLID) return;                                      \
        const stoke_xreal xm = a > 0 ? x[lo] : 0, xp = a < na ? x[hi] : 0;                            \
        vel[f] = (float)((stoke_xreal)vel[f] - (xp - xm));                                            \
    }

/* The liquid's ghost-fluid form (solver/step/ghost_fluid.h): a face between a liquid and an air cell
 * sees the air side's ghost pressure, which scales the difference by 1 / theta (scale, per face). */
#define STOKE_SUBTRACT_GRADIENT_GHOST(name, AXIS)                                                     \
    __kernel void name(__global float* vel, __global const stoke_xreal* x, __global const uchar* type,\
                       int lowSet, int highSet, __global const float* scale)                          \
    {                                                                                                 \
        STOKE_FACE_SETUP(AXIS)                                                                        \
        if ((a == 0 && lowSet) || (a == na && highSet)) return;                                       \
        if ((type[lo] | type[hi]) & STOKE_POISSON_SOLID) return;                                      \
        const stoke_xreal xm = a > 0 ? x[lo] : 0, xp = a < na ? x[hi] : 0;                            \
        vel[f] = (float)((stoke_xreal)vel[f] - (stoke_xreal)scale[f] * (xp - xm));                    \
    }

/* The ghost-fluid diagonal beyond the stair-step one (extra, per cell) in A d and in b - A x. */
__kernel void add_extra_diagonal(__global float* q, __global const float* d, __global const float* extra)
{
    const size_t n = get_global_id(0);
    q[n] += extra[n] * d[n];
}
__kernel void subtract_extra_diagonal_x(__global float* r, __global const stoke_xreal* x, __global const float* extra)
{
    const size_t n = get_global_id(0);
    r[n] = (float)((stoke_xreal)r[n] - (stoke_xreal)extra[n] * x[n]);
}

/* The fine level of the multigrid preconditioner with the ghost diagonal, per sample: the scaling
 * sweep, a Gauss-Seidel half-sweep (global size ((NX + 1) / 2, NY, NZ)) and the residual. With the
 * stair-step diagonal alone there, a liquid with thin films (theta near kMinTheta) took 60 CG
 * iterations where these take 7 to 10. */
inline float stoke_ghost_diagonal(uchar t, float e) { return stoke_unknown(t) * (stoke_diagonal(t) + e); }
inline float stoke_ghost_inverse(uchar t, float e)
{
    const float d = stoke_ghost_diagonal(t, e);
    return d != 0.f ? 1.f / d : 0.f;
}
__kernel void smooth_scale_ghost(__global const float* b, __global const uchar* type, __global float* x,
                                 __global const float* extra)
{
    const size_t n = get_global_id(0);
    x[n] = b[n] * stoke_ghost_inverse(type[n], extra[n]);
}
__kernel void smooth_colour_ghost(__global const float* b, __global const uchar* type, __global float* x, int colour,
                                  __global const float* extra)
{
    const int j = get_global_id(1), k = get_global_id(2);
    const int i = 2 * (int)get_global_id(0) + ((j + k + colour) & 1);
    if (i >= NX) return;
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    x[n] = stoke_ghost_inverse(type[n], extra[n]) * (b[n] + stoke_neighbours(x, i, j, k, n));
}
__kernel void stencil_residual_ghost(__global const float* b, __global const float* x, __global const uchar* type,
                                     __global float* res, __global const float* extra)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    const uchar t = type[n];
    res[n] = stoke_unknown(t) * (b[n] - stoke_ghost_diagonal(t, extra[n]) * x[n] + stoke_neighbours(x, i, j, k, n));
}

STOKE_ENFORCE(enforce_u, 0)
STOKE_ENFORCE(enforce_v, 1)
STOKE_ENFORCE(enforce_w, 2)
STOKE_SUBTRACT_GRADIENT(subtract_gradient_u, 0)
STOKE_SUBTRACT_GRADIENT(subtract_gradient_v, 1)
STOKE_SUBTRACT_GRADIENT(subtract_gradient_w, 2)
STOKE_SUBTRACT_GRADIENT_GHOST(subtract_gradient_ghost_u, 0)
STOKE_SUBTRACT_GRADIENT_GHOST(subtract_gradient_ghost_v, 1)
STOKE_SUBTRACT_GRADIENT_GHOST(subtract_gradient_ghost_w, 2)
