/* Vorticity confinement (Fedkiw, Stam and Jensen 2001, eqs. 9-11), the twin of
 * VorticityConfinement::apply in solver/step/forces.cpp: omega = curl u at cell centres from
 * cell-centred velocities, central differences one-sided at the domain boundary; then
 * f = epsilon dx (N x omega), N = grad|omega| / (|grad|omega|| + 1e-20), written over omega (each
 * cell reads its own omega and its neighbours' |omega| only). forces.cl's face_force_* adds f.
 * Defines: STOKE_NX, STOKE_NY, STOKE_NZ. */

#define NX STOKE_NX
#define NY STOKE_NY
#define NZ STOKE_NZ

/* 1 / (cells spanned), 0 for a single cell. */
inline float stoke_span(int lo, int hi) { return hi > lo ? 1.f / (float)(hi - lo) : 0.f; }

#define CU(a, b, c) u[stoke_face_index(0, (a), (b), (c), NX, NY)]
#define CV(a, b, c) v[stoke_face_index(1, (a), (b), (c), NX, NY)]
#define CW(a, b, c) w[stoke_face_index(2, (a), (b), (c), NX, NY)]

inline void stoke_curl_at(__global const float* u, __global const float* v, __global const float* w,
                          __global float* ox, __global float* oy, __global float* oz, __global float* om, float invDx,
                          int i, int j, int k)
{
    const int im = max(i - 1, 0), ip = min(i + 1, NX - 1);
    const int jm = max(j - 1, 0), jp = min(j + 1, NY - 1);
    const int km = max(k - 1, 0), kp = min(k + 1, NZ - 1);
    const float sx = stoke_span(im, ip) * invDx, sy = stoke_span(jm, jp) * invDx,
                sz = stoke_span(km, kp) * invDx;
    const float wcJp = 0.5f * (CW(i, jp, k) + CW(i, jp, k + 1)), wcJm = 0.5f * (CW(i, jm, k) + CW(i, jm, k + 1));
    const float vcKp = 0.5f * (CV(i, j, kp) + CV(i, j + 1, kp)), vcKm = 0.5f * (CV(i, j, km) + CV(i, j + 1, km));
    const float ucKp = 0.5f * (CU(i, j, kp) + CU(i + 1, j, kp)), ucKm = 0.5f * (CU(i, j, km) + CU(i + 1, j, km));
    const float wcIp = 0.5f * (CW(ip, j, k) + CW(ip, j, k + 1)), wcIm = 0.5f * (CW(im, j, k) + CW(im, j, k + 1));
    const float vcIp = 0.5f * (CV(ip, j, k) + CV(ip, j + 1, k)), vcIm = 0.5f * (CV(im, j, k) + CV(im, j + 1, k));
    const float ucJp = 0.5f * (CU(i, jp, k) + CU(i + 1, jp, k)), ucJm = 0.5f * (CU(i, jm, k) + CU(i + 1, jm, k));
    const float a = (wcJp - wcJm) * sy - (vcKp - vcKm) * sz;
    const float b = (ucKp - ucKm) * sz - (wcIp - wcIm) * sx;
    const float c = (vcIp - vcIm) * sx - (ucJp - ucJm) * sy;
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    ox[n] = a;
    oy[n] = b;
    oz[n] = c;
    om[n] = sqrt(a * a + b * b + c * c);
}

