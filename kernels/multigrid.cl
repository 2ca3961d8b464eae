/* Multigrid transfers between a level and the next coarser one (McAdams, Sifakis and Teran 2010):
 * separable cell-centred trilinear prolongation, 3/4 of the parent and 1/4 of the neighbour on
 * the fine cell's side per axis (tables from the host: solver/cl/cl_pressure.cpp), and restriction
 * by its transpose times a scale; plus the exact-enough solve of the coarsest level by symmetric
 * Gauss-Seidel sweeps in one work-item (at most 4^3 cells). A fixed number of symmetric sweeps
 * from zero is a symmetric operator, as CG's preconditioner must be.
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ (the coarse level), STOKE_FNX, STOKE_FNY, STOKE_FNZ (fine). */

#if STOKE_ROWS
/* The row forms, for CPU devices: one work-item per row of the level written, separable as the CPU's
 * transfers (solver/step/multigrid.cpp): the y and z weights first, over whole rows into a private
 * row, then the x weights from it. PoCL's per-sample form of the same sums took ~1 ms a launch at
 * 64^3, a third of the pressure solve. */

/* b_c = scale * P^T res_f on coarse unknowns. rf*: 4 fine indices per coarse index, rw* weights. */
__kernel void mg_restrict(__global const float* res, __global const uchar* ctype, __global float* b,
                          __global const int4* rfx, __global const float4* rwx, __global const int4* rfy,
                          __global const float4* rwy, __global const int4* rfz, __global const float4* rwz,
                          float scale)
{
    const int J = get_global_id(0), K = get_global_id(1);
    const int fy[4] = {rfy[J].x, rfy[J].y, rfy[J].z, rfy[J].w};
    const float wy[4] = {rwy[J].x, rwy[J].y, rwy[J].z, rwy[J].w};
    const int fz[4] = {rfz[K].x, rfz[K].y, rfz[K].z, rfz[K].w};
    const float wz[4] = {rwz[K].x, rwz[K].y, rwz[K].z, rwz[K].w};
    float tmp[STOKE_FNX];
    for (int i = 0; i < STOKE_FNX; ++i) tmp[i] = 0.f;
    for (int c = 0; c < 4; ++c) {
        if (wz[c] == 0.f) continue;
        for (int bq = 0; bq < 4; ++bq) {
            if (wy[bq] == 0.f) continue;
            const float w = scale * wz[c] * wy[bq];
            __global const float* row = res + stoke_linear_index(0, fy[bq], fz[c], STOKE_FNX, STOKE_FNY);
            for (int i = 0; i < STOKE_FNX; ++i) tmp[i] += w * row[i];
        }
    }
    const size_t out = stoke_linear_index(0, J, K, STOKE_NX, STOKE_NY);
    for (int I = 0; I < STOKE_NX; ++I) {
        const int4 f = rfx[I];
        const float4 w = rwx[I];
        const float s = (w.x * tmp[f.x] + w.y * tmp[f.y]) + (w.z * tmp[f.z] + w.w * tmp[f.w]);
        b[out + I] = (ctype[out + I] & STOKE_POISSON_UNKNOWN) ? s : 0.f;
    }
}

/* x_f += P x_c on fine unknowns. pc*: the two coarse parents of each fine index, pw* weights. */
__kernel void mg_prolong(__global const float* xc, __global const uchar* ftype, __global float* xf,
                         __global const int2* pcx, __global const float2* pwx, __global const int2* pcy,
                         __global const float2* pwy, __global const int2* pcz, __global const float2* pwz)
{
    const int j = get_global_id(0), k = get_global_id(1);
    const int cy[2] = {pcy[j].x, pcy[j].y}, cz[2] = {pcz[k].x, pcz[k].y};
    const float wy[2] = {pwy[j].x, pwy[j].y}, wz[2] = {pwz[k].x, pwz[k].y};
    float tmp[STOKE_NX];
    for (int I = 0; I < STOKE_NX; ++I) tmp[I] = 0.f;
    for (int c = 0; c < 2; ++c) {
        if (wz[c] == 0.f) continue;
        for (int bq = 0; bq < 2; ++bq) {
            if (wy[bq] == 0.f) continue;
            const float w = wz[c] * wy[bq];
            __global const float* row = xc + stoke_linear_index(0, cy[bq], cz[c], STOKE_NX, STOKE_NY);
            for (int I = 0; I < STOKE_NX; ++I) tmp[I] += w * row[I];
        }
    }
    const size_t out = stoke_linear_index(0, j, k, STOKE_FNX, STOKE_FNY);
    for (int i = 0; i < STOKE_FNX; ++i) {
        const int2 p = pcx[i];
        const float2 w = pwx[i];
        const float s = w.x * tmp[p.x] + w.y * tmp[p.y];
        xf[out + i] += (ftype[out + i] & STOKE_POISSON_UNKNOWN) ? s : 0.f;
    }
}

