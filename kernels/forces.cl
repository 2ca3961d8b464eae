/* Buoyancy (Fedkiw, Stam and Jensen 2001, eq. 8), the twin of addBuoyancy in
 * solver/step/forces.cpp: the acceleration at each face is the mean of its two cells' (a domain
 * face's one inside cell read twice); faces touching a solid get none. Launched over the faces of
 * component `axis` (a define per kernel). Defines: STOKE_NX, STOKE_NY, STOKE_NZ. */

/* The increments of a face between cells lo and hi (a domain face passes its inside cell twice):
 * buoyancy's, and a cell-centred force's mean (vorticity confinement's last pass); none on faces
 * touching a solid. Both kernel forms use them per face. */
inline float stoke_buoyancy_add(__global const float* rho, __global const float* temp, __global const uchar* flag,
                                size_t lo, size_t hi, float ambientK, float alpha, float beta, float scale)
{
    const float aLo = -alpha * rho[lo] + beta * (temp[lo] - ambientK);
    const float aHi = -alpha * rho[hi] + beta * (temp[hi] - ambientK);
    const int solid = ((flag[lo] | flag[hi]) & STOKE_CELL_SOLID) != 0;
    return solid ? 0.f : scale * (0.5f * (aLo + aHi));
}
inline float stoke_face_force_add(__global const float* force, __global const uchar* flag, size_t lo, size_t hi,
                                  float dt)
{
    const int solid = ((flag[lo] | flag[hi]) & STOKE_CELL_SOLID) != 0;
    return solid ? 0.f : dt * (0.5f * (force[lo] + force[hi]));
}

#define STOKE_BUOYANCY(name, AXIS)                                                                    \
    __kernel void name(__global float* vel, __global const float* rho, __global const float* temp,    \
                       __global const uchar* flag, float ambientK, float alpha, float beta, float scale)\
    {                                                                                                 \
        STOKE_FACE_CELLS(AXIS)                                                                        \
        vel[f] += stoke_buoyancy_add(rho, temp, flag, lo, hi, ambientK, alpha, beta, scale);          \
    }

#if !STOKE_ROWS
STOKE_BUOYANCY(buoyancy_u, 0)
STOKE_BUOYANCY(buoyancy_v, 1)
STOKE_BUOYANCY(buoyancy_w, 2)
#endif

/* vel += dt * (the mean of the two cells' force), none on faces touching a solid: how a
 * cell-centred force reaches the staggered velocity (vorticity confinement's last pass). */
#define STOKE_FACE_FORCE(name, AXIS)                                                                  \
    __kernel void name(__global float* vel, __global const float* force, __global const uchar* flag,  \
                       float dt)                                                                      \
    {                                                                                                 \
        STOKE_FACE_CELLS(AXIS)                                                                        \
        vel[f] += stoke_face_force_add(force, flag, lo, hi, dt);                                      \
    }

#if !STOKE_ROWS
STOKE_FACE_FORCE(face_force_u, 0)
STOKE_FACE_FORCE(face_force_v, 1)
STOKE_FACE_FORCE(face_force_w, 2)
#else
/* The row forms for CPU devices: one work-item per row (j, k) of component AXIS's faces; the
 * interior faces in blocks of 8 as vectors of consecutive samples (the cells beside them are
 * consecutive too), the same operations in the same order as the per-face forms above. A face on
 * the x boundary of u takes its one inside cell twice, as there. */