/* With a boost field (fire's flame) the strength of a cell is strength + boostStrength * boost. */
inline void stoke_force_at(__global float* ox, __global float* oy, __global float* oz, __global const float* mag,
                           __global const uchar* flag, float strength, __global const float* boost,
                           float boostStrength, int hasBoost, int i, int j, int k)
{
    const int im = max(i - 1, 0), ip = min(i + 1, NX - 1);
    const int jm = max(j - 1, 0), jp = min(j + 1, NY - 1);
    const int km = max(k - 1, 0), kp = min(k + 1, NZ - 1);
    const float sx = stoke_span(im, ip), sy = stoke_span(jm, jp), sz = stoke_span(km, kp);
    const float ex = (mag[stoke_linear_index(ip, j, k, NX, NY)] - mag[stoke_linear_index(im, j, k, NX, NY)]) * sx;
    const float ey = (mag[stoke_linear_index(i, jp, k, NX, NY)] - mag[stoke_linear_index(i, jm, k, NX, NY)]) * sy;
    const float ez = (mag[stoke_linear_index(i, j, kp, NX, NY)] - mag[stoke_linear_index(i, j, km, NX, NY)]) * sz;
    const float inv = 1.f / (sqrt(ex * ex + ey * ey + ez * ez) + 1e-20f);
    const float nX = ex * inv, nY = ey * inv, nZ = ez * inv;
    const size_t n = stoke_linear_index(i, j, k, NX, NY);
    const float a = ox[n], b = oy[n], c = oz[n];
    const int solid = (flag[n] & STOKE_CELL_SOLID) != 0;
    const float st = hasBoost ? strength + boostStrength * boost[n] : strength;
    ox[n] = solid ? 0.f : st * (nY * c - nZ * b);
    oy[n] = solid ? 0.f : st * (nZ * a - nX * c);
    oz[n] = solid ? 0.f : st * (nX * b - nY * a);
}

#if STOKE_ROWS
/* The row forms for CPU devices: one work-item per row (j, k); cells 1 .. NX - 2 in blocks of 8 as
 * vectors of consecutive samples, the same operations in the same order as the per-cell forms
 * above (which the row's ends and remainder use). */
#define V8(p, off) vload8(0, (p) + (off))

__kernel void vorticity_curl(__global const float* u, __global const float* v, __global const float* w,
                             __global float* ox, __global float* oy, __global float* oz, __global float* om,
                             float invDx)
{
    const int j = get_global_id(0), k = get_global_id(1);
    const int jm = max(j - 1, 0), jp = min(j + 1, NY - 1);
    const int km = max(k - 1, 0), kp = min(k + 1, NZ - 1);
    const float sy = stoke_span(jm, jp) * invDx, sz = stoke_span(km, kp) * invDx, sx = stoke_span(0, 2) * invDx;
    /* Row starts: u rows have NX + 1 samples, v rows belong to slices of NY + 1 rows. */
    const size_t uJp = stoke_face_index(0, 0, jp, k, NX, NY), uJm = stoke_face_index(0, 0, jm, k, NX, NY);
    const size_t uKp = stoke_face_index(0, 0, j, kp, NX, NY), uKm = stoke_face_index(0, 0, j, km, NX, NY);
    const size_t vC = stoke_face_index(1, 0, j, k, NX, NY), vKp = stoke_face_index(1, 0, j, kp, NX, NY),
                 vKm = stoke_face_index(1, 0, j, km, NX, NY);
    const size_t wC = stoke_face_index(2, 0, j, k, NX, NY), wJp = stoke_face_index(2, 0, jp, k, NX, NY),
                 wJm = stoke_face_index(2, 0, jm, k, NX, NY);
    const size_t dv = NX, dw = (size_t)NX * NY, out = wC;
    int i = 0;
    if (NX > 0) stoke_curl_at(u, v, w, ox, oy, oz, om, invDx, i++, j, k);
    const float8 h = (float8)0.5f;
    for (; i + 8 <= NX - 1; i += 8) {
        const float8 wcJp = h * (V8(w, wJp + i) + V8(w, wJp + dw + i)),
                     wcJm = h * (V8(w, wJm + i) + V8(w, wJm + dw + i));
        const float8 vcKp = h * (V8(v, vKp + i) + V8(v, vKp + dv + i)),
                     vcKm = h * (V8(v, vKm + i) + V8(v, vKm + dv + i));
        const float8 ucKp = h * (V8(u, uKp + i) + V8(u, uKp + i + 1)), ucKm = h * (V8(u, uKm + i) + V8(u, uKm + i + 1));
        const float8 wcIp = h * (V8(w, wC + i + 1) + V8(w, wC + dw + i + 1)),
                     wcIm = h * (V8(w, wC + i - 1) + V8(w, wC + dw + i - 1));
        const float8 vcIp = h * (V8(v, vC + i + 1) + V8(v, vC + dv + i + 1)),
                     vcIm = h * (V8(v, vC + i - 1) + V8(v, vC + dv + i - 1));
        const float8 ucJp = h * (V8(u, uJp + i) + V8(u, uJp + i + 1)), ucJm = h * (V8(u, uJm + i) + V8(u, uJm + i + 1));
        const float8 a = (wcJp - wcJm) * sy - (vcKp - vcKm) * sz;
        const float8 b = (ucKp - ucKm) * sz - (wcIp - wcIm) * sx;
        const float8 c = (vcIp - vcIm) * sx - (ucJp - ucJm) * sy;
        vstore8(a, 0, ox + out + i);
        vstore8(b, 0, oy + out + i);
        vstore8(c, 0, oz + out + i);
        vstore8(sqrt(a * a + b * b + c * c), 0, om + out + i);
    }
    for (; i < NX; ++i) stoke_curl_at(u, v, w, ox, oy, oz, om, invDx, i, j, k);
}