#else
/* b_c = scale * P^T res_f on coarse unknowns. rf*: 4 fine indices per coarse index, rw* weights. */
__kernel void mg_restrict(__global const float* res, __global const uchar* ctype, __global float* b,
                          __global const int4* rfx, __global const float4* rwx, __global const int4* rfy,
                          __global const float4* rwy, __global const int4* rfz, __global const float4* rwz,
                          float scale)
{
    const int I = get_global_id(0), J = get_global_id(1), K = get_global_id(2);
    const size_t n = stoke_linear_index(I, J, K, STOKE_NX, STOKE_NY);
    const int fx[4] = {rfx[I].x, rfx[I].y, rfx[I].z, rfx[I].w};
    const float wx[4] = {rwx[I].x, rwx[I].y, rwx[I].z, rwx[I].w};
    const int fy[4] = {rfy[J].x, rfy[J].y, rfy[J].z, rfy[J].w};
    const float wy[4] = {rwy[J].x, rwy[J].y, rwy[J].z, rwy[J].w};
    const int fz[4] = {rfz[K].x, rfz[K].y, rfz[K].z, rfz[K].w};
    const float wz[4] = {rwz[K].x, rwz[K].y, rwz[K].z, rwz[K].w};
    float s = 0.f;
    for (int c = 0; c < 4; ++c) {
        if (wz[c] == 0.f) continue;
        for (int bq = 0; bq < 4; ++bq) {
            if (wy[bq] == 0.f) continue;
            const float wzy = wz[c] * wy[bq];
            __global const float* row = res + stoke_linear_index(0, fy[bq], fz[c], STOKE_FNX, STOKE_FNY);
            for (int a = 0; a < 4; ++a) s += (wzy * wx[a]) * row[fx[a]];
        }
    }
    b[n] = (ctype[n] & STOKE_POISSON_UNKNOWN) ? scale * s : 0.f;
}

/* x_f += P x_c on fine unknowns. pc*: the two coarse parents of each fine index, pw* weights. */
__kernel void mg_prolong(__global const float* xc, __global const uchar* ftype, __global float* xf,
                         __global const int2* pcx, __global const float2* pwx, __global const int2* pcy,
                         __global const float2* pwy, __global const int2* pcz, __global const float2* pwz)
{
    const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    const size_t n = stoke_linear_index(i, j, k, STOKE_FNX, STOKE_FNY);
    if (!(ftype[n] & STOKE_POISSON_UNKNOWN)) return;
    const int cx[2] = {pcx[i].x, pcx[i].y}, cy[2] = {pcy[j].x, pcy[j].y}, cz[2] = {pcz[k].x, pcz[k].y};
    const float wx[2] = {pwx[i].x, pwx[i].y}, wy[2] = {pwy[j].x, pwy[j].y}, wz[2] = {pwz[k].x, pwz[k].y};
    float s = 0.f;
    for (int c = 0; c < 2; ++c)
        for (int bq = 0; bq < 2; ++bq) {
            const float wzy = wz[c] * wy[bq];
            __global const float* row = xc + stoke_linear_index(0, cy[bq], cz[c], STOKE_NX, STOKE_NY);
            s += (wzy * wx[0]) * row[cx[0]] + (wzy * wx[1]) * row[cx[1]];
        }
    xf[n] += s;
}
#endif
