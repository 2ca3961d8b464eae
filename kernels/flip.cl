/* The FLIP liquid's particle stages on the device (solver/liquid/flip_transfer.cpp and
 * solver/liquid/liquid_solver.cpp): particle-to-grid as a gather (each face sums the particles of
 * the cells around it, which the sort of particle_bins.cl keeps contiguous and in id order, so no
 * two work-items write one face), the liquid cells, the velocity extrapolation into the air,
 * grid-to-particle (FLIP or APIC), the RK2 advance with the walls and the static colliders, and
 * the emission and reseeding of particles with the CPU's hashes and ids. Particles are one float
 * buffer of STOKE_PF arrays of `cap` floats: px py pz vx vy vz, then APIC's c[9].
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ, STOKE_PF, STOKE_APIC; params.h (StokeLiquidGrid,
 * StokeShape), random.h and shape_distance.h come first. */

/* The collider poses and the particles' positions in double where the device has it, as the host's
 * KeyframedCollider and RK2 advance compute them. */
#ifdef STOKE_HAS_FP64
typedef double stoke_real;
#else
typedef float stoke_real;
#endif

#define STOKE_GONE 0xFFFFFFFFu
#define STOKE_NCELLS (STOKE_NX * STOKE_NY * STOKE_NZ)

/* The samples along axis a of velocity component `axis` (0, 1, 2), or of a cell-centred field with
 * axis STOKE_CELL_LATTICE, which no axis equals. */
#define STOKE_CELL_LATTICE 3
STOKE_INLINE int stoke_comp_n(int axis, int a)
{
    const int n = a == 0 ? STOKE_NX : (a == 1 ? STOKE_NY : STOKE_NZ);
    return n + (a == axis ? 1 : 0);
}

/* flip_transfer.cpp's stencil: the base sample and fraction along axis a of component `axis`
 * (STOKE_CELL_LATTICE: of a cell-centred field). */
STOKE_INLINE void stoke_stencil_axis(float world, float origin, float h, int a, int axis, int* base, float* frac)
{
    const int n = stoke_comp_n(axis, a);
    float q = (world - origin) / h - (a == axis ? 0.f : 0.5f);
    q = stoke_clamp(q, 0.f, (float)(n - 1));
    int b = min((int)floor(q), n - 2);
    b = max(b, 0);
    *base = b;
    *frac = n > 1 ? q - (float)b : 0.f;
}

/* sampleComponent: the trilinear sample of component `axis` at a world point. */
STOKE_INLINE float stoke_sample_comp(__global const float* c, int axis, StokeLiquidGrid g, float px, float py, float pz)
{
    int b0, b1, b2;
    float f0, f1, f2;
    stoke_stencil_axis(px, g.ox, g.h, 0, axis, &b0, &f0);
    stoke_stencil_axis(py, g.oy, g.h, 1, axis, &b1, &f1);
    stoke_stencil_axis(pz, g.oz, g.h, 2, axis, &b2, &f2);
    const int nx = stoke_comp_n(axis, 0), ny = stoke_comp_n(axis, 1), nz = stoke_comp_n(axis, 2);
    const int i1 = min(b0 + 1, nx - 1), j1 = min(b1 + 1, ny - 1), k1 = min(b2 + 1, nz - 1);
#define STOKE_AT(i, j, k) c[stoke_linear_index(i, j, k, nx, ny)]
    const float c00 = stoke_lerp(STOKE_AT(b0, b1, b2), STOKE_AT(i1, b1, b2), f0);
    const float c10 = stoke_lerp(STOKE_AT(b0, j1, b2), STOKE_AT(i1, j1, b2), f0);
    const float c01 = stoke_lerp(STOKE_AT(b0, b1, k1), STOKE_AT(i1, b1, k1), f0);
    const float c11 = stoke_lerp(STOKE_AT(b0, j1, k1), STOKE_AT(i1, j1, k1), f0);
#undef STOKE_AT
    return stoke_lerp(stoke_lerp(c00, c10, f1), stoke_lerp(c01, c11, f1), f2);
}