#define STOKE_FACE_ROW(AXIS, FACE1, BLOCK8)                                                             \
    const int j = get_global_id(0), k = get_global_id(1);                                               \
    const int jL = AXIS == 1 ? max(j - 1, 0) : j, jH = AXIS == 1 ? min(j, STOKE_NY - 1) : j;            \
    const int kL = AXIS == 2 ? max(k - 1, 0) : k, kH = AXIS == 2 ? min(k, STOKE_NZ - 1) : k;            \
    const size_t loRow = stoke_linear_index(0, jL, kL, STOKE_NX, STOKE_NY);                             \
    const size_t hiRow = stoke_linear_index(0, jH, kH, STOKE_NX, STOKE_NY);                             \
    const size_t fRow = stoke_face_index(AXIS, 0, j, k, STOKE_NX, STOKE_NY);                            \
    const int faces = STOKE_NX + (AXIS == 0 ? 1 : 0);                                                   \
    /* Face i lies between cells lo = loRow + iLo and hi = hiRow + iHi. */                              \
    int i = 0;                                                                                          \
    if (AXIS == 0) {                                                                                    \
        const size_t lo = loRow, hi = loRow;                                                            \
        FACE1;                                                                                          \
        i = 1;                                                                                          \
    }                                                                                                   \
    for (; i + 8 <= STOKE_NX; i += 8) {                                                                 \
        const size_t lo = AXIS == 0 ? loRow + i - 1 : loRow + i, hi = AXIS == 0 ? loRow + i : hiRow + i; \
        BLOCK8;                                                                                         \
    }                                                                                                   \
    for (; i < faces; ++i) {                                                                            \
        const size_t lo = AXIS == 0 ? loRow + max(i - 1, 0) : loRow + i;                                \
        const size_t hi = AXIS == 0 ? loRow + min(i, STOKE_NX - 1) : hiRow + i;                         \
        FACE1;                                                                                          \
    }

#define STOKE_SOLID8(lo, hi) \
    ((convert_int8(vload8(0, flag + (lo)) | vload8(0, flag + (hi))) & (int8)STOKE_CELL_SOLID) != (int8)0)

#define STOKE_BUOYANCY_ROWS(name, AXIS)                                                                 \
    __kernel void name(__global float* vel, __global const float* rho, __global const float* temp,      \
                       __global const uchar* flag, float ambientK, float alpha, float beta, float scale)  \
    {                                                                                                   \
        STOKE_FACE_ROW(AXIS,                                                                            \
            vel[fRow + i] += stoke_buoyancy_add(rho, temp, flag, lo, hi, ambientK, alpha, beta, scale), \
            {                                                                                           \
                const float8 aLo = -alpha * vload8(0, rho + lo) + beta * (vload8(0, temp + lo) - ambientK); \
                const float8 aHi = -alpha * vload8(0, rho + hi) + beta * (vload8(0, temp + hi) - ambientK); \
                const float8 add = select(scale * (0.5f * (aLo + aHi)), (float8)0.f, STOKE_SOLID8(lo, hi)); \
                vstore8(vload8(0, vel + fRow + i) + add, 0, vel + fRow + i);                            \
            })                                                                                          \
    }

#define STOKE_FACE_FORCE_ROWS(name, AXIS)                                                               \
    __kernel void name(__global float* vel, __global const float* force, __global const uchar* flag,    \
                       float dt)                                                                        \
    {                                                                                                   \
        STOKE_FACE_ROW(AXIS,                                                                            \
            vel[fRow + i] += stoke_face_force_add(force, flag, lo, hi, dt),                              \
            {                                                                                           \
                const float8 add = select(dt * (0.5f * (vload8(0, force + lo) + vload8(0, force + hi))), \
                                          (float8)0.f, STOKE_SOLID8(lo, hi));                           \
                vstore8(vload8(0, vel + fRow + i) + add, 0, vel + fRow + i);                            \
            })                                                                                          \
    }

STOKE_BUOYANCY_ROWS(buoyancy_u, 0)
STOKE_BUOYANCY_ROWS(buoyancy_v, 1)
STOKE_BUOYANCY_ROWS(buoyancy_w, 2)
STOKE_FACE_FORCE_ROWS(face_force_u, 0)
STOKE_FACE_FORCE_ROWS(face_force_v, 1)
STOKE_FACE_FORCE_ROWS(face_force_w, 2)
#endif
