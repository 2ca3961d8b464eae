// Matrix-free 7-point Poisson stencils on voxelised cell grids, shared by the pressure projection
// and its two preconditioners (Bridson, "Fluid Simulation for Computer Graphics", 2nd ed., ch. 5;
// the cell kinds and their coarsening follow McAdams, Sifakis and Teran 2010, "A parallel
// multigrid Poisson solver for fluids simulation on large grids").
//
// The system is the pressure Poisson equation scaled by dx^2: the row of a fluid cell has -1 for
// each fluid neighbour and, on the diagonal, the number of its faces that are not Neumann (a fluid
// or empty neighbour, or an open domain face). Every vector is zero outside the fluid cells, so a
// stencil sums all six neighbours and reads a row of zeros beyond the domain: a Neumann face drops
// out through the diagonal alone, a Dirichlet face (p = 0 in the ghost or empty cell) through the
// zero it reads. One byte a cell holds the kind and the diagonal, so no stencil tests a neighbour.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "solver/core/parallel.h"

namespace stoke::poisson {

// Cell byte: bits 0-2 the diagonal (0 for cells without an unknown), then the kind.
constexpr uint8_t kDiagonalBits = 7;
constexpr uint8_t kUnknownBit = 8;     // a fluid cell: it carries a pressure unknown
constexpr uint8_t kDirichletBit = 16;  // an empty (air) cell: p = 0 there
constexpr uint8_t kSolidBit = 32;      // a solid cell: its faces are Neumann
constexpr uint8_t kKindBits = kUnknownBit | kDirichletBit | kSolidBit;

inline float unknownMask(uint8_t t) { return float((t >> 3) & 1); }
inline float diagonalOf(uint8_t t) { return float(t & kDiagonalBits); }

struct StencilGrid {
    int nx = 0, ny = 0, nz = 0;
    std::array<bool, 6> openFace{};  // domain faces x-, x+, y-, y+, z-, z+ with p = 0 beyond
    std::vector<uint8_t> type;
    std::vector<float> zeroF;  // one row of zeros: what a stencil reads beyond the domain
    std::vector<double> zeroD;
    std::vector<uint8_t> zeroT;
    std::vector<uint8_t> dirichletRow;  // what computeDiagonals reads beyond an open face
    // Optional, one float a cell: added to the diagonal of the cells with an unknown (the liquid's
    // ghost-fluid terms, solver/step/ghost_fluid.h). Null for the gas and for coarse levels.
    const float* extraDiagonal = nullptr;

    // The row (j, k) of extraDiagonal, or of zeros without one.
    const float* extraRow(int j, int k) const
    {
        return extraDiagonal ? extraDiagonal + rowOffset(j, k) : zeroF.data();
    }

    void resize(int x, int y, int z)
    {
        nx = x;
        ny = y;
        nz = z;
        type.assign(size_t(x) * size_t(y) * size_t(z), 0);
        zeroF.assign(size_t(x), 0.f);
        zeroD.assign(size_t(x), 0.0);
        zeroT.assign(size_t(x), 0);
    }
    size_t count() const { return type.size(); }
    size_t sliceSize() const { return size_t(nx) * size_t(ny); }
    size_t rowOffset(int j, int k) const
    {
        return size_t(nx) * (size_t(j) + size_t(ny) * size_t(k));
    }