STOKE_INLINE float3 stoke_sample_mac(__global const float* u, __global const float* v, __global const float* w,
                                     StokeLiquidGrid g, float3 x)
{
    return (float3)(stoke_sample_comp(u, 0, g, x.x, x.y, x.z), stoke_sample_comp(v, 1, g, x.x, x.y, x.z),
                    stoke_sample_comp(w, 2, g, x.x, x.y, x.z));
}

/* A particle's velocity component `axis` at face (i, j, k): its own, plus with APIC the affine
 * term C_p (x_face - x_p). */
STOKE_INLINE float stoke_face_value(__global const float* f, uint cap, uint p, int axis, StokeLiquidGrid g, int i,
                                    int j, int k, float px, float py, float pz, float own)
{
    if (!STOKE_APIC) return own;
    const float fx = g.ox + ((float)i + (axis == 0 ? 0.f : 0.5f)) * g.h;
    const float fy = g.oy + ((float)j + (axis == 1 ? 0.f : 0.5f)) * g.h;
    const float fz = g.oz + ((float)k + (axis == 2 ? 0.f : 0.5f)) * g.h;
    return own + (f[(6 + 3 * axis) * cap + p] * (fx - px) + f[(7 + 3 * axis) * cap + p] * (fy - py) +
                  f[(8 + 3 * axis) * cap + p] * (fz - pz));
}

/* One particle's share of component AXIS's faces, as particlesToGrid: its stencil and, where face
 * row (j, k) is in it, the weights and values for the faces b0 and b0 + 1 of that row (BODY runs
 * with i, wt and v set). */
#define STOKE_P2G_PARTICLE(AXIS, BODY)                                                                \
    {                                                                                                 \
        const float px = f[p], py = f[cap + p], pz = f[2 * cap + p];                                  \
        int b0, b1, b2;                                                                               \
        float f0, f1, f2;                                                                             \
        stoke_stencil_axis(py, g.oy, g.h, 1, AXIS, &b1, &f1);                                         \
        stoke_stencil_axis(pz, g.oz, g.h, 2, AXIS, &b2, &f2);                                         \
        const int dj = j - b1, dk = k - b2;                                                           \
        if (dj >= 0 && dj <= 1 && dk >= 0 && dk <= 1) {                                              \
            stoke_stencil_axis(px, g.ox, g.h, 0, AXIS, &b0, &f0);                                     \
            const float own = f[(3 + AXIS) * cap + p];                                                \
            for (int di = 0; di < 2; ++di) {                                                          \
                const int i = b0 + di;                                                                \
                const float wt = (di ? f0 : 1.f - f0) * (dj ? f1 : 1.f - f1) * (dk ? f2 : 1.f - f2);  \
                const float v = stoke_face_value(f, cap, p, AXIS, g, i, j, k, px, py, pz, own);       \
                BODY;                                                                                 \
            }                                                                                         \
        }                                                                                             \
    }

/* The cells whose particles can reach face row (j, k) of component AXIS: y and z ranges; a row of
 * cells' particles is one contiguous range of the sorted arrays. */
#define STOKE_P2G_CELL_ROWS(AXIS, LOOP_BODY)                                                          \
    const int jlo = max(j - 1, 0), jhi = min(j + (AXIS == 1 ? 0 : 1), STOKE_NY - 1);                  \
    const int klo = max(k - 1, 0), khi = min(k + (AXIS == 2 ? 0 : 1), STOKE_NZ - 1);                  \
    for (int ck = klo; ck <= khi; ++ck)                                                               \
        for (int cj = jlo; cj <= jhi; ++cj) {                                                         \
            const size_t c0 = stoke_linear_index(0, cj, ck, STOKE_NX, STOKE_NY);                      \
            const size_t c1 = c0 + STOKE_NX - 1;                                                      \
            LOOP_BODY                                                                                 \
        }

