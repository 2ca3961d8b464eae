/* The liquid's level set and free-surface terms on the device (solver/liquid/liquid_surface.cpp and
 * solver/step/ghost_fluid.h): each cell gathers the particles of the cells within `reach` (sorted
 * by cell, particle_bins.cl) for the Zhu-Bridson distance, deep cells are set inside, a few 7-point
 * smoothing passes; then the volume's Heaviside per cell, the ghost-fluid terms of the pressure
 * solve, and the volume control's prescribed divergence.
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ; flip.cl comes first. */

#ifdef STOKE_HAS_FP64
typedef double stoke_sum_t;
#else
typedef float stoke_sum_t;
#endif

/* A cell that holds particles and whose in-domain 26 neighbours all do is deep in the liquid. */
STOKE_INLINE int stoke_deep_cell(__global const uint* count, int i, int j, int k)
{
    for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                const int a = i + di, b = j + dj, c = k + dk;
                if (a < 0 || b < 0 || c < 0 || a >= STOKE_NX || b >= STOKE_NY || c >= STOKE_NZ) continue;
                if (count[stoke_linear_index(a, b, c, STOKE_NX, STOKE_NY)] == 0) return 0;
            }
    return 1;
}

/* buildLiquidSurface before smoothing, at cell (i, j, k): -band in deep cells (which the CPU sets
 * after the distances; they skip the gather here); elsewhere min(|c - x| - r) over the particles
 * within reach, replaced by |c - xbar| - r (xbar their kernel-weighted mean) where the kernel
 * reaches any; at most `band`. */
__kernel void surface_gather(__global const float* f, uint cap, __global const uint* start, __global const uint* count,
                             StokeLiquidGrid g, float r, float kernelR, float band, int reach, __global float* phi)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t at = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    if (stoke_deep_cell(count, i, j, k)) {
        phi[at] = -band;
        return;
    }
    const float cx = g.ox + ((float)i + 0.5f) * g.h, cy = g.oy + ((float)j + 0.5f) * g.h,
                cz = g.oz + ((float)k + 0.5f) * g.h;
    float v = band;
    stoke_sum_t sw = 0, sx = 0, sy = 0, sz = 0;
    for (int ck = max(0, k - reach); ck <= min(STOKE_NZ - 1, k + reach); ++ck)
        for (int cj = max(0, j - reach); cj <= min(STOKE_NY - 1, j + reach); ++cj) {
            /* A row of cells' particles are contiguous in the sorted arrays. */
            const int i0 = max(0, i - reach), i1 = min(STOKE_NX - 1, i + reach);
            const size_t c0 = stoke_linear_index(i0, cj, ck, STOKE_NX, STOKE_NY);
            const size_t c1 = stoke_linear_index(i1, cj, ck, STOKE_NX, STOKE_NY);
            const uint s = start[c0], e = start[c1] + count[c1];
            for (uint p = s; p < e; ++p) {
                const float px = f[p], py = f[cap + p], pz = f[2 * cap + p];
                const float dx = cx - px, dy = cy - py, dz = cz - pz;
                const float dist = sqrt(dx * dx + dy * dy + dz * dz);
                v = stoke_min(v, dist - r);
                const float s2 = dist * dist / (kernelR * kernelR);
                if (s2 >= 1.f) continue;
                const stoke_sum_t w = (stoke_sum_t)(1.f - s2) * (stoke_sum_t)(1.f - s2) * (stoke_sum_t)(1.f - s2);
                sw += w;
                sx += w * px;
                sy += w * py;
                sz += w * pz;
            }
        }
    if (sw > 0) {
        const float mx = (float)(sx / sw), my = (float)(sy / sw), mz = (float)(sz / sw);
        const float dx = cx - mx, dy = cy - my, dz = cz - mz;
        v = stoke_min(band, sqrt(dx * dx + dy * dy + dz * dz) - r);
    }
    phi[at] = v;
}

