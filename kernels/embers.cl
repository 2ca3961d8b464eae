/* Ember particles on the device: the emission, RK2/RK3 advance, cooling, death and stable
 * compaction of solver/sim/embers.cpp with the same counter-based random numbers and the same
 * IEEE operations in the same order (cbrt, sin and cos are the device's, a few ulp from the
 * host's libm: a velocity jitter, not a count or an id, depends on them). Structure of arrays:
 * px py pz vx vy vz temperatureK age lifetime id. The random numbers are random.h's, the
 * substep's constants StokeEmberSubstep (params.h); both come first. */

/* A cell's count (kernels/random.h), expected = rate dx^3 burned. */
inline ulong ember_cell_count(uint seed, ulong step, ulong cell, float b, float rate, float dx, ulong cap)
{
    const stoke_xreal perUnit = (stoke_xreal)rate * (stoke_xreal)dx * (stoke_xreal)dx * (stoke_xreal)dx;
    return stoke_ember_cell_count(seed, step, cell, b, perUnit, cap);
}

/* ---- the velocity sampler of embers.cpp: trilinear on MAC faces, coordinates clamped ---- */
typedef struct {
    int i;
    float t;
} ember_bracket;

inline ember_bracket ember_bracket_of(int n, float g)
{
    const float last = (float)(n - 1), lastLower = (float)(n > 1 ? n - 2 : 0);
    g = g > 0.f ? g : 0.f;
    g = stoke_min(g, last);
    ember_bracket r;
    r.i = (int)stoke_min(g, lastLower);
    r.t = g - (float)r.i;
    return r;
}

inline float ember_trilinear(__global const float* f, int sx, int sy, int sz, ember_bracket x, ember_bracket y,
                             ember_bracket z)
{
    const ulong strideY = (ulong)sx, strideZ = (ulong)sx * (ulong)sy;
    const ulong xs = sx > 1 ? 1 : 0, ys = sy > 1 ? strideY : 0, zs = sz > 1 ? strideZ : 0;
    __global const float* p00 = f + stoke_linear_index(x.i, y.i, z.i, sx, sy);
    __global const float* p10 = p00 + ys;
    __global const float* p01 = p00 + zs;
    __global const float* p11 = p01 + ys;
    const float c00 = stoke_lerp(p00[0], p00[xs], x.t);
    const float c10 = stoke_lerp(p10[0], p10[xs], x.t);
    const float c01 = stoke_lerp(p01[0], p01[xs], x.t);
    const float c11 = stoke_lerp(p11[0], p11[xs], x.t);
    return stoke_lerp(stoke_lerp(c00, c10, y.t), stoke_lerp(c01, c11, y.t), z.t);
}

#define EMBER_VEL_ARGS __global const float *velU, __global const float *velV, __global const float *velW
#define EMBER_VEL velU, velV, velW

inline float3 ember_sample(EMBER_VEL_ARGS, float x, float y, float z)
{
    const float qx = (x - STOKE_OX) / STOKE_DX - 0.5f, qy = (y - STOKE_OY) / STOKE_DX - 0.5f,
                qz = (z - STOKE_OZ) / STOKE_DX - 0.5f;
    const ember_bracket cx = ember_bracket_of(STOKE_NX, qx), fx = ember_bracket_of(STOKE_NX + 1, qx + 0.5f);
    const ember_bracket cy = ember_bracket_of(STOKE_NY, qy), fy = ember_bracket_of(STOKE_NY + 1, qy + 0.5f);
    const ember_bracket cz = ember_bracket_of(STOKE_NZ, qz), fz = ember_bracket_of(STOKE_NZ + 1, qz + 0.5f);
    return (float3)(ember_trilinear(velU, STOKE_NX + 1, STOKE_NY, STOKE_NZ, fx, cy, cz),
                    ember_trilinear(velV, STOKE_NX, STOKE_NY + 1, STOKE_NZ, cx, fy, cz),
                    ember_trilinear(velW, STOKE_NX, STOKE_NY, STOKE_NZ + 1, cx, cy, fz));
}

#define EMBER_SOA(q)                                                                                  \
    __global float *q##px, __global float *q##py, __global float *q##pz, __global float *q##vx,         \
        __global float *q##vy, __global float *q##vz, __global float *q##tk, __global float *q##age,    \
        __global float *q##life, __global uint *q##id

/* ---- emission ---- */