    // Sets the diagonal bits of every cell from the kind bits and openFace. A slice reads its
    // neighbour slices' bytes, so even and odd slices go in turn: no byte is read while written.
    void computeDiagonals()
    {
        constexpr uint8_t kOpen = kUnknownBit | kDirichletBit;
        // Beyond an open domain face lies, in effect, a row of Dirichlet cells.
        dirichletRow.assign(size_t(nx), kDirichletBit);
        auto beyond = [&](int face) {
            return openFace[size_t(face)] ? dirichletRow.data() : zeroT.data();
        };
        auto isOpen = [](uint8_t t) { return uint8_t((t & kOpen) != 0); };
        auto slice = [&](int k) {
            for (int j = 0; j < ny; ++j) {
                uint8_t* t = type.data() + rowOffset(j, k);
                const uint8_t* ym = j > 0 ? t - nx : beyond(2);
                const uint8_t* yp = j + 1 < ny ? t + nx : beyond(3);
                const uint8_t* zm = k > 0 ? t - sliceSize() : beyond(4);
                const uint8_t* zp = k + 1 < nz ? t + sliceSize() : beyond(5);
                auto cell = [&](int i, uint8_t xm, uint8_t xp) {
                    const uint8_t n = uint8_t(xm + xp + isOpen(ym[i]) + isOpen(yp[i]) +
                                              isOpen(zm[i]) + isOpen(zp[i]));
                    return uint8_t((t[i] & kKindBits) | (n * ((t[i] >> 3) & 1)));
                };
                // In chunks through a buffer, so the loop reads no byte it writes and vectorises.
                constexpr int kChunk = 256;
                uint8_t d[kChunk];
                for (int i0 = 0; i0 < nx; i0 += kChunk) {
                    const int i1 = std::min(nx, i0 + kChunk);
                    const int b = std::max(i0, 1), e = std::min(i1, nx - 1);
                    for (int i = b; i < e; ++i)
                        d[i - i0] = cell(i, isOpen(t[i - 1]), isOpen(t[i + 1]));
                    if (i0 == 0)
                        d[0] = cell(0, openFace[0], nx > 1 ? isOpen(t[1]) : uint8_t(openFace[1]));
                    if (i1 == nx && nx > 1)
                        d[nx - 1 - i0] = cell(nx - 1, isOpen(t[nx - 2]), openFace[1]);
                    std::copy(d, d + (i1 - i0), t + i0);
                }
            }
        };
        for (int parity = 0; parity < 2; ++parity)
            parallelFor((nz + 1 - parity) / 2, [&](int h) { slice(2 * h + parity); });
    }
};

// A row of a grid array with its four neighbouring rows; rows beyond the domain read zeros.
template <typename T>
struct RowView {
    const T* c;
    const T* ym;
    const T* yp;
    const T* zm;
    const T* zp;