#if STOKE_ROWS
/* particlesToGrid on CPU devices, as a scatter without races: a work-item takes one row of cells
 * (cj, ck) and adds its particles to the faces they reach, which lie in face rows cj - 1 to cj + 1
 * and ck - 1 to ck + 1; a launch takes the cell rows with cj % 3 == py and ck % 3 == pz, so no two
 * work-items of a launch share a face row, and the nine launches go in a fixed order. Each face's
 * sum is then in a fixed order (launch, then particle): the same bytes on every run, with each
 * particle read once per component where a gather reads it nine times. */
#define STOKE_P2G_PHASE(name, AXIS)                                                                   \
    __kernel void name(__global const float* f, uint cap, __global const uint* start,                 \
                       __global const uint* count, StokeLiquidGrid g, __global float* sum,            \
                       __global float* wsum, int py, int pz)                                          \
    {                                                                                                 \
        const int cj = py + 3 * (int)get_global_id(0), ck = pz + 3 * (int)get_global_id(1);           \
        if (cj >= STOKE_NY || ck >= STOKE_NZ) return;                                                 \
        const int cnx = stoke_comp_n(AXIS, 0), cny = stoke_comp_n(AXIS, 1), cnz = stoke_comp_n(AXIS, 2); \
        const size_t c0 = stoke_linear_index(0, cj, ck, STOKE_NX, STOKE_NY);                          \
        const uint e = start[c0 + STOKE_NX - 1] + count[c0 + STOKE_NX - 1];                           \
        for (uint p = start[c0]; p < e; ++p) {                                                        \
            const float px = f[p], py_ = f[cap + p], pz_ = f[2 * cap + p];                            \
            int b0, b1, b2;                                                                           \
            float f0, f1, f2;                                                                         \
            stoke_stencil_axis(px, g.ox, g.h, 0, AXIS, &b0, &f0);                                     \
            stoke_stencil_axis(py_, g.oy, g.h, 1, AXIS, &b1, &f1);                                    \
            stoke_stencil_axis(pz_, g.oz, g.h, 2, AXIS, &b2, &f2);                                    \
            const float own = f[(3 + AXIS) * cap + p];                                                \
            for (int c = 0; c < 8; ++c) {                                                             \
                const int i = b0 + (c & 1), j = b1 + ((c >> 1) & 1), k = b2 + ((c >> 2) & 1);        \
                if (i >= cnx || j >= cny || k >= cnz) continue; /* a one-cell axis, as the CPU */      \
                const float wt = (c & 1 ? f0 : 1.f - f0) * (c & 2 ? f1 : 1.f - f1) * (c & 4 ? f2 : 1.f - f2); \
                const float v = stoke_face_value(f, cap, p, AXIS, g, i, j, k, px, py_, pz_, own);     \
                const size_t at = stoke_linear_index(i, j, k, cnx, cny);                              \
                sum[at] += wt * v;                                                                    \
                wsum[at] += wt;                                                                       \
            }                                                                                         \
        }                                                                                             \
    }
STOKE_P2G_PHASE(p2g_phase_u, 0)
STOKE_P2G_PHASE(p2g_phase_v, 1)
STOKE_P2G_PHASE(p2g_phase_w, 2)

/* The weighted sums normalised; faces no particle reached get 0. */
__kernel void p2g_normalise(__global float* sum, __global const float* wsum)
{
    const size_t n = get_global_id(0);
    sum[n] = wsum[n] > 0.f ? sum[n] / wsum[n] : 0.f;
}
#else
/* particlesToGrid for one face (i, j, k) of component AXIS (GPUs): the particles of the cells
 * whose stencils can reach it, normalised by the weights. */
