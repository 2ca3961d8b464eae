// MIC(0) preconditioner (Bridson, "Fluid Simulation for Computer Graphics", 2nd ed., section 5.4).
#include "solver/step/pcg_mic0.h"

#include <cmath>

namespace stoke {

using namespace poisson;

namespace {

constexpr double kTuning = 0.97;  // tau: the share of the dropped fill moved to the diagonal
constexpr double kSafety = 0.25;  // sigma: falls back to the diagonal where e would be too small

}  // namespace

void Mic0Preconditioner::build(const StencilGrid& g)
{
    mPrecon.assign(g.count(), 0.f);
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const size_t sx = size_t(nx), sxy = g.sliceSize();
    auto fluid = [&](size_t c) { return (g.type[c] & kUnknownBit) != 0; };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t c = g.rowOffset(j, k) + size_t(i);
                const uint8_t t = g.type[c];
                if (!(t & kUnknownBit) || (t & kDiagonalBits) == 0) continue;
                const double extra = g.extraDiagonal ? double(g.extraDiagonal[c]) : 0.0;
                const double diag = double(t & kDiagonalBits) + extra;
                double e = diag;
                // A lower neighbour n couples with -1 (one without an unknown has precon 0). Its
                // own couplings to the cells further along the two other axes are the fill MIC(0)
                // drops; tau of it goes back on the diagonal.
                if (i > 0) {
                    const double p = mPrecon[c - 1];
                    const int other =
                        (j + 1 < ny && fluid(c - 1 + sx)) + (k + 1 < nz && fluid(c - 1 + sxy));
                    e -= p * p * (1.0 + kTuning * other);
                }
                if (j > 0) {
                    const double p = mPrecon[c - sx];
                    const int other =
                        (i + 1 < nx && fluid(c - sx + 1)) + (k + 1 < nz && fluid(c - sx + sxy));
                    e -= p * p * (1.0 + kTuning * other);
                }
                if (k > 0) {
                    const double p = mPrecon[c - sxy];
                    const int other =
                        (i + 1 < nx && fluid(c - sxy + 1)) + (j + 1 < ny && fluid(c - sxy + sx));
                    e -= p * p * (1.0 + kTuning * other);
                }
                if (e < kSafety * diag) e = diag;
                mPrecon[c] = float(1.0 / std::sqrt(e));
            }
}

void Mic0Preconditioner::apply(const StencilGrid& g, const float* r, float* z) const
{
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const size_t sx = size_t(nx), sxy = g.sliceSize();
    const float* pre = mPrecon.data();
    // Forward: L q = r, with L = diag(1 / precon) + the strictly lower couplings (-1) scaled by
    // the neighbour's precon. A cell without an unknown has precon 0 and so stays 0.
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t c = g.rowOffset(j, k) + size_t(i);
                float s = r[c];
                if (i > 0) s += pre[c - 1] * z[c - 1];
                if (j > 0) s += pre[c - sx] * z[c - sx];
                if (k > 0) s += pre[c - sxy] * z[c - sxy];
                z[c] = s * pre[c];
            }
    // Backward: L^T z = q, in place.
    for (int k = nz - 1; k >= 0; --k)
        for (int j = ny - 1; j >= 0; --j)
            for (int i = nx - 1; i >= 0; --i) {
                const size_t c = g.rowOffset(j, k) + size_t(i);
                float s = 0.f;
                if (i + 1 < nx) s += z[c + 1];
                if (j + 1 < ny) s += z[c + sx];
                if (k + 1 < nz) s += z[c + sxy];
                z[c] = (z[c] + pre[c] * s) * pre[c];
            }
}

}  // namespace stoke
