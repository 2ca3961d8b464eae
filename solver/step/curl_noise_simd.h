// The vector twin of CurlNoiseTile::sample() (wavelet_noise.h), for STOKE_SIMD_LANES cells at once,
// in GCC vector extensions: each lane performs the scalar code's IEEE operations in its order (no
// FMA), so every lane count gives the scalar bits. curl_noise_rows.cpp includes this file once per
// instruction set, inside a namespace of its own and, for AVX2, under a target pragma (as
// advection.cpp includes interp_simd.h): no include guard, and the includer provides <cstring>,
// <cmath> and wavelet_noise.h.

#ifndef STOKE_SIMD_LANES
#error "curl_noise_simd.h is included by curl_noise_rows.cpp once per instruction set (STOKE_SIMD_LANES)"
#endif

typedef float VecF __attribute__((vector_size(4 * STOKE_SIMD_LANES)));
typedef int VecI __attribute__((vector_size(4 * STOKE_SIMD_LANES)));
constexpr int kLanes = STOKE_SIMD_LANES;

inline VecF loadV(const float* p)
{
    VecF r;
    std::memcpy(&r, p, sizeof r);
    return r;
}

inline void storeV(float* p, VecF v) { std::memcpy(p, &v, sizeof v); }

inline VecF splat(float v)
{
    VecF r;
    for (int l = 0; l < kLanes; ++l) r[l] = v;
    return r;
}

inline VecF lerpV(VecF a, VecF b, VecF t) { return a + t * (b - a); }

// floor(q) as an int and q - floor(q), for the non-negative and the negative alike.
inline void splitV(VecF q, VecI* whole, VecF* frac)
{
    VecI i = __builtin_convertvector(q, VecI);  // truncates toward 0
    i += (__builtin_convertvector(i, VecF) > q);  // -1 where that was above q
    *whole = i;
    *frac = q - __builtin_convertvector(i, VecF);
}

// curl of the trilinear potential at q (lattice samples), times scale: sample()'s operations.
inline void curlV(const float* psi, int n, float scale, VecF qx, VecF qy, VecF qz, VecF* cx, VecF* cy, VecF* cz)
{
    VecI x0, y0, z0;
    VecF tx, ty, tz;
    splitV(qx, &x0, &tx);
    splitV(qy, &y0, &ty);
    splitV(qz, &z0, &tz);
    const int m = n - 1;
    x0 &= m;
    y0 &= m;
    z0 &= m;
    const VecI x1 = (x0 + 1) & m, y1 = (y0 + 1) & m, z1 = (z0 + 1) & m;
    const VecI r00 = (z0 * n + y0) * n, r10 = (z0 * n + y1) * n, r01 = (z1 * n + y0) * n, r11 = (z1 * n + y1) * n;
    // Corner n = x + 2 y + 4 z, as in sample().
    const VecI idx[8] = {3 * (r00 + x0), 3 * (r00 + x1), 3 * (r10 + x0), 3 * (r10 + x1),
                         3 * (r01 + x0), 3 * (r01 + x1), 3 * (r11 + x0), 3 * (r11 + x1)};
    VecF c[8][3];
    // (Lane-by-lane loads: measured 7% faster here than AVX2 gathers.)
    for (int k = 0; k < 8; ++k)
        for (int l = 0; l < kLanes; ++l) {
            const float* p = psi + idx[k][l];
            c[k][0][l] = p[0];
            c[k][1][l] = p[1];
            c[k][2][l] = p[2];
        }
    auto dx = [&](int q) {
        return lerpV(lerpV(c[1][q] - c[0][q], c[3][q] - c[2][q], ty), lerpV(c[5][q] - c[4][q], c[7][q] - c[6][q], ty),
                     tz);
    };
    auto dy = [&](int q) {
        return lerpV(lerpV(c[2][q] - c[0][q], c[3][q] - c[1][q], tx), lerpV(c[6][q] - c[4][q], c[7][q] - c[5][q], tx),
                     tz);
    };
    auto dz = [&](int q) {
        return lerpV(lerpV(c[4][q] - c[0][q], c[5][q] - c[1][q], tx), lerpV(c[6][q] - c[2][q], c[7][q] - c[3][q], tx),
                     ty);
    };
    const VecF s = splat(scale);
    *cx = (dy(2) - dz(1)) * s;
    *cy = (dz(0) - dx(2)) * s;
    *cz = (dx(1) - dy(0)) * s;
}

inline void sampleRowV(const float* psi, int n, float scale, const CurlNoiseTile::Row& r)
{
    for (int m = 0; m < r.n; m += kLanes) {
        VecF tu = splat(0.f), tv = splat(0.f), tw = splat(0.f);
        for (int s = 0; s < 2; ++s) {
            if (r.weight[s] <= 0.f) continue;
            const VecF px = loadV(r.tex[s][0] + m), py = loadV(r.tex[s][1] + m), pz = loadV(r.tex[s][2] + m);
            for (int o = 0; o < r.octaves; ++o) {
                const VecF f = splat(r.frequency[o]);
                VecF cx, cy, cz;
                curlV(psi, n, scale, px * f, py * f, pz * f, &cx, &cy, &cz);
                const VecF w = splat(r.weight[s] * r.gain[o]);
                tu += w * cx;
                tv += w * cy;
                tw += w * cz;
            }
        }
        const VecF a = loadV(r.amplitude + m);
        storeV(r.out[0] + m, tu * a);
        storeV(r.out[1] + m, tv * a);
        storeV(r.out[2] + m, tw * a);
    }
}
