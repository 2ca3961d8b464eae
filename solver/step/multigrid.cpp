// Geometric multigrid V-cycle preconditioner (McAdams, Sifakis and Teran 2010); see multigrid.h.
#include "solver/step/multigrid.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace stoke {

using namespace poisson;

namespace {

// Red-black sweeps on the way down and on the way up. Two each took a 128^3 solve to 1e-5 from 8
// CG iterations to 5 for about the same time, and made the count less sensitive to odd sizes;
// three saved one more iteration and no time.
constexpr int kSweeps = 2;

// The coarsest level is at most this many cells along every axis, small enough for a direct solve.
constexpr int kCoarsestSize = 4;

uint8_t coarseKind(uint8_t orKinds)
{
    if (orKinds & kDirichletBit) return kDirichletBit;
    if (orKinds & kUnknownBit) return kUnknownBit;
    return kSolidBit;
}

}  // namespace

// --- BandCholesky --------------------------------------------------------------------------------

void BandCholesky::factor(const StencilGrid& g)
{
    mN = int(g.count());
    mBand = std::min(mN - 1, g.nx * g.ny);
    const int w = mBand + 1;
    mL.assign(size_t(mN) * size_t(w), 0.0);
    mY.assign(size_t(mN), 0.0);
    const int nx = g.nx, ny = g.ny, nxy = g.nx * g.ny;
    auto entry = [&](int i, int j) -> double {  // A(i, j) for j <= i
        const uint8_t ti = g.type[size_t(i)];
        if (i == j) {
            const double extra = g.extraDiagonal ? double(g.extraDiagonal[size_t(i)]) : 0.0;
            return (ti & kUnknownBit) ? double(diagonalOf(ti)) + extra : 1.0;
        }
        const uint8_t tj = g.type[size_t(j)];
        if (!(ti & kUnknownBit) || !(tj & kUnknownBit)) return 0.0;
        const int d = i - j;
        const bool neighbour =
            (d == 1 && i % nx != 0) || (d == nx && (i / nx) % ny != 0) || d == nxy;
        return neighbour ? -1.0 : 0.0;
    };
    auto L = [&](int i, int j) -> double& { return mL[size_t(i) * size_t(w) + size_t(i - j)]; };
    for (int i = 0; i < mN; ++i) {
        const int j0 = std::max(0, i - mBand);
        for (int j = j0; j <= i; ++j) {
            double s = entry(i, j);
            for (int k = std::max(j0, j - mBand); k < j; ++k) s -= L(i, k) * L(j, k);
            if (j < i) {
                const double ljj = L(j, j);
                L(i, j) = ljj > 0.0 ? s / ljj : 0.0;
            } else {
                const double aii = entry(i, i);
                L(i, i) = (aii > 0.0 && s > 1e-10 * aii) ? std::sqrt(s) : 0.0;
            }
        }
    }
}

void BandCholesky::solve(const float* b, float* x)
{
    const int w = mBand + 1;
    auto L = [&](int i, int j) { return mL[size_t(i) * size_t(w) + size_t(i - j)]; };
    for (int i = 0; i < mN; ++i) {
        double s = double(b[i]);
        for (int k = std::max(0, i - mBand); k < i; ++k) s -= L(i, k) * mY[size_t(k)];
        const double lii = L(i, i);
        mY[size_t(i)] = lii > 0.0 ? s / lii : 0.0;
    }
    for (int i = mN - 1; i >= 0; --i) {
        double s = mY[size_t(i)];
        for (int k = i + 1; k <= std::min(mN - 1, i + mBand); ++k) s -= L(k, i) * mY[size_t(k)];
        const double lii = L(i, i);
        mY[size_t(i)] = lii > 0.0 ? s / lii : 0.0;
    }
    for (int i = 0; i < mN; ++i) x[i] = float(mY[size_t(i)]);
}

// --- transfers -----------------------------------------------------------------------------------

