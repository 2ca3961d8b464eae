/* Moving and emitting colliders on the device (the twins of SmokeSolver::updateColliders and
 * applyColliderEmission, solver/sim/smoke_solver.cpp and solver/sim/collider.cpp). The host poses
 * and voxelises the colliders; these kernels apply the result to the fields with the CPU's float
 * operations in the CPU's order. */

/* Cells the solid moved into lose their smoke, heat and fuel: nothing is left inside a solid. */
__kernel void clear_solid(__global float* density, __global float* temperature, __global float* fuel,
                          __global float* flame, __global const uchar* flags, float ambient, int hasFire)
{
    STOKE_EACH(STOKE_NX)
    {
        const size_t n = stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY);
        if (!(flags[n] & STOKE_CELL_SOLID)) continue;
        density[n] = 0.f;
        temperature[n] = ambient;
        if (hasFire) {
            fuel[n] = 0.f;
            flame[n] = 0.f;
        }
    }
}

/* One emitting collider over the index box at (i0, j0, k0) of bx by by by bz cells: `weight` holds
 * the host's shell weights (colliderEmissionWeight) for the box, x fastest. One work-item a box cell
 * over a 1-D range rounded up to the fixed work-group size (the box changes every substep, and a
 * driver such as PoCL compiles the kernel again for every new work-group shape). */
__kernel void collider_emit(__global const float* weight, int i0, int j0, int k0, int bx, int by, int bz,
                            __global float* density, __global float* temperature, __global float* fuel,
                            float densityRate, float fuelRate, int hasFuel, int hasTemperature, float targetK,
                            float ambient, float dt)
{
    const size_t m = get_global_id(0);
    if (m >= (size_t)bx * (size_t)by * (size_t)bz) return;
    const int i = (int)(m % (size_t)bx), j = (int)((m / (size_t)bx) % (size_t)by),
              k = (int)(m / ((size_t)bx * (size_t)by));
    const float w = weight[m];
    if (w <= 0.f) return;
    const size_t n = stoke_linear_index(i0 + i, j0 + j, k0 + k, STOKE_NX, STOKE_NY);
    density[n] += densityRate * dt * w;
    if (hasFuel) fuel[n] += fuelRate * dt * w;
    if (hasTemperature) {
        const float t = temperature[n];
        temperature[n] = stoke_max(t, ambient + (targetK - ambient) * w);
    }
}