/* count[k] = the particles slice k would emit (one work-item a z-slice, cells in index order). */
__kernel void ember_count(__global const float* burned, __global ulong* count, uint seed, ulong step, float rate,
                          ulong cap)
{
    const int k = get_global_id(0);
    const ulong slab = (ulong)STOKE_NX * (ulong)STOKE_NY, slice = slab * (ulong)k;
    ulong c = 0;
    for (ulong n = 0; n < slab; ++n)
        c += ember_cell_count(seed, step, slice + n, burned[slice + n], rate, STOKE_DX, cap);
    count[k] = c;
}

/* offset[m] = the exclusive prefix of count[0 .. m), total[0] = the sum: one work-item, in order. */
__kernel void ember_prefix(__global const ulong* count, __global ulong* offset, ulong m, __global ulong* total)
{
    ulong s = 0;
    for (ulong c = 0; c < m; ++c) {
        const ulong here = count[c];
        offset[c] = s;
        s += here;
    }
    total[0] = s;
}

/* Writes slice k's new particles from base + offset[k] while fewer than `kept` are written. */
__kernel void ember_emit(__global const float* burned, __global const float* temperature, EMBER_VEL_ARGS,
                         __global const ulong* offset, ulong base, ulong kept, uint firstId, uint seed, ulong step,
                         float rate, ulong cap, float jitter, float meanLife, EMBER_SOA(p))
{
    const int k = get_global_id(0);
    ulong out = offset[k];
    if (out >= kept) return;
    for (int j = 0; j < STOKE_NY; ++j)
        for (int i = 0; i < STOKE_NX; ++i) {
            const ulong cell = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
            const ulong count = ember_cell_count(seed, step, cell, burned[cell], rate, STOKE_DX, cap);
            if (count == 0) continue;
            const ulong key = stoke_ember_cell_key(seed, step, cell);
            for (ulong m = 0; m < count && out < kept; ++m, ++out) {
                const ulong d0 = 1 + STOKE_EMBER_DRAWS_PER_PARTICLE * m;
                const float x = STOKE_OX + ((float)i + stoke_ember_uniform(key, d0)) * STOKE_DX;
                const float y = STOKE_OY + ((float)j + stoke_ember_uniform(key, d0 + 1)) * STOKE_DX;
                const float z = STOKE_OZ + ((float)k + stoke_ember_uniform(key, d0 + 2)) * STOKE_DX;
                const float cz = 2.f * stoke_ember_uniform(key, d0 + 3) - 1.f;
                const float phi = 6.2831853f * stoke_ember_uniform(key, d0 + 4);
                const float sz = sqrt(stoke_max(0.f, 1.f - cz * cz));
                const float r = jitter * cbrt(stoke_ember_uniform(key, d0 + 5));
                const float3 u = ember_sample(EMBER_VEL, x, y, z);
                const ulong n = base + out;
                ppx[n] = x;
                ppy[n] = y;
                ppz[n] = z;
                pvx[n] = u.x + r * sz * cos(phi);
                pvy[n] = u.y + r * sz * sin(phi);
                pvz[n] = u.z + r * cz;
                ptk[n] = temperature[cell];
                page[n] = 0.f;
                plife[n] = meanLife * (0.5f + stoke_ember_uniform(key, d0 + 6));
                pid[n] = firstId + (uint)out;
            }
            if (out >= kept) return;
        }
}

/* ---- advance ---- */

typedef struct {
    float x, y, z, sx, sy, sz;
} ember_state;

inline ember_state ember_rate(__constant const StokeEmberSubstep* c, ember_state s, float3 u, float dT)
{
    ember_state r;
    r.x = u.x + s.sx;
    r.y = u.y + s.sy;
    r.z = u.z + s.sz;
    r.sx = c->bx * dT - c->drag * s.sx;
    r.sy = c->by * dT - c->drag * s.sy;
    r.sz = c->bz * dT - c->drag * s.sz;
    return r;
}

inline ember_state ember_stage(ember_state a, float h, ember_state k)
{
    ember_state r;
    r.x = a.x + h * k.x;
    r.y = a.y + h * k.y;
    r.z = a.z + h * k.z;
    r.sx = a.sx + h * k.sx;
    r.sy = a.sy + h * k.sy;
    r.sz = a.sz + h * k.sz;
    return r;
}

/* One substep of the chunk [c STOKE_EMBER_CHUNK, ..) of n particles; alive[m] marks the survivors,
 * count[c] is their number. STOKE_EMBER_RK3 picks Ralston's RK3, else the midpoint rule. */