void MultigridPreconditioner::AxisTransfer::build(int nFine, int nCoarse, int off,
                                                  bool lowDirichlet, bool highDirichlet)
{
    offset = off;
    c0.assign(size_t(nFine), 0);
    c1.assign(size_t(nFine), 0);
    w0.assign(size_t(nFine), 0.f);
    w1.assign(size_t(nFine), 0.f);
    if (nFine == 1) {
        // An axis one cell thick is not coarsened: the transfer is the identity.
        w0[0] = 1.f;
    } else {
        for (int i = 0; i < nFine; ++i) {
            // Cell-centred linear interpolation: a fine cell lies a quarter of a coarse cell from
            // its parent's centre, towards the neighbour on its side.
            const int parent = (i + off) >> 1;
            int other = ((i + off) & 1) ? parent + 1 : parent - 1;
            float wp = 0.75f, wo = 0.25f;
            if (other < 0 || other >= nCoarse) {
                // Beyond the domain: a Neumann face extends the parent's value (zero gradient), a
                // Dirichlet face reads the ghost's zero.
                const bool dirichlet = other < 0 ? lowDirichlet : highDirichlet;
                other = parent;
                wp = dirichlet ? 0.75f : 1.f;
                wo = 0.f;
            }
            c0[size_t(i)] = parent;
            c1[size_t(i)] = other;
            w0[size_t(i)] = wp;
            w1[size_t(i)] = wo;
        }
    }
    rf.assign(size_t(nCoarse), {0, 0, 0, 0});
    rw.assign(size_t(nCoarse), {0.f, 0.f, 0.f, 0.f});
    std::vector<int> used(size_t(nCoarse), 0);
    auto add = [&](int coarse, int fine, float weight) {
        if (weight == 0.f) return;
        int& u = used[size_t(coarse)];
        assert(u < 4);
        rf[size_t(coarse)][size_t(u)] = fine;
        rw[size_t(coarse)][size_t(u)] = weight;
        ++u;
    };
    for (int i = 0; i < nFine; ++i) {
        add(c0[size_t(i)], i, w0[size_t(i)]);
        add(c1[size_t(i)], i, w1[size_t(i)]);
    }
}

void MultigridPreconditioner::build(const StencilGrid& fine)
{
    // Level sizes first, so the level vector never reallocates under a pointer into it.
    std::vector<std::array<int, 3>> sizes;
    for (std::array<int, 3> n{fine.nx, fine.ny, fine.nz};
         std::max({n[0], n[1], n[2]}) > kCoarsestSize;) {
        for (int& a : n) a = (a + 1) / 2;
        sizes.push_back(n);
    }
    mLevels.resize(sizes.size());

    // An odd axis pads one side by a cell of the level being coarsened; the side is the one
    // padded less so far (in fine cells), which keeps every coarse domain within about a coarse
    // cell of the true one on both sides. One side taking all the padding costs iterations.
    std::array<std::array<int, 2>, 3> pad{};  // [axis][low, high], fine cells
    const StencilGrid* above = &fine;
    for (size_t l = 0; l < sizes.size(); ++l) {
        Level& level = mLevels[l];
        StencilGrid& g = level.grid;
        const int cx = sizes[l][0], cy = sizes[l][1], cz = sizes[l][2];
        if (g.nx != cx || g.ny != cy || g.nz != cz) {
            g.resize(cx, cy, cz);
            level.b.assign(g.count(), 0.f);
            level.x.assign(g.count(), 0.f);
            level.res.assign(g.count(), 0.f);
        }
        level.rowsDown.assign(size_t(cz) * size_t(above->nx), 0.f);
        level.rowsUp.assign(size_t(above->nz) * size_t(cx), 0.f);
        g.openFace = fine.openFace;
        const std::array<int, 3> nFine{above->nx, above->ny, above->nz};
        std::array<int, 3> off{};
        for (int a = 0; a < 3; ++a) {
            if (nFine[size_t(a)] % 2 == 0 || nFine[size_t(a)] == 1) continue;
            auto& p = pad[size_t(a)];
            off[size_t(a)] = p[0] < p[1] ? 1 : 0;
            p[size_t(1 - off[size_t(a)])] += 1 << l;
        }
        level.tx.build(above->nx, cx, off[0], g.openFace[0], g.openFace[1]);
        level.ty.build(above->ny, cy, off[1], g.openFace[2], g.openFace[3]);
        level.tz.build(above->nz, cz, off[2], g.openFace[4], g.openFace[5]);
        // The coarse residual equation scaled like the fine one: A_2h = (2h)^-2 L_2h and
        // restriction by averaging (P^T over the children's count) give L_2h e = 4 / 8 P^T r~ in
        // 3D; an axis that is not coarsened doubles it.
        level.restrictScale = 0.5f * (above->nx == 1 ? 2.f : 1.f) * (above->ny == 1 ? 2.f : 1.f) *
                              (above->nz == 1 ? 2.f : 1.f);

        const StencilGrid& f = *above;
        parallelFor(cz, [&](int K) {
            for (int J = 0; J < cy; ++J)
                for (int I = 0; I < cx; ++I) {
                    uint8_t kinds = 0;
                    for (int c = 0; c < 2; ++c)
                        for (int b = 0; b < 2; ++b)
                            for (int a = 0; a < 2; ++a) {
                                const int i = 2 * I + a - off[0], j = 2 * J + b - off[1],
                                          k = 2 * K + c - off[2];
                                if (i < 0 || j < 0 || k < 0) continue;
                                if (i < f.nx && j < f.ny && k < f.nz)
                                    kinds |= f.type[f.rowOffset(j, k) + size_t(i)];
                            }
                    g.type[g.rowOffset(J, K) + size_t(I)] = coarseKind(kinds);
                }
        });
        g.computeDiagonals();
        above = &g;
    }
    mCoarsest.factor(*above);
}