    T verticalSum(int i) const { return (ym[i] + yp[i]) + (zm[i] + zp[i]); }
    T neighbourSum(int i, int nx) const
    {
        T s = verticalSum(i);
        if (i > 0) s += c[i - 1];
        if (i + 1 < nx) s += c[i + 1];
        return s;
    }
};

template <typename T>
RowView<T> rowView(const StencilGrid& g, const T* a, const T* zeros, int j, int k)
{
    const T* c = a + g.rowOffset(j, k);
    const size_t sx = size_t(g.nx), sxy = g.sliceSize();
    return {c, j > 0 ? c - sx : zeros, j + 1 < g.ny ? c + sx : zeros, k > 0 ? c - sxy : zeros,
            k + 1 < g.nz ? c + sxy : zeros};
}

// Per-slice partial sums added in slice order: the same bytes for any thread count. The buffer is
// kept, so a reduction allocates nothing once it has grown.
class SliceReducer {
public:
    template <int N, typename Body>
    std::array<double, N> sums(int n, const Body& body)
    {
        if (mPartial.size() < size_t(n) * N) mPartial.resize(size_t(n) * N);
        parallelFor(n, [&](int k) {
            const std::array<double, N> s = body(k);
            for (int c = 0; c < N; ++c) mPartial[size_t(k) * N + c] = s[c];
        });
        std::array<double, N> total{};
        for (int k = 0; k < n; ++k)
            for (int c = 0; c < N; ++c) total[c] += mPartial[size_t(k) * N + c];
        return total;
    }
    template <typename Body>
    double sum(int n, const Body& body)
    {
        return sums<1>(n, [&](int k) { return std::array<double, 1>{body(k)}; })[0];
    }

private:
    std::vector<double> mPartial;
};

// a . b over n samples in double, with four partial sums so the additions do not wait on each
// other; the order is fixed, so the result is too.
template <typename A, typename B>
double rowDot(const A* a, const B* b, int n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    int i = 0;
    for (; i + 4 <= n; i += 4) {
        s0 += double(a[i]) * double(b[i]);
        s1 += double(a[i + 1]) * double(b[i + 1]);
        s2 += double(a[i + 2]) * double(b[i + 2]);
        s3 += double(a[i + 3]) * double(b[i + 3]);
    }
    for (; i < n; ++i) s0 += double(a[i]) * double(b[i]);
    return (s0 + s1) + (s2 + s3);
}

// out = A x. With dot, returns x . out.
inline double applyStencil(const StencilGrid& g, const float* x, float* out, SliceReducer* dot)
{
    auto slice = [&](int k) {
        double s = 0.0;
        for (int j = 0; j < g.ny; ++j) {
            const size_t off = g.rowOffset(j, k);
            const uint8_t* t = g.type.data() + off;
            const RowView<float> v = rowView(g, x, g.zeroF.data(), j, k);
            float* o = out + off;
            const int nx = g.nx;
            o[0] = unknownMask(t[0]) * (diagonalOf(t[0]) * v.c[0] - v.neighbourSum(0, nx));
            for (int i = 1; i < nx - 1; ++i) {
                const float n = v.verticalSum(i) + (v.c[i - 1] + v.c[i + 1]);
                o[i] = unknownMask(t[i]) * (diagonalOf(t[i]) * v.c[i] - n);
            }
            if (nx > 1) {
                const int i = nx - 1;
                o[i] = unknownMask(t[i]) * (diagonalOf(t[i]) * v.c[i] - v.neighbourSum(i, nx));
            }
            if (g.extraDiagonal) {
                const float* e = g.extraRow(j, k);
                for (int i = 0; i < nx; ++i) o[i] += unknownMask(t[i]) * e[i] * v.c[i];
            }
            if (dot) s += rowDot(v.c, o, nx);
        }
        return s;
    };
    if (dot) return dot->sum(g.nz, slice);
    parallelFor(g.nz, [&](int k) { slice(k); });
    return 0.0;
}

// res = b - A x.
inline void residual(const StencilGrid& g, const float* b, const float* x, float* res)
{
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j) {
            const size_t off = g.rowOffset(j, k);
            const uint8_t* t = g.type.data() + off;
            const RowView<float> v = rowView(g, x, g.zeroF.data(), j, k);
            const float* bb = b + off;
            float* o = res + off;
            const int nx = g.nx;
            o[0] = unknownMask(t[0]) * (bb[0] - diagonalOf(t[0]) * v.c[0] + v.neighbourSum(0, nx));
            for (int i = 1; i < nx - 1; ++i) {
                const float n = v.verticalSum(i) + (v.c[i - 1] + v.c[i + 1]);
                o[i] = unknownMask(t[i]) * (bb[i] - diagonalOf(t[i]) * v.c[i] + n);
            }
            if (nx > 1) {
                const int i = nx - 1;
                o[i] = unknownMask(t[i]) *
                       (bb[i] - diagonalOf(t[i]) * v.c[i] + v.neighbourSum(i, nx));
            }
            if (g.extraDiagonal) {
                const float* e = g.extraRow(j, k);
                for (int i = 0; i < nx; ++i) o[i] -= unknownMask(t[i]) * e[i] * v.c[i];
            }
        }
    });
}

// 1 / diagonal, 0 where the diagonal is 0 (no unknown, or an isolated cell whose row is zero),
// without a branch or a table, so that the loops using it vectorise.
inline float inverseDiagonal(uint8_t t)
{
    const float d = diagonalOf(t);
    const float some = float((t & kDiagonalBits) != 0);
    return some / (d + (1.f - some));
}

// 1 / (diagonal + extra) for a cell with an unknown, 0 for one without.
inline float inverseDiagonal(uint8_t t, float extra)
{
    return (t & kDiagonalBits) ? 1.f / (diagonalOf(t) + extra) : 0.f;
}

// 1 / diagonal by table, for scalar loops.
constexpr float kInverseDiagonal[8] = {0.f,       1.f,       1.f / 2.f, 1.f / 3.f,
                                       1.f / 4.f, 1.f / 5.f, 1.f / 6.f, 0.f};