__kernel void ember_advance(EMBER_SOA(p), ulong n, EMBER_VEL_ARGS, __constant const StokeEmberSubstep* c,
                            __global uchar* alive, __global ulong* count)
{
    const ulong chunk = get_global_id(0);
    const ulong begin = chunk * STOKE_EMBER_CHUNK;
    if (begin >= n) return; /* the range is rounded up to the fixed work-group size */
    const ulong end = begin + STOKE_EMBER_CHUNK < n ? begin + STOKE_EMBER_CHUNK : n;
    ulong survivors = 0;
    for (ulong m = begin; m < end; ++m) {
        ember_state s0;
        s0.x = ppx[m];
        s0.y = ppy[m];
        s0.z = ppz[m];
        const float dT0 = ptk[m] - c->ambientK;
        float3 u = ember_sample(EMBER_VEL, s0.x, s0.y, s0.z);
        s0.sx = pvx[m] - u.x;
        s0.sy = pvy[m] - u.y;
        s0.sz = pvz[m] - u.z;
        const ember_state k1 = ember_rate(c, s0, u, dT0);
        ember_state s1;
#if STOKE_EMBER_RK3
        ember_state a = ember_stage(s0, c->h2, k1);
        u = ember_sample(EMBER_VEL, a.x, a.y, a.z);
        const ember_state k2 = ember_rate(c, a, u, dT0 * c->decayHalf);
        a = ember_stage(s0, c->h3, k2);
        u = ember_sample(EMBER_VEL, a.x, a.y, a.z);
        const ember_state k3 = ember_rate(c, a, u, dT0 * c->decay34);
        const float w1 = c->w1, w2 = c->w2, w3 = c->w3;
        s1.x = s0.x + (w1 * k1.x + w2 * k2.x + w3 * k3.x);
        s1.y = s0.y + (w1 * k1.y + w2 * k2.y + w3 * k3.y);
        s1.z = s0.z + (w1 * k1.z + w2 * k2.z + w3 * k3.z);
        s1.sx = s0.sx + (w1 * k1.sx + w2 * k2.sx + w3 * k3.sx);
        s1.sy = s0.sy + (w1 * k1.sy + w2 * k2.sy + w3 * k3.sy);
        s1.sz = s0.sz + (w1 * k1.sz + w2 * k2.sz + w3 * k3.sz);
#else
        const ember_state mid = ember_stage(s0, c->h2, k1);
        u = ember_sample(EMBER_VEL, mid.x, mid.y, mid.z);
        s1 = ember_stage(s0, c->h, ember_rate(c, mid, u, dT0 * c->decayHalf));
#endif
        u = ember_sample(EMBER_VEL, s1.x, s1.y, s1.z);
        const float tk = c->ambientK + dT0 * c->decayFull;
        const float age = page[m] + c->h;
        ppx[m] = s1.x;
        ppy[m] = s1.y;
        ppz[m] = s1.z;
        pvx[m] = u.x + s1.sx;
        pvy[m] = u.y + s1.sy;
        pvz[m] = u.z + s1.sz;
        ptk[m] = tk;
        page[m] = age;
        /* Conjunctions of ordered comparisons: a NaN anywhere kills the particle. */
        const bool keep = s1.x >= c->minX && s1.x <= c->maxX && s1.y >= c->minY && s1.y <= c->maxY &&
                          s1.z >= c->minZ && s1.z <= c->maxZ && tk >= c->deathK && age <= plife[m];
        alive[m] = keep ? 1 : 0;
        survivors += keep ? 1 : 0;
    }
    count[chunk] = survivors;
}

/* Stable compaction: chunk c's survivors, in order, to q from offset[c]. */
__kernel void ember_compact(EMBER_SOA(p), EMBER_SOA(q), __global const uchar* alive, __global const ulong* offset,
                            ulong n)
{
    const ulong chunk = get_global_id(0);
    const ulong begin = chunk * STOKE_EMBER_CHUNK;
    if (begin >= n) return; /* the range is rounded up to the fixed work-group size */
    const ulong end = begin + STOKE_EMBER_CHUNK < n ? begin + STOKE_EMBER_CHUNK : n;
    ulong out = offset[chunk];
    for (ulong m = begin; m < end; ++m) {
        if (!alive[m]) continue;
        qpx[out] = ppx[m];
        qpy[out] = ppy[m];
        qpz[out] = ppz[m];
        qvx[out] = pvx[m];
        qvy[out] = pvy[m];
        qvz[out] = pvz[m];
        qtk[out] = ptk[m];
        qage[out] = page[m];
        qlife[out] = plife[m];
        qid[out] = pid[m];
        ++out;
    }
}