void MultigridPreconditioner::restrictResidual(const StencilGrid& fine, const float* res,
                                               Level* coarse)
{
    const StencilGrid& g = coarse->grid;
    const AxisTransfer &tx = coarse->tx, &ty = coarse->ty, &tz = coarse->tz;
    const float scale = coarse->restrictScale;
    const int nx = fine.nx, cx = g.nx;
    parallelFor(g.nz, [&](int K) {
        float* tmp = coarse->rowsDown.data() + size_t(K) * size_t(nx);
        for (int J = 0; J < g.ny; ++J) {
            // First the y and z weights, over up to 4 x 4 fine rows, into one fine-length row...
            std::fill(tmp, tmp + nx, 0.f);
            for (int az = 0; az < 4; ++az) {
                const float wz = tz.rw[size_t(K)][size_t(az)];
                if (wz == 0.f) continue;
                const int fk = tz.rf[size_t(K)][size_t(az)];
                for (int ay = 0; ay < 4; ++ay) {
                    const float wy = ty.rw[size_t(J)][size_t(ay)];
                    if (wy == 0.f) continue;
                    const float w = scale * wz * wy;
                    const float* f = res + fine.rowOffset(ty.rf[size_t(J)][size_t(ay)], fk);
                    for (int i = 0; i < nx; ++i) tmp[i] += w * f[i];
                }
            }
            // ... then the x weights: 1/4, 3/4, 3/4, 1/4 inside, the tables at the two ends.
            const size_t off = g.rowOffset(J, K);
            float* out = coarse->b.data() + off;
            auto fromTable = [&](int I) {
                const auto& ix = tx.rf[size_t(I)];
                const auto& iw = tx.rw[size_t(I)];
                return (iw[0] * tmp[ix[0]] + iw[1] * tmp[ix[1]]) +
                       (iw[2] * tmp[ix[2]] + iw[3] * tmp[ix[3]]);
            };
            out[0] = fromTable(0);
            for (int I = 1; I < cx - 1; ++I) {
                const int c = 2 * I - tx.offset;  // the first child of coarse I
                out[I] = 0.25f * (tmp[c - 1] + tmp[c + 2]) + 0.75f * (tmp[c] + tmp[c + 1]);
            }
            if (cx > 1) out[cx - 1] = fromTable(cx - 1);
            const uint8_t* t = g.type.data() + off;
            for (int I = 0; I < cx; ++I) out[I] *= unknownMask(t[I]);
        }
    });
}

