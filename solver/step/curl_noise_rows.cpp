// CurlNoiseTile::sampleRow (wavelet_noise.h): the vector kernel of curl_noise_simd.h for 4 lanes
// (SSE2, any x86-64) and 8 (AVX2, chosen at run time, compiled under a target pragma so that the
// build stays plain x86-64). Both give sample()'s bits.
#include <cmath>
#include <cstring>

#include "solver/step/wavelet_noise.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define STOKE_NOISE_AVX2 1
#else
#define STOKE_NOISE_AVX2 0
#endif

#if STOKE_NOISE_AVX2
#include <immintrin.h>
#endif

namespace stoke {
namespace noise4 {
#define STOKE_SIMD_LANES 4
#include "solver/step/curl_noise_simd.h"
#undef STOKE_SIMD_LANES
}  // namespace noise4

#if STOKE_NOISE_AVX2
#pragma GCC push_options
#pragma GCC target("avx2")
namespace noise8 {
#define STOKE_SIMD_LANES 8
#include "solver/step/curl_noise_simd.h"
#undef STOKE_SIMD_LANES
}  // namespace noise8
#pragma GCC pop_options
#endif

void CurlNoiseTile::sampleRow(const Row& row) const
{
#if STOKE_NOISE_AVX2
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) {
        noise8::sampleRowV(mPsi.data(), mN, mScale, row);
        return;
    }
#endif
    noise4::sampleRowV(mPsi.data(), mN, mScale, row);
}

}  // namespace stoke