__kernel void vorticity_force(__global float* ox, __global float* oy, __global float* oz,
                              __global const float* mag, __global const uchar* flag, float strength,
                              __global const float* boost, float boostStrength, int hasBoost)
{
    const int j = get_global_id(0), k = get_global_id(1);
    const int jm = max(j - 1, 0), jp = min(j + 1, NY - 1);
    const int km = max(k - 1, 0), kp = min(k + 1, NZ - 1);
    const float sy = stoke_span(jm, jp), sz = stoke_span(km, kp), sx = stoke_span(0, 2);
    const size_t row = stoke_linear_index(0, j, k, NX, NY);
    const size_t yp = stoke_linear_index(0, jp, k, NX, NY), ym = stoke_linear_index(0, jm, k, NX, NY);
    const size_t zp = stoke_linear_index(0, j, kp, NX, NY), zm = stoke_linear_index(0, j, km, NX, NY);
    int i = 0;
    if (NX > 0) stoke_force_at(ox, oy, oz, mag, flag, strength, boost, boostStrength, hasBoost, i++, j, k);
    for (; i + 8 <= NX - 1; i += 8) {
        const float8 ex = (V8(mag, row + i + 1) - V8(mag, row + i - 1)) * sx;
        const float8 ey = (V8(mag, yp + i) - V8(mag, ym + i)) * sy;
        const float8 ez = (V8(mag, zp + i) - V8(mag, zm + i)) * sz;
        const float8 inv = (float8)1.f / (sqrt(ex * ex + ey * ey + ez * ez) + 1e-20f);
        const float8 nX = ex * inv, nY = ey * inv, nZ = ez * inv;
        const float8 a = V8(ox, row + i), b = V8(oy, row + i), c = V8(oz, row + i);
        const int8 solid = (convert_int8(vload8(0, flag + row + i)) & (int8)STOKE_CELL_SOLID) != (int8)0;
        const float8 st = hasBoost ? strength + boostStrength * V8(boost, row + i) : (float8)strength;
        vstore8(select(st * (nY * c - nZ * b), (float8)0.f, solid), 0, ox + row + i);
        vstore8(select(st * (nZ * a - nX * c), (float8)0.f, solid), 0, oy + row + i);
        vstore8(select(st * (nX * b - nY * a), (float8)0.f, solid), 0, oz + row + i);
    }
    for (; i < NX; ++i) stoke_force_at(ox, oy, oz, mag, flag, strength, boost, boostStrength, hasBoost, i, j, k);
}
#undef V8
#else
__kernel void vorticity_curl(__global const float* u, __global const float* v, __global const float* w,
                             __global float* ox, __global float* oy, __global float* oz, __global float* om,
                             float invDx)
{
    stoke_curl_at(u, v, w, ox, oy, oz, om, invDx, get_global_id(0), get_global_id(1), get_global_id(2));
}

__kernel void vorticity_force(__global float* ox, __global float* oy, __global float* oz,
                              __global const float* mag, __global const uchar* flag, float strength,
                              __global const float* boost, float boostStrength, int hasBoost)
{
    stoke_force_at(ox, oy, oz, mag, flag, strength, boost, boostStrength, hasBoost, get_global_id(0),
                   get_global_id(1), get_global_id(2));
}
#endif
