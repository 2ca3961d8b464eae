/* Liquid particles binned by cell (solver/cl/cl_liquid_particles.h): a counting sort whose result does
 * not depend on the order the device runs work-items in. The counts are integer atomics (exact in
 * any order); a cell's particles land in its slots in any order and are then sorted by id, so the
 * sorted arrays are the same bytes on every run. The particles are one float buffer of STOKE_PF
 * arrays of `cap` floats each (position, velocity, then APIC's nine affine terms).
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ, STOKE_PF, STOKE_SCAN_BLOCK. */

#define STOKE_GONE 0xFFFFFFFFu

/* LiquidParticles::cellOf: the nearest cell centre, clamped to the grid. */
STOKE_INLINE uint stoke_particle_cell(float px, float py, float pz, float ox, float oy, float oz, float h)
{
    const int i = stoke_clampi((int)round((px - ox) / h - 0.5f), 0, STOKE_NX - 1);
    const int j = stoke_clampi((int)round((py - oy) / h - 0.5f), 0, STOKE_NY - 1);
    const int k = stoke_clampi((int)round((pz - oz) / h - 0.5f), 0, STOKE_NZ - 1);
    return (uint)stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
}

/* Each particle's cell (kept as its key unless an earlier stage marked it gone), counted. */
__kernel void bin_count(__global const float* f, uint cap, uint n, float ox, float oy, float oz, float h,
                        __global uint* key, __global uint* count)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    if (key[p] == STOKE_GONE) return;
    const uint c = stoke_particle_cell(f[p], f[cap + p], f[2 * cap + p], ox, oy, oz, h);
    key[p] = c;
    atomic_inc(&count[c]);
}

/* Exclusive scan, pass 1: each work-item scans one block of STOKE_SCAN_BLOCK entries in order. */
__kernel void scan_blocks(__global const uint* in, uint n, __global uint* out, __global uint* blockSums)
{
    const uint b = get_global_id(0);
    const uint first = b * STOKE_SCAN_BLOCK;
    if (first >= n) return;
    const uint last = min(n, first + STOKE_SCAN_BLOCK);
    uint s = 0;
    for (uint i = first; i < last; ++i) {
        const uint v = in[i];
        out[i] = s;
        s += v;
    }
    blockSums[b] = s;
}

/* Pass 2, one work-item: the blocks' sums scanned in order; total[0] the grand total. */
__kernel void scan_sums(__global uint* blockSums, uint blocks, __global uint* total)
{
    uint s = 0;
    for (uint b = 0; b < blocks; ++b) {
        const uint v = blockSums[b];
        blockSums[b] = s;
        s += v;
    }
    total[0] = s;
}

/* Pass 3: each entry gets its block's offset. */
__kernel void scan_add(__global uint* out, uint n, __global const uint* blockSums)
{
    const uint i = get_global_id(0);
    if (i < n) out[i] += blockSums[i / STOKE_SCAN_BLOCK];
}

/* Each binned particle takes a slot of its cell's range. */
__kernel void bin_scatter(__global const uint* key, uint n, __global const uint* start, __global uint* cursor,
                          __global uint* order)
{
    const uint p = get_global_id(0);
    if (p >= n) return;
    const uint c = key[p];
    if (c == STOKE_GONE) return;
    order[start[c] + atomic_inc(&cursor[c])] = p;
}

/* A cell's slots sorted by particle id (insertion sort: a cell holds a few dozen at most), and its
 * kept count: the first `cap` of them by id (LiquidSolver::reseed keeps a crowded cell's first
 * 2 ppc particles, which on the CPU, whose arrays are in id order, are those with the lowest ids). */
__kernel void bin_sort_cells(__global const uint* start, __global const uint* count, __global const uint* id,
                             __global uint* order, uint keepCap, __global uint* keep)
{
    const uint c = get_global_id(0);
    if (c >= (uint)(STOKE_NX * STOKE_NY * STOKE_NZ)) return;
    const uint s = start[c], m = count[c];
    for (uint a = 1; a < m; ++a) {
        const uint p = order[s + a];
        const uint key = id[p];
        uint b = a;
        while (b > 0 && id[order[s + b - 1]] > key) {
            order[s + b] = order[s + b - 1];
            --b;
        }
        order[s + b] = p;
    }
    keep[c] = min(m, keepCap);
}

/* The kept particles copied into their sorted places of the other buffer. */
__kernel void bin_gather(__global const uint* start, __global const uint* keep, __global const uint* keptStart,
                         __global const uint* order, __global const float* f, __global const uint* id, uint cap,
                         __global float* outF, __global uint* outId, uint outCap)
{
    const uint c = get_global_id(0);
    if (c >= (uint)(STOKE_NX * STOKE_NY * STOKE_NZ)) return;
    const uint s = start[c], m = keep[c], d = keptStart[c];
    for (uint r = 0; r < m; ++r) {
        const uint p = order[s + r];
        for (int a = 0; a < STOKE_PF; ++a) outF[a * outCap + d + r] = f[a * cap + p];
        outId[d + r] = id[p];
    }
}