#define STOKE_P2G(name, AXIS)                                                                         \
    __kernel void name(__global const float* f, uint cap, __global const uint* start,                 \
                       __global const uint* count, StokeLiquidGrid g, __global float* out,            \
                       __global float* weight)                                                        \
    {                                                                                                 \
        const int fi = get_global_id(0), j = get_global_id(1), k = get_global_id(2);                  \
        const int ilo = max(fi - 1, 0), ihi = min(fi + (AXIS == 0 ? 0 : 1), STOKE_NX - 1);            \
        float sum = 0.f, wsum = 0.f;                                                                  \
        STOKE_P2G_CELL_ROWS(AXIS, {                                                                   \
            const uint e = start[c0 + ihi] + count[c0 + ihi];                                         \
            for (uint p = start[c0 + ilo]; p < e; ++p)                                                \
                STOKE_P2G_PARTICLE(AXIS, {                                                            \
                    if (i == fi) {                                                                    \
                        sum += wt * v;                                                                \
                        wsum += wt;                                                                   \
                    }                                                                                 \
                })                                                                                    \
        })                                                                                            \
        out[stoke_face_index(AXIS, fi, j, k, STOKE_NX, STOKE_NY)] = wsum > 0.f ? sum / wsum : 0.f;    \
    }

STOKE_P2G(p2g_u, 0)
STOKE_P2G(p2g_v, 1)
STOKE_P2G(p2g_w, 2)
#endif

/* The liquid cells: those holding a particle, unless solid; the rest air (flags 0). */
__kernel void mark_liquid(__global const uint* count, __global uchar* flags)
{
    const size_t c = get_global_id(0);
    if (flags[c] & STOKE_CELL_SOLID) return;
    flags[c] = count[c] > 0 ? (uchar)STOKE_CELL_FLUID : (uchar)0;
}

/* Neighbour q (x-, x+, y-, y+, z-, z+) of sample (i, j, k) of an nx by ny by nz array: its index,
 * or -1 beyond the array. */
STOKE_INLINE long stoke_neighbour(int i, int j, int k, int q, int nx, int ny, int nz)
{
    const int a = q >> 1, d = (q & 1) ? 1 : -1;
    const int x = i + (a == 0 ? d : 0), y = j + (a == 1 ? d : 0), z = k + (a == 2 ? d : 0);
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return -1;
    return (long)stoke_linear_index(x, y, z, nx, ny);
}

/* A cell's kind in the liquid: liquid (fluid, not solid), air (neither) or solid. */
STOKE_INLINE int stoke_liquid_flag(uchar t) { return (t & STOKE_CELL_FLUID) && !(t & STOKE_CELL_SOLID); }
STOKE_INLINE int stoke_air_flag(uchar t) { return !(t & (STOKE_CELL_FLUID | STOKE_CELL_SOLID)); }

STOKE_INLINE int stoke_is_liquid_cell(__global const uchar* flags, int i, int j, int k)
{
    if (i < 0 || j < 0 || k < 0 || i >= STOKE_NX || j >= STOKE_NY || k >= STOKE_NZ) return 0;
    return stoke_liquid_flag(flags[stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY)]);
}

/* extrapolateVelocity in place: mark holds the layer a face became known at (0: beside a liquid
 * cell) or 255. Layer L gives each unknown face the mean of its neighbours (within the component)
 * known before L, and marks it L. A layer writes only unknown faces and reads only faces known
 * before it, so in place it is the CPU's layer-by-layer (Jacobi) update, bit for bit. */
STOKE_INLINE void stoke_extrapolate_face(__global float* vel, __global uchar* mark, int layer, int i, int j, int k,
                                         int cx, int cy, int cz)
{
    const size_t at = stoke_linear_index(i, j, k, cx, cy);
    if (mark[at] != 255) return;
    float sum = 0.f;
    int n = 0;
    for (int q = 0; q < 6; ++q) {
        const long m = stoke_neighbour(i, j, k, q, cx, cy, cz);
        if (m < 0 || mark[m] >= layer) continue;
        sum += vel[m];
        ++n;
    }
    if (n == 0) return;
    vel[at] = sum / (float)n;
    mark[at] = (uchar)layer;
}