/* One smoothing pass: inside the band, half the value and half its in-domain neighbours' mean. */
__kernel void surface_smooth(__global const float* src, float band, __global float* dst)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t at = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    const float c = src[at];
    dst[at] = c;
    if (fabs(c) >= band) return;
    float sum = 0.f;
    int n = 0;
    for (int q = 0; q < 6; ++q) {
        const long m = stoke_neighbour(i, j, k, q, STOKE_NX, STOKE_NY, STOKE_NZ);
        if (m < 0) continue;
        sum += src[m];
        ++n;
    }
    dst[at] = 0.5f * c + 0.5f * sum / (float)n;
}

/* phi clamped to the band, and each cell's share of the liquid's volume: clamp(1/2 - phi / dx, 0, 1). */
__kernel void surface_finish(__global float* phi, float band, float h, __global float* heaviside)
{
    const size_t at = get_global_id(0);
    const float v = stoke_clamp(phi[at], -band, band);
    phi[at] = v;
    const stoke_sum_t s = (stoke_sum_t)0.5 - (stoke_sum_t)v / (stoke_sum_t)h;
    heaviside[at] = (float)(s < 0 ? 0 : (s > 1 ? 1 : s));
}

#define STOKE_MIN_THETA 1e-3 /* solver/step/ghost_fluid.h: kGhostFluidMinTheta */

/* theta, the fraction of the way from a liquid cell's centre to an air neighbour's where phi = 0. */
STOKE_INLINE stoke_sum_t stoke_theta(float a, float b)
{
    if (!(a < 0.f && b >= 0.f)) return 1;
    const stoke_sum_t t = (stoke_sum_t)a / ((stoke_sum_t)a - (stoke_sum_t)b);
    return t < STOKE_MIN_THETA ? (stoke_sum_t)STOKE_MIN_THETA : t;
}

/* Per cell: the ghost-fluid diagonal beyond the stair-step one, sum over air neighbours of
 * 1 / theta - 1, and the volume control's divergence (1/s) in liquid cells. */
__kernel void ghost_cells(__global const uchar* flags, __global const float* phi, float divergence,
                          __global float* extraDiagonal, __global float* target)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t c = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
    const int liquid = stoke_liquid_flag(flags[c]);
    target[c] = liquid ? divergence : 0.f;
    stoke_sum_t extra = 0;
    if (liquid) {
        for (int q = 0; q < 6; ++q) {
            const long m = stoke_neighbour(i, j, k, q, STOKE_NX, STOKE_NY, STOKE_NZ);
            if (m >= 0 && stoke_air_flag(flags[m])) extra += 1 / stoke_theta(phi[c], phi[m]) - 1;
        }
    }
    extraDiagonal[c] = (float)extra;
}

/* Per face of component AXIS: 1 / theta between a liquid and an air cell, else 1; the projection's
 * pressure difference across the face is scaled by it (the air side's ghost pressure). */
#define STOKE_GHOST_FACES(name, AXIS)                                                                 \
    __kernel void name(__global const uchar* flags, __global const float* phi, __global float* scale) \
    {                                                                                                 \
        STOKE_FACE_CELLS(AXIS)                                                                        \
        const int a = AXIS == 0 ? i : (AXIS == 1 ? j : k);                                            \
        const int na = AXIS == 0 ? STOKE_NX : (AXIS == 1 ? STOKE_NY : STOKE_NZ);                      \
        float s = 1.f;                                                                                \
        if (a > 0 && a < na) {                                                                        \
            if (stoke_liquid_flag(flags[lo]) && stoke_air_flag(flags[hi]))                            \
                s = (float)(1 / stoke_theta(phi[lo], phi[hi]));                                       \
            else if (stoke_liquid_flag(flags[hi]) && stoke_air_flag(flags[lo]))                       \
                s = (float)(1 / stoke_theta(phi[hi], phi[lo]));                                       \
        }                                                                                             \
        scale[f] = s;                                                                                 \
    }

STOKE_GHOST_FACES(ghost_faces_u, 0)
STOKE_GHOST_FACES(ghost_faces_v, 1)
STOKE_GHOST_FACES(ghost_faces_w, 2)
