/* Combustion and cooling (Nguyen, Fedkiw and Jensen 2002; Bridson ch. 9), the device twin of
 * burnFuel, coolGas and expansionDivergence in solver/step/combustion.cpp, operation for operation
 * (FP_CONTRACT off). Per cell, one work-item per x-row on CPU devices (STOKE_EACH, common.cl).
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ. */

#define CIDX stoke_linear_index(i, j, k, STOKE_NX, STOKE_NY)

#if STOKE_ROWS
/* The row forms for CPU devices: blocks of 8 cells as vectors, the branches as selects (each lane
 * the per-cell form's operations and result), the rest of the row per cell. */
inline float8 c8_max(float8 a, float8 b) { return select(a, b, a < b); } /* stoke_max lane by lane */
inline float8 c8_min(float8 a, float8 b) { return select(a, b, b < a); } /* stoke_min lane by lane */
#define C8(p) vload8(0, (p) + row + i)
#define C8_ROW                                                                                        \
    const int j = get_global_id(0), k = get_global_id(1);                                             \
    const size_t row = stoke_linear_index(0, j, k, STOKE_NX, STOKE_NY);                               \
    int i = 0;                                                                                        \
    for (; i + 8 <= STOKE_NX; i += 8)
#endif

/* burned = the fuel burned during the substep; flame fades and is raised where fuel burns. */
inline void stoke_burn_cell(__global float* fuel, __global float* flame, __global float* density,
                            __global float* temperature, __global float* burned, __global const uchar* flags,
                            float burnFraction, float flameKeep, float ignitionK, float heatRelease, float maxK,
                            float smokeYield, float burnPerSubstep, size_t n)
{
    const float f = fuel[n], t = temperature[n];
    const float fl = flame[n] * flameKeep;
    float b = 0.f;
    if (f > 0.f && t > ignitionK && !(flags[n] & STOKE_CELL_SOLID)) {
        b = f * burnFraction;
        fuel[n] = f - b;
        temperature[n] = stoke_max(t, stoke_min(t + heatRelease * b, maxK));
        density[n] += smokeYield * b;
        flame[n] = stoke_max(fl, stoke_min(1.f, b / burnPerSubstep));
    } else {
        flame[n] = fl;
    }
    burned[n] = b;
}

#if STOKE_ROWS
__kernel void burn_fuel(__global float* fuel, __global float* flame, __global float* density,
                        __global float* temperature, __global float* burned, __global const uchar* flags,
                        float burnFraction, float flameKeep, float ignitionK, float heatRelease, float maxK,
                        float smokeYield, float burnPerSubstep)
{
    C8_ROW
    {
        const float8 f = C8(fuel), t = C8(temperature), fl = C8(flame) * flameKeep, d = C8(density);
        const int8 fluid = (convert_int8(vload8(0, flags + row + i)) & (int8)STOKE_CELL_SOLID) == (int8)0;
        const int8 burns = (f > 0.f) & (t > ignitionK) & fluid;
        const float8 b = select((float8)0.f, f * burnFraction, burns);
        vstore8(select(f, f - b, burns), 0, fuel + row + i);
        vstore8(select(t, c8_max(t, c8_min(t + heatRelease * b, (float8)maxK)), burns), 0, temperature + row + i);
        vstore8(select(d, d + smokeYield * b, burns), 0, density + row + i);
        vstore8(select(fl, c8_max(fl, c8_min((float8)1.f, b / burnPerSubstep)), burns), 0, flame + row + i);
        vstore8(b, 0, burned + row + i);
    }
    for (; i < STOKE_NX; ++i)
        stoke_burn_cell(fuel, flame, density, temperature, burned, flags, burnFraction, flameKeep, ignitionK,
                        heatRelease, maxK, smokeYield, burnPerSubstep, row + i);
}
#else
__kernel void burn_fuel(__global float* fuel, __global float* flame, __global float* density,
                        __global float* temperature, __global float* burned, __global const uchar* flags,
                        float burnFraction, float flameKeep, float ignitionK, float heatRelease, float maxK,
                        float smokeYield, float burnPerSubstep)
{
    STOKE_EACH(STOKE_NX)
    stoke_burn_cell(fuel, flame, density, temperature, burned, flags, burnFraction, flameKeep, ignitionK,
                    heatRelease, maxK, smokeYield, burnPerSubstep, CIDX);
}
#endif

/* Radiative (exact T^4 law) or Newtonian cooling of gas hotter than ambient. */
inline void stoke_cool_cell(__global float* temperature, float ambientK, float span, float rate, float dt,
                            float newtonKeep, int radiative, size_t n)
{
    const float t = temperature[n];
    const float excess = t - ambientK;
    if (excess <= 0.f) return;
    if (radiative) {
        const float th = excess / span;
        temperature[n] = ambientK + span * th / cbrt(1.f + 3.f * rate * th * th * th * dt);
    } else {
        temperature[n] = ambientK + excess * newtonKeep;
    }
}

/* Per cell in either form: most cells are at ambient and skip the cbrt, which an 8-cell block
 * would compute for all of them (measured 4 times slower on PoCL at 128^3). */
__kernel void cool_gas(__global float* temperature, float ambientK, float span, float rate, float dt,
                       float newtonKeep, int radiative)
{
    STOKE_EACH(STOKE_NX) stoke_cool_cell(temperature, ambientK, span, rate, dt, newtonKeep, radiative, CIDX);
}

/* field *= scale (the burned fuel into the divergence the projection must produce). */
__kernel void scale_field(__global float* field, float scale)
{
    STOKE_EACH(STOKE_NX) field[CIDX] *= scale;
}