/* Over the component's samples in the STOKE_EACH form (rows on CPU devices). */
#define STOKE_EXTRAPOLATE(initName, layerName, AXIS)                                                  \
    __kernel void initName(__global const uchar* flags, __global uchar* mark)                         \
    {                                                                                                 \
        STOKE_EACH(stoke_comp_n(AXIS, 0))                                                             \
        mark[stoke_face_index(AXIS, i, j, k, STOKE_NX, STOKE_NY)] =                                   \
            stoke_is_liquid_cell(flags, i, j, k) ||                                                   \
                    stoke_is_liquid_cell(flags, i - (AXIS == 0), j - (AXIS == 1), k - (AXIS == 2))    \
                ? 0                                                                                   \
                : 255;                                                                                \
    }                                                                                                 \
    __kernel void layerName(__global float* vel, __global uchar* mark, int layer)                     \
    {                                                                                                 \
        const int cx = stoke_comp_n(AXIS, 0), cy = stoke_comp_n(AXIS, 1), cz = stoke_comp_n(AXIS, 2); \
        STOKE_EACH(cx) stoke_extrapolate_face(vel, mark, layer, i, j, k, cx, cy, cz);                 \
    }

STOKE_EXTRAPOLATE(extrapolate_init_u, extrapolate_layer_u, 0)
STOKE_EXTRAPOLATE(extrapolate_init_v, extrapolate_layer_v, 1)
STOKE_EXTRAPOLATE(extrapolate_init_w, extrapolate_layer_w, 2)

/* Gravity on every face of a component. */
__kernel void add_constant(__global float* a, float dv) { a[get_global_id(0)] += dv; }

/* gridToParticles (FLIP blended with PIC) or gridToParticlesApic. */
__kernel void grid_to_particles(__global float* f, uint cap, uint n, __global const float* u, __global const float* v,
                                __global const float* w, __global const float* u0, __global const float* v0,
                                __global const float* w0, StokeLiquidGrid g, float flipRatio)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    const float3 x = (float3)(f[p], f[cap + p], f[2 * cap + p]);
#if STOKE_APIC
    const float invH = 1.f / g.h;
    for (int axis = 0; axis < 3; ++axis) {
        __global const float* comp = axis == 0 ? u : (axis == 1 ? v : w);
        const int nx = stoke_comp_n(axis, 0), ny = stoke_comp_n(axis, 1), nz = stoke_comp_n(axis, 2);
        int b[3];
        float fr[3];
        stoke_stencil_axis(x.x, g.ox, g.h, 0, axis, &b[0], &fr[0]);
        stoke_stencil_axis(x.y, g.oy, g.h, 1, axis, &b[1], &fr[1]);
        stoke_stencil_axis(x.z, g.oz, g.h, 2, axis, &b[2], &fr[2]);
        float value = 0.f, g0 = 0.f, g1 = 0.f, g2 = 0.f;
        for (int c = 0; c < 8; ++c) {
            const int i = min(b[0] + (c & 1), nx - 1), j = min(b[1] + ((c >> 1) & 1), ny - 1),
                      k = min(b[2] + ((c >> 2) & 1), nz - 1);
            const float wx = c & 1 ? fr[0] : 1.f - fr[0], wy = c & 2 ? fr[1] : 1.f - fr[1],
                        wz = c & 4 ? fr[2] : 1.f - fr[2];
            const float s = comp[stoke_linear_index(i, j, k, nx, ny)];
            value += wx * wy * wz * s;
            g0 += (c & 1 ? 1.f : -1.f) * invH * wy * wz * s;
            g1 += (c & 2 ? 1.f : -1.f) * invH * wx * wz * s;
            g2 += (c & 4 ? 1.f : -1.f) * invH * wx * wy * s;
        }
        f[(3 + axis) * cap + p] = value;
        f[(6 + 3 * axis) * cap + p] = g0;
        f[(7 + 3 * axis) * cap + p] = g1;
        f[(8 + 3 * axis) * cap + p] = g2;
    }