void MultigridPreconditioner::prolongAdd(Level* coarse, const StencilGrid& fine, float* x)
{
    const StencilGrid& g = coarse->grid;
    const AxisTransfer &tx = coarse->tx, &ty = coarse->ty, &tz = coarse->tz;
    const int nx = fine.nx, cx = g.nx;
    parallelFor(fine.nz, [&](int k) {
        float* tmp = coarse->rowsUp.data() + size_t(k) * size_t(cx);
        for (int j = 0; j < fine.ny; ++j) {
            // First the y and z weights, over 2 x 2 coarse rows, into one coarse-length row...
            std::fill(tmp, tmp + cx, 0.f);
            for (int az = 0; az < 2; ++az) {
                const float wz = az ? tz.w1[size_t(k)] : tz.w0[size_t(k)];
                if (wz == 0.f) continue;
                const int K = az ? tz.c1[size_t(k)] : tz.c0[size_t(k)];
                for (int ay = 0; ay < 2; ++ay) {
                    const float wy = ay ? ty.w1[size_t(j)] : ty.w0[size_t(j)];
                    if (wy == 0.f) continue;
                    const int J = ay ? ty.c1[size_t(j)] : ty.c0[size_t(j)];
                    const float w = wz * wy;
                    const float* c = coarse->x.data() + g.rowOffset(J, K);
                    for (int I = 0; I < cx; ++I) tmp[I] += w * c[I];
                }
            }
            // ... then along x: 3/4 of the parent and 1/4 of the neighbour on the fine cell's
            // side inside, the tables at the two ends. Cells without an unknown stay 0.
            const size_t off = fine.rowOffset(j, k);
            float* f = x + off;
            const uint8_t* t = fine.type.data() + off;
            auto viaTable = [&](int i) {
                f[i] += unknownMask(t[i]) * (tx.w0[size_t(i)] * tmp[tx.c0[size_t(i)]] +
                                             tx.w1[size_t(i)] * tmp[tx.c1[size_t(i)]]);
            };
            // Inside, coarse I gives its children lo = 2 I - offset and lo + 1 3/4 of itself and
            // 1/4 of the coarse neighbour on their side; the ends (and tiny rows) use the tables.
            const int o = tx.offset;
            const int first = std::min(2 - o, nx);            // lo of I = 1
            const int pairs = std::max(0, (nx - 3 + o) / 2);  // I = 1 .. pairs: lo + 1 <= nx - 2
            for (int i = 0; i < first; ++i) viaTable(i);
            for (int I = 1; I <= pairs; ++I) {
                const int lo = 2 * I - o;
                const float c = 0.75f * tmp[I];
                f[lo] += unknownMask(t[lo]) * (c + 0.25f * tmp[I - 1]);
                f[lo + 1] += unknownMask(t[lo + 1]) * (c + 0.25f * tmp[I + 1]);
            }
            for (int i = std::max(first, first + 2 * pairs); i < nx; ++i) viaTable(i);
        }
    });
}

// --- the cycle -----------------------------------------------------------------------------------

double MultigridPreconditioner::apply(const StencilGrid& fine, const float* r, float* z,
                                      float* scratch)
{
    const size_t levels = mLevels.size();
    if (levels == 0) {
        mCoarsest.solve(r, z);
        return mReducer.sum(fine.nz, [&](int k) {
            const size_t b = size_t(k) * fine.sliceSize();
            return rowDot(r + b, z + b, int(fine.sliceSize()));
        });
    }
    auto gridAt = [&](size_t l) -> const StencilGrid& {
        return l == 0 ? fine : mLevels[l - 1].grid;
    };
    auto bAt = [&](size_t l) -> const float* { return l == 0 ? r : mLevels[l - 1].b.data(); };
    auto xAt = [&](size_t l) -> float* { return l == 0 ? z : mLevels[l - 1].x.data(); };
    auto resAt = [&](size_t l) -> float* { return l == 0 ? scratch : mLevels[l - 1].res.data(); };

    for (size_t l = 0; l < levels; ++l) {
        const StencilGrid& g = gridAt(l);
        smoothFromZero(g, bAt(l), xAt(l), &mReducer);
        for (int s = 1; s < kSweeps; ++s) smoothPair(g, bAt(l), xAt(l), 0, &mReducer, false);
        residual(g, bAt(l), xAt(l), resAt(l));
        restrictResidual(g, resAt(l), &mLevels[l]);
    }
    mCoarsest.solve(mLevels[levels - 1].b.data(), mLevels[levels - 1].x.data());
    double rz = 0.0;
    for (size_t l = levels; l-- > 0;) {
        const StencilGrid& g = gridAt(l);
        prolongAdd(&mLevels[l], g, xAt(l));
        for (int s = 0; s < kSweeps; ++s) {
            const bool last = l == 0 && s + 1 == kSweeps;
            rz = smoothPair(g, bAt(l), xAt(l), 1, &mReducer, last);
        }
    }
    return rz;
}

}  // namespace stoke