// One Gauss-Seidel half-sweep on slice k over the cells of one colour (red: i + j + k even): each
// reads only cells of the other colour. Returns b . x over the slice afterwards when dot is set.
// (A stride-2 scalar loop measured faster than forming every cell vectorised and keeping half:
// an AVX2 row into a buffer with the colour's half copied back made the 128^3 MGPCG solve 11%
// slower, 289 ms against 260 in stage_bench's BM_PressureProject.)
inline double smoothSlice(const StencilGrid& g, const float* b, float* x, int colour, int k,
                          bool dot)
{
    double s = 0.0;
    const int nx = g.nx;
    for (int j = 0; j < g.ny; ++j) {
        const size_t off = g.rowOffset(j, k);
        const uint8_t* t = g.type.data() + off;
        const RowView<float> v = rowView(g, x, g.zeroF.data(), j, k);
        const float* bb = b + off;
        float* o = x + off;
        int i = (colour + j + k) & 1;
        if (g.extraDiagonal) {  // the ghost-fluid diagonal: no table, and no pairs to vectorise
            const float* e = g.extraRow(j, k);
            for (; i < nx; i += 2)
                o[i] = inverseDiagonal(t[i], e[i]) * (bb[i] + v.neighbourSum(i, nx));
            if (dot) s += rowDot(bb, o, nx);
            continue;
        }
        if (i == 0) {
            o[0] = kInverseDiagonal[t[0] & kDiagonalBits] * (bb[0] + v.neighbourSum(0, nx));
            i = 2;
        }
        for (; i < nx - 1; i += 2)
            o[i] = kInverseDiagonal[t[i] & kDiagonalBits] *
                   (bb[i] + (v.verticalSum(i) + (o[i - 1] + o[i + 1])));
        if (i == nx - 1)
            o[i] = kInverseDiagonal[t[i] & kDiagonalBits] * (bb[i] + v.neighbourSum(i, nx));
        if (dot) s += rowDot(bb, o, nx);
    }
    return s;
}

// x = b / diag on slice k: the red half-sweep from x = 0, written on every cell (the black
// half-sweep that follows overwrites the black ones).
inline void scaleSlice(const StencilGrid& g, const float* b, float* x, int k)
{
    const size_t nxy = g.sliceSize();
    const uint8_t* t = g.type.data() + size_t(k) * nxy;
    const float* bb = b + size_t(k) * nxy;
    float* o = x + size_t(k) * nxy;
    if (g.extraDiagonal) {
        const float* e = g.extraDiagonal + size_t(k) * nxy;
        for (size_t n = 0; n < nxy; ++n) o[n] = bb[n] * inverseDiagonal(t[n], e[n]);
        return;
    }
    for (size_t n = 0; n < nxy; ++n) o[n] = bb[n] * inverseDiagonal(t[n]);
}

// Runs first(k) on every slice and then second(k) on every slice, where second(k) reads what
// first wrote on slices k - 1 .. k + 1 and first(k) reads what second writes only there too (two
// half-sweeps of opposite colours). Instead of two passes over the grid, each fixed chunk of
// slices runs first one slice ahead of second while those slices are in cache; the chunks' end
// slices get first beforehand, so no chunk reads a slice another is writing. The values are those
// of the two plain passes, whatever the thread count. second(k) returns a double; the sum over
// the slices, in slice order, is returned.
template <typename First, typename Second>
double pipelinedPair(int nz, SliceReducer* reducer, const First& first, const Second& second)
{
    constexpr int kChunk = 8;
    const int chunks = (nz + kChunk - 1) / kChunk;
    parallelFor(chunks, [&](int c) {
        const int k0 = c * kChunk, k1 = std::min(nz, k0 + kChunk);
        first(k0);
        if (k1 - 1 > k0) first(k1 - 1);
    });
    return reducer->sum(chunks, [&](int c) {
        const int k0 = c * kChunk, k1 = std::min(nz, k0 + kChunk);
        double s = 0.0;
        for (int k = k0; k < k1; ++k) {
            if (k + 1 < k1 - 1) first(k + 1);
            s += second(k);
        }
        return s;
    });
}

// A red and a black half-sweep; with dot, returns b . x afterwards.
inline double smoothPair(const StencilGrid& g, const float* b, float* x, int firstColour,
                         SliceReducer* reducer, bool dot)
{
    return pipelinedPair(
        g.nz, reducer, [&](int k) { smoothSlice(g, b, x, firstColour, k, false); },
        [&](int k) { return smoothSlice(g, b, x, 1 - firstColour, k, dot); });
}

// The red then black half-sweeps from x = 0.
inline void smoothFromZero(const StencilGrid& g, const float* b, float* x, SliceReducer* reducer)
{
    pipelinedPair(
        g.nz, reducer, [&](int k) { scaleSlice(g, b, x, k); },
        [&](int k) { return smoothSlice(g, b, x, 1, k, false); });
}

}  // namespace stoke::poisson