#else
    const float3 pic = stoke_sample_mac(u, v, w, g, x);
    const float3 change = pic - stoke_sample_mac(u0, v0, w0, g, x);
    const float3 own = (float3)(f[3 * cap + p], f[4 * cap + p], f[5 * cap + p]);
    const float3 vel = (own + change) * flipRatio + pic * (1.f - flipRatio);
    f[3 * cap + p] = vel.x;
    f[4 * cap + p] = vel.y;
    f[5 * cap + p] = vel.z;
#endif
}

STOKE_INLINE float stoke_length3(float3 a) { return sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

/* The Hamilton product r = a b of quaternions (w, x, y, z), as solver/anim/keyframes.cpp. */
STOKE_INLINE void stoke_qmul(const stoke_real* a, const stoke_real* b, stoke_real* r)
{
    r[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    r[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    r[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    r[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}

/* KeyframedCollider::signedDistance (a static shape has the identity pose, which changes no bit):
 * the point taken into the shape's frame by the inverse pose (translate t, rotation q, scale s),
 * the shape's distance there times the smallest scale factor (the pose's layout: kernels/params.h). */
STOKE_INLINE float stoke_posed_distance(__constant const StokeShape* shapes, __global const stoke_real* poses, int c,
                                        float3 x)
{
    __global const stoke_real* ps = poses + STOKE_POSE_REALS * c;
    __global const stoke_real* pt = ps + STOKE_POSE_T;
    __global const stoke_real* pq = ps + STOKE_POSE_Q;
    __global const stoke_real* pscale = ps + STOKE_POSE_S;
    const stoke_real v[4] = {0, (stoke_real)x.x - pt[0], (stoke_real)x.y - pt[1], (stoke_real)x.z - pt[2]};
    const stoke_real qc[4] = {pq[0], -pq[1], -pq[2], -pq[3]}, q[4] = {pq[0], pq[1], pq[2], pq[3]};
    stoke_real t[4], r[4];
    stoke_qmul(qc, v, t);
    stoke_qmul(t, q, r);
    const StokeShape sh = shapes[c];
    const float d =
        stoke_shape_distance(&sh, (float)(r[1] / pscale[0]), (float)(r[2] / pscale[1]), (float)(r[3] / pscale[2]));
    return (float)((stoke_real)d * ps[STOKE_POSE_MIN_SCALE]);
}

/* Collider c's distance at x: a posed shape, or with c < 0 the sampled field of the mesh colliders. */
STOKE_INLINE float stoke_collider_distance(__constant const StokeShape* shapes, __global const stoke_real* poses,
                                           int c, __global const float* phi, StokeLiquidGrid g, float3 x)
{
    if (c < 0) return stoke_sample_comp(phi, STOKE_CELL_LATTICE, g, x.x, x.y, x.z);
    return stoke_posed_distance(shapes, poses, c, x);
}

/* LiquidSolver::advectParticles: RK2 through the grid velocity, out of the colliders along their
 * distance gradient, held by walls; a particle past an open face is marked gone. The colliders are
 * the shapeCount posed shapes, then with sampled set the mesh colliders' field colliderPhi. `open`:
 * bit f for domain face f (x-, x+, y-, y+, z-, z+). */
__kernel void advect_particles(__global float* f, uint cap, uint n, __global const float* u, __global const float* v,
                               __global const float* w, StokeLiquidGrid g, float dt,
                               __constant const StokeShape* shapes, __global const stoke_real* poses, int shapeCount,
                               __global const float* colliderPhi, int sampled, int open, __global uint* key)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    const float eps = 1e-3f * g.h;
    float3 x = (float3)(f[p], f[cap + p], f[2 * cap + p]);
    const float3 mid = x + stoke_sample_mac(u, v, w, g, x) * (0.5f * dt);
    x = x + stoke_sample_mac(u, v, w, g, mid) * dt;
    for (int c = 0; c < shapeCount + (sampled ? 1 : 0); ++c) {
        const int s = c < shapeCount ? c : -1;
#define STOKE_D(p) stoke_collider_distance(shapes, poses, s, colliderPhi, g, (p))
        const float d = STOKE_D(x);
        if (d >= 0.f) continue;
        const float hh = 0.5f * g.h;
        const float3 grad = (float3)(STOKE_D(x + (float3)(hh, 0.f, 0.f)) - STOKE_D(x - (float3)(hh, 0.f, 0.f)),
                                     STOKE_D(x + (float3)(0.f, hh, 0.f)) - STOKE_D(x - (float3)(0.f, hh, 0.f)),
                                     STOKE_D(x + (float3)(0.f, 0.f, hh)) - STOKE_D(x - (float3)(0.f, 0.f, hh)));
#undef STOKE_D
        const float len = stoke_length3(grad);
        if (len > 0.f) x = x + grad * ((-d + eps) / len);
    }
    const float lo[3] = {g.ox, g.oy, g.oz};
    const float hi[3] = {g.ox + (float)STOKE_NX * g.h, g.oy + (float)STOKE_NY * g.h, g.oz + (float)STOKE_NZ * g.h};
    float q[3] = {x.x, x.y, x.z};
    for (int a = 0; a < 3; ++a) {
        if (q[a] < lo[a] + eps) {
            if (open & (1 << (2 * a))) key[p] = STOKE_GONE;
            q[a] = lo[a] + eps;
        }
        if (q[a] > hi[a] - eps) {
            if (open & (1 << (2 * a + 1))) key[p] = STOKE_GONE;
            q[a] = hi[a] - eps;
        }
    }
    f[p] = q[0];
    f[cap + p] = q[1];
    f[2 * cap + p] = q[2];
}

/* A new particle at index q: position, velocity, zero affine terms, id. */
STOKE_INLINE void stoke_put_particle(__global float* f, uint cap, uint q, float3 x, float3 vel, __global uint* id,
                                     uint ident)
{
    f[q] = x.x;
    f[cap + q] = x.y;
    f[2 * cap + q] = x.z;
    f[3 * cap + q] = vel.x;
    f[4 * cap + q] = vel.y;
    f[5 * cap + q] = vel.z;
    for (int a = 6; a < STOKE_PF; ++a) f[a * cap + q] = 0.f;
    id[q] = ident;
}

/* LiquidSolver::emitSources, first part: particles inside the source take its velocity. */
__kernel void emit_velocity(__global float* f, uint cap, uint n, __constant const StokeShape* shape, float vx,
                            float vy, float vz)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    const StokeShape sh = shape[0];
    if (stoke_shape_distance(&sh, f[p], f[cap + p], f[2 * cap + p]) < 0.f) {
        f[3 * cap + p] = vx;
        f[4 * cap + p] = vy;
        f[5 * cap + p] = vz;
    }
}

/* The cells of the source's index box (lo, size bx by by by bz, in k, j, i order as the CPU loops)
 * that get new particles: not solid, under ppc / 2 particles, centre inside the shape. */
__kernel void emit_cells(__constant const StokeShape* shape, int i0, int j0, int k0, int bx, int by, uint boxCells,
                         __global const uint* count, __global const uchar* flags, uint halfPpc, StokeLiquidGrid g,
                         __global uint* want)
{
    const uint b = get_global_id(0);
    if (b >= boxCells) return;
    const int i = i0 + (int)(b % (uint)bx), j = j0 + (int)((b / (uint)bx) % (uint)by),
              k = k0 + (int)(b / (uint)(bx * by));
    const size_t c = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    const StokeShape sh = shape[0];
    const float px = g.ox + ((float)i + 0.5f) * g.h, py = g.oy + ((float)j + 0.5f) * g.h,
                pz = g.oz + ((float)k + 0.5f) * g.h;
    want[b] = !(flags[c] & STOKE_CELL_SOLID) && count[c] < halfPpc && stoke_shape_distance(&sh, px, py, pz) < 0.f;
}

/* ppc new particles in each wanted cell: index n0 + (rank) ppc + m, id id0 + the same. */
__kernel void emit_particles(__global float* f, __global uint* id, uint cap, uint n0, uint id0, int i0, int j0, int k0,
                             int bx, int by, uint boxCells, __global const uint* want, __global const uint* rank,
                             uint ppc, uint saltBase, uint seed, StokeLiquidGrid g, float vx, float vy, float vz)
{
    const uint b = get_global_id(0);
    if (b >= boxCells || !want[b]) return;
    const int i = i0 + (int)(b % (uint)bx), j = j0 + (int)((b / (uint)bx) % (uint)by),
              k = k0 + (int)(b / (uint)(bx * by));
    const uint cell = (uint)stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    for (uint m = 0; m < ppc; ++m) {
        const uint salt = saltBase + m;
        const float3 x = (float3)(g.ox, g.oy, g.oz) +
                         (float3)((float)i + stoke_uniform(cell, salt * 3u, seed),
                                  (float)j + stoke_uniform(cell, salt * 3u + 1u, seed),
                                  (float)k + stoke_uniform(cell, salt * 3u + 2u, seed)) * g.h;
        const uint q = rank[b] * ppc + m;
        stoke_put_particle(f, cap, n0 + q, x, (float3)(vx, vy, vz), id, id0 + q);
    }
}

/* LiquidSolver::reseed's top-up: an interior liquid cell under ppc / 2 particles whose six
 * neighbours are liquid and hold particles needs ppc - count more. */
__kernel void reseed_cells(__global const uint* count, __global const uchar* flags, uint ppc, __global uint* need)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t c = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    need[c] = 0;
    if (i < 1 || j < 1 || k < 1 || i + 1 >= STOKE_NX || j + 1 >= STOKE_NY || k + 1 >= STOKE_NZ) return;
    if (count[c] * 2u >= ppc || !stoke_is_liquid_cell(flags, i, j, k)) return;
    const size_t sx = 1, sy = STOKE_NX, sz = (size_t)STOKE_NX * STOKE_NY;
    const size_t nb[6] = {c - sx, c + sx, c - sy, c + sy, c - sz, c + sz};
    for (int q = 0; q < 6; ++q)
        if (!stoke_liquid_flag(flags[nb[q]]) || count[nb[q]] == 0) return;
    need[c] = ppc - count[c];
}

/* The top-up particles, at the grid's velocity: cell c's go to n0 + rank[c] on, with ids id0 + the same. */
__kernel void reseed_particles(__global float* f, __global uint* id, uint cap, uint n0, uint id0,
                               __global const uint* count, __global const uint* need, __global const uint* rank,
                               uint saltBase, uint seed, __global const float* u, __global const float* v,
                               __global const float* w, StokeLiquidGrid g)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const uint c = (uint)stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    const uint m0 = count[c], e = m0 + need[c];
    for (uint m = m0; m < e; ++m) {
        const uint salt = saltBase + m * 3u;
        const float3 x = (float3)(g.ox, g.oy, g.oz) + (float3)((float)i + stoke_uniform(c, salt, seed),
                                                              (float)j + stoke_uniform(c, salt + 1u, seed),
                                                              (float)k + stoke_uniform(c, salt + 2u, seed)) * g.h;
        const uint q = rank[c] + (m - m0);
        stoke_put_particle(f, cap, n0 + q, x, stoke_sample_mac(u, v, w, g, x), id, id0 + q);
    }
}

/* The first particle (lowest index) whose position or velocity is not finite, via atomic_min. */
__kernel void particles_invalid(__global const float* f, uint cap, uint n, __global uint* first)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    int bad = 0;
    for (int a = 0; a < 6; ++a) bad |= !isfinite(f[a * cap + p]);
    if (bad) atomic_min(first, p);
}

/* |v| per particle (double where the device has it, as the CPU's speed bound). */
__kernel void particle_speed(__global const float* f, uint cap, uint n, __global float* speed)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    const stoke_real x = f[3 * cap + p], y = f[4 * cap + p], z = f[5 * cap + p];
    speed[p] = (float)sqrt(x * x + y * y + z * z);
}
