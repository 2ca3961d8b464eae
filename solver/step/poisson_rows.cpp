// Row kernels of the Poisson smoother (poisson_system.h), compiled twice, for AVX2 and for plain
// x86-64, with GCC's target_clones: the loader picks the clone this CPU runs. Neither clone may
// contract a * b + c into an FMA (AVX2 alone does not enable FMA), so both give the scalar bits.
#include "solver/step/poisson_system.h"

namespace stoke::poisson {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void gaussSeidelRow(const uint8_t* __restrict t, const float* __restrict b, const float* __restrict c,
                    const float* __restrict ym, const float* __restrict yp, const float* __restrict zm,
                    const float* __restrict zp, int nx, float* __restrict out)
{
    for (int i = 1; i < nx - 1; ++i) {
        const float sum = ((ym[i] + yp[i]) + (zm[i] + zp[i])) + (c[i - 1] + c[i + 1]);
        out[i] = inverseDiagonal(t[i]) * (b[i] + sum);
    }
}

}  // namespace stoke::poisson
