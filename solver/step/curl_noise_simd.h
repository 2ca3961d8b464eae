// The vector twin of CurlNoiseTile::sample() (wavelet_noise.h), for STOKE_SIMD_LANES cells at once,
// in GCC vector extensions: each lane performs the scalar code's IEEE operations in its order (no
// FMA), so every lane count gives the scalar bits. curl_noise_rows.cpp includes this file once per
// instruction set, inside a namespace of its own and, for AVX2, under a target pragma (as
// advection.cpp includes interp_simd.h): no include guard, and the includer provides <cstring>,
// <cmath>, wavelet_noise.h and, for 8 lanes, <immintrin.h>.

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
    const VecI y1 = (y0 + 1) & m, z1 = (z0 + 1) & m;
    // The node (x0, y, z) of each corner pair along x; (x0 + 1, y, z) follows it (the padded
    // column, wavelet_noise.h). Pair p = y + 2 z holds corners 2 p (x0) and 2 p + 1 (x0 + 1).
    const int row = n + 1;
    const VecI pair[4] = {4 * ((z0 * n + y0) * row + x0), 4 * ((z0 * n + y1) * row + x0),
                          4 * ((z1 * n + y0) * row + x0), 4 * ((z1 * n + y1) * row + x0)};
    VecF c[8][3];
#if STOKE_SIMD_LANES == 8 && !defined(LANE_LOADS)
    // A pair's two nodes are one 32-byte load a lane; an 8 x 8 transpose of the lanes' loads
    // gives the six components as vectors (measured 1.2x faster here than lane-by-lane loads, BM_CurlNoiseRow).
    for (int p = 0; p < 4; ++p) {
        __m256 v[8];
        for (int l = 0; l < 8; ++l) v[l] = _mm256_loadu_ps(psi + pair[p][l]);
        __m256 t[8], u[8];
        for (int q = 0; q < 4; ++q) {
            t[2 * q] = _mm256_unpacklo_ps(v[2 * q], v[2 * q + 1]);
            t[2 * q + 1] = _mm256_unpackhi_ps(v[2 * q], v[2 * q + 1]);
        }
        for (int q = 0; q < 2; ++q) {
            u[4 * q] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0x44);
            u[4 * q + 1] = _mm256_shuffle_ps(t[4 * q], t[4 * q + 2], 0xEE);
            u[4 * q + 2] = _mm256_shuffle_ps(t[4 * q + 1], t[4 * q + 3], 0x44);
        }
        const __m256 col[6] = {_mm256_permute2f128_ps(u[0], u[4], 0x20), _mm256_permute2f128_ps(u[1], u[5], 0x20),
                               _mm256_permute2f128_ps(u[2], u[6], 0x20), _mm256_permute2f128_ps(u[0], u[4], 0x31),
                               _mm256_permute2f128_ps(u[1], u[5], 0x31), _mm256_permute2f128_ps(u[2], u[6], 0x31)};
        for (int q = 0; q < 3; ++q) {
            std::memcpy(&c[2 * p][q], &col[q], sizeof(VecF));
            std::memcpy(&c[2 * p + 1][q], &col[3 + q], sizeof(VecF));
        }
    }
#else
    for (int p = 0; p < 4; ++p)
        for (int l = 0; l < kLanes; ++l) {
            const float* at = psi + pair[p][l];
            for (int q = 0; q < 3; ++q) {
                c[2 * p][q][l] = at[q];
                c[2 * p + 1][q][l] = at[4 + q];
            }
        }
#endif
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
