#include "solver/step/tiled_poisson.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "solver/core/cell_flags.h"
#include "solver/core/parallel.h"
#include "solver/step/sparse_projection.h"

namespace stoke {
namespace {

using Level = TiledPoisson::Level;

constexpr int kCoarsestSweeps = 30;  // symmetric sweeps on the coarsest level (at most one tile a side)

// body(n, i, j, k, window) for every sample of the level's stored tiles inside its lattice.
template <typename Body>
void forEachCell(const Level& L, const Body& body)
{
    const TileIndex& x = L.index;
    forEachTile(x, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const auto& c = x.coords(slot);
        const TileWindow w(x, c[0], c[1], c[2]);
        const size_t base = slot * x.valuesPerTile();
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i) body(base + x.offsetInTile(i, j, k), i, j, k, w);
    });
}

// body(n) for n in [0, count), in parallel chunks (each n once).
template <typename Body>
void forEachSample(size_t count, const Body& body)
{
    constexpr size_t kChunk = 16384;
    parallelFor(int((count + kChunk - 1) / kChunk), [&](int c) {
        for (size_t n = size_t(c) * kChunk, e = std::min(count, n + kChunk); n < e; ++n) body(n);
    });
}

// The pool offsets of a tile's six face neighbours (x-, x+, y-, y+, z-, z+), or -1 where the
// neighbour is not stored or lies beyond the lattice. Every vector is 0 outside the unknowns (the
// samples of a partial tile beyond the lattice included), so a stencil may sum all six neighbours
// without asking where the domain ends.
struct TileNeighbours {
    ptrdiff_t base[6];
    TileNeighbours(const TileIndex& x, const std::array<int, 3>& t)
    {
        for (int f = 0; f < 6; ++f) {
            int c[3] = {t[0], t[1], t[2]};
            c[f / 2] += f % 2 ? 1 : -1;
            const bool in = c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < x.tiles(0) && c[1] < x.tiles(1) &&
                            c[2] < x.tiles(2);
            const int32_t s = in ? x.slot(c[0], c[1], c[2]) : -1;
            base[f] = s < 0 ? -1 : ptrdiff_t(s) * ptrdiff_t(x.valuesPerTile());
        }
    }
};

// body(n, i, j, k, neighbourSum) for every sample of the level's stored tiles inside its lattice;
// neighbourSum(v) sums v over the sample's six neighbours (0 where not stored).
template <typename Body>
void forEachStencil(const Level& L, const Body& body)
{
    const TileIndex& x = L.index;
    const int T = x.tile(), sh = x.shift();
    const ptrdiff_t sy = T, sz = ptrdiff_t(T) * T;
    forEachTile(x, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        const TileNeighbours nb(x, x.coords(slot));
        const ptrdiff_t base = ptrdiff_t(slot) << (3 * sh);
        for (int lk = 0; lk < nk; ++lk)
            for (int lj = 0; lj < nj; ++lj)
                for (int li = 0; li < ni; ++li) {
                    const ptrdiff_t o = li + sy * lj + sz * lk, n = base + o;
                    auto sum = [&](const float* v) {
                        float s = 0.f;
                        s += li > 0 ? v[n - 1] : (nb.base[0] >= 0 ? v[nb.base[0] + o + (T - 1)] : 0.f);
                        s += li < T - 1 ? v[n + 1] : (nb.base[1] >= 0 ? v[nb.base[1] + o - (T - 1)] : 0.f);
                        s += lj > 0 ? v[n - sy] : (nb.base[2] >= 0 ? v[nb.base[2] + o + sy * (T - 1)] : 0.f);
                        s += lj < T - 1 ? v[n + sy] : (nb.base[3] >= 0 ? v[nb.base[3] + o - sy * (T - 1)] : 0.f);
                        s += lk > 0 ? v[n - sz] : (nb.base[4] >= 0 ? v[nb.base[4] + o + sz * (T - 1)] : 0.f);
                        s += lk < T - 1 ? v[n + sz] : (nb.base[5] >= 0 ? v[nb.base[5] + o - sz * (T - 1)] : 0.f);
                        return s;
                    };
                    body(size_t(n), i0 + li, j0 + lj, k0 + lk, sum);
                }
    });
}

// out = A v over the level's unknowns (0 elsewhere); returns v . out.
double applyA(const Level& L, const float* v, float* out)
{
    const size_t per = L.index.valuesPerTile();
    std::vector<double> partial(L.index.slotCount(), 0.0);
    forEachStencil(L, [&](size_t n, int, int, int, const auto& sum) {
        if (L.kind[n] != TiledPoisson::kUnknown) {
            out[n] = 0.f;
            return;
        }
        out[n] = float(L.diagonal[n]) * v[n] - sum(v);
        partial[n / per] += double(v[n]) * double(out[n]);
    });
    double s = 0.0;
    for (double p : partial) s += p;
    return s;
}

// One Gauss-Seidel half-sweep over the unknowns of one colour (i + j + k parity): each reads only
// the other colour, so the order within it does not matter. A tile starts at an even cell on every
// axis, so a row's first cell of the colour is at the parity of (colour + j + k), and the sweep
// visits every second cell only.
void smooth(Level& L, int colour)
{
    const TileIndex& x = L.index;
    const int T = x.tile(), sh = x.shift();
    const ptrdiff_t sy = T, sz = ptrdiff_t(T) * T;
    float* v = L.x.data();
    const float* b = L.b.data();
    const uint8_t* kind = L.kind.data();
    const uint8_t* diag = L.diagonal.data();
    static const float inverse[7] = {0.f, 1.f, 1.f / 2.f, 1.f / 3.f, 1.f / 4.f, 1.f / 5.f, 1.f / 6.f};
    forEachTile(x, [&](size_t slot, int, int, int, int ni, int nj, int nk) {
        const TileNeighbours nb(x, x.coords(slot));
        const ptrdiff_t base = ptrdiff_t(slot) << (3 * sh);
        for (int lk = 0; lk < nk; ++lk)
            for (int lj = 0; lj < nj; ++lj) {
                const int first = (colour + lj + lk) & 1;
                const bool yLo = lj > 0, yHi = lj < T - 1, zLo = lk > 0, zHi = lk < T - 1;
                for (int li = first; li < ni; li += 2) {
                    const ptrdiff_t o = li + sy * lj + sz * lk, n = base + o;
                    if (kind[n] != TiledPoisson::kUnknown) continue;
                    float s = 0.f;
                    s += li > 0 ? v[n - 1] : (nb.base[0] >= 0 ? v[nb.base[0] + o + (T - 1)] : 0.f);
                    s += li < T - 1 ? v[n + 1] : (nb.base[1] >= 0 ? v[nb.base[1] + o - (T - 1)] : 0.f);
                    s += yLo ? v[n - sy] : (nb.base[2] >= 0 ? v[nb.base[2] + o + sy * (T - 1)] : 0.f);
                    s += yHi ? v[n + sy] : (nb.base[3] >= 0 ? v[nb.base[3] + o - sy * (T - 1)] : 0.f);
                    s += zLo ? v[n - sz] : (nb.base[4] >= 0 ? v[nb.base[4] + o + sz * (T - 1)] : 0.f);
                    s += zHi ? v[n + sz] : (nb.base[5] >= 0 ? v[nb.base[5] + o - sz * (T - 1)] : 0.f);
                    v[n] = (b[n] + s) * inverse[diag[n]];
                }
            }
    });
}

void vcycle(std::vector<Level>& levels, size_t l)
{
    Level& L = levels[l];
    if (l + 1 == levels.size()) {
        for (int s = 0; s < kCoarsestSweeps; ++s) smooth(L, 0), smooth(L, 1);
        for (int s = 0; s < kCoarsestSweeps; ++s) smooth(L, 1), smooth(L, 0);
        return;
    }
    for (int s = 0; s < 2; ++s) smooth(L, 0), smooth(L, 1);
    // r = b - A x, restricted: a coarse unknown's b is half the sum of its children's residuals.
    applyA(L, L.x.data(), L.r.data());
    forEachSample(L.r.size(), [&](size_t n) {
        L.r[n] = L.kind[n] == TiledPoisson::kUnknown ? L.b[n] - L.r[n] : 0.f;
    });
    Level& C = levels[l + 1];
    forEachSample(C.b.size(), [&](size_t n) { C.b[n] = C.x[n] = 0.f; });
    // A fine tile's cells fall in one octant of one coarse tile (tiles start at even cells), so the
    // fine tiles add into distinct coarse cells: in parallel, each coarse cell's children in order.
    const TileIndex& fx = L.index;
    const int T = fx.tile(), half = T / 2;
    forEachTile(fx, [&](size_t slot, int, int, int, int ni, int nj, int nk) {
        const auto& t = fx.coords(slot);
        const int32_t cs = C.index.slot(t[0] / 2, t[1] / 2, t[2] / 2);
        const int qx = (t[0] & 1) * half, qy = (t[1] & 1) * half, qz = (t[2] & 1) * half;
        const float* r = L.r.data() + slot * fx.valuesPerTile();
        float* cb = C.b.data() + size_t(cs) * C.index.valuesPerTile();
        for (int lk = 0; lk < nk; ++lk)
            for (int lj = 0; lj < nj; ++lj)
                for (int li = 0; li < ni; ++li)
                    cb[C.index.offsetInTile(qx + li / 2, qy + lj / 2, qz + lk / 2)] += r[fx.offsetInTile(li, lj, lk)];
    });
    forEachSample(C.b.size(), [&](size_t n) {
        C.b[n] = C.kind[n] == TiledPoisson::kUnknown ? 0.5f * C.b[n] : 0.f;
    });
    vcycle(levels, l + 1);
    // Piecewise-constant prolongation of the coarse correction.
    forEachTile(fx, [&](size_t slot, int, int, int, int ni, int nj, int nk) {
        const auto& t = fx.coords(slot);
        const int32_t cs = C.index.slot(t[0] / 2, t[1] / 2, t[2] / 2);
        const int qx = (t[0] & 1) * half, qy = (t[1] & 1) * half, qz = (t[2] & 1) * half;
        const float* cx = C.x.data() + size_t(cs) * C.index.valuesPerTile();
        const size_t base = slot * fx.valuesPerTile();
        for (int lk = 0; lk < nk; ++lk)
            for (int lj = 0; lj < nj; ++lj)
                for (int li = 0; li < ni; ++li) {
                    const size_t n = base + fx.offsetInTile(li, lj, lk);
                    if (L.kind[n] == TiledPoisson::kUnknown)
                        L.x[n] += cx[C.index.offsetInTile(qx + li / 2, qy + lj / 2, qz + lk / 2)];
                }
    });
    for (int s = 0; s < 2; ++s) smooth(L, 1), smooth(L, 0);
}

}  // namespace

bool TiledPoisson::solvable(const GridSpec& g, const DomainBoundary& boundary, const TileIndex& cells)
{
    for (const FaceBoundary& f : boundary.faces)
        if (f.type == BoundaryType::Open) return true;
    return cells.slotCount() < cells.latticeSize();
}

void TiledPoisson::build(const GridSpec& g, const DomainBoundary& boundary, const TileIndex& cells,
                         const TiledArray<uint8_t>* flags)
{
    for (int f = 0; f < 6; ++f) mOpen[size_t(f)] = boundary.faces[size_t(f)].type == BoundaryType::Open;
    mLevels.clear();
    mLevels.emplace_back();
    {
        Level& L = mLevels.back();
        L.index = cells;
        L.cells = {g.nx, g.ny, g.nz};
        L.kind.assign(cells.slotCount() * cells.valuesPerTile(), kOutside);
        forEachCell(L, [&](size_t n, int i, int j, int k, const TileWindow&) {
            L.kind[n] = flags && isSolid(flags->at(i, j, k)) ? kSolid : kUnknown;
        });
    }
    // Coarser levels until one tile spans the lattice.
    while (std::max({mLevels.back().cells[0], mLevels.back().cells[1], mLevels.back().cells[2]}) >
           mLevels.back().index.tile()) {
        const Level& F = mLevels.back();
        Level C;
        for (int a = 0; a < 3; ++a) C.cells[size_t(a)] = (F.cells[size_t(a)] + 1) / 2;
        C.index = TileIndex(C.cells[0], C.cells[1], C.cells[2], F.index.tile());
        std::vector<uint8_t> on(C.index.latticeSize(), 0);
        for (size_t s = 0; s < F.index.slotCount(); ++s) {
            const auto& t = F.index.coords(s);
            on[C.index.latticeIndex(t[0] / 2, t[1] / 2, t[2] / 2)] = 1;
        }
        C.index.activate(on);
        C.kind.assign(C.index.slotCount() * C.index.valuesPerTile(), kOutside);
        forEachCell(C, [&](size_t n, int i, int j, int k, const TileWindow&) {
            bool empty = false, unknown = false;
            for (int c = 0; c < 2; ++c)
                for (int b = 0; b < 2; ++b)
                    for (int a = 0; a < 2; ++a) {
                        const int fi = 2 * i + a, fj = 2 * j + b, fk = 2 * k + c;
                        if (fi >= F.cells[0] || fj >= F.cells[1] || fk >= F.cells[2]) continue;
                        const int32_t slot = F.index.slotOfSample(fi, fj, fk);
                        const uint8_t kind =
                            slot < 0
                                ? uint8_t(kEmpty)
                                : F.kind[size_t(slot) * F.index.valuesPerTile() + F.index.offsetInTile(fi, fj, fk)];
                        empty = empty || kind == kEmpty;
                        unknown = unknown || kind == kUnknown;
                    }
            C.kind[n] = empty ? kEmpty : (unknown ? kUnknown : kSolid);
        });
        mLevels.push_back(std::move(C));
    }
    // Diagonals: the faces of an unknown that are not Neumann (towards an unknown or an empty
    // cell, a cell of an inactive tile, or an open domain face).
    for (Level& L : mLevels) {
        L.diagonal.assign(L.kind.size(), 0);
        L.x.assign(L.kind.size(), 0.f);
        L.b.assign(L.kind.size(), 0.f);
        L.r.assign(L.kind.size(), 0.f);
        forEachCell(L, [&](size_t n, int i, int j, int k, const TileWindow& w) {
            if (L.kind[n] != kUnknown) return;
            int d = 0;
            const int c[3] = {i, j, k};
            for (int axis = 0; axis < 3; ++axis)
                for (int side = 0; side < 2; ++side) {
                    int m[3] = {c[0], c[1], c[2]};
                    m[axis] += side ? 1 : -1;
                    if (m[axis] < 0 || m[axis] >= L.cells[size_t(axis)]) {
                        d += mOpen[size_t(2 * axis + side)] ? 1 : 0;
                        continue;
                    }
                    const ptrdiff_t q = w.at(m[0], m[1], m[2]);
                    d += (q < 0 || L.kind[size_t(q)] != kSolid) ? 1 : 0;
                }
            L.diagonal[n] = uint8_t(d);
            if (d == 0) L.kind[n] = kSolid;  // walled in on every side: no unknown
        });
    }
}

SolveStats TiledPoisson::project(const PressureSettings& settings, const GridSpec& g, const DomainBoundary& boundary,
                                 const TileIndex& cells, const TiledArray<uint8_t>* flags,
                                 const TiledMac* solidVelocity, float dt, TiledMac* vel, TiledField* pressure,
                                 const TiledField* target)
{
    if (cells.slotCount() == 0) return {};
    build(g, boundary, cells, flags);
    Level& F = mLevels.front();
    const size_t count = F.kind.size(), per = cells.valuesPerTile();
    // The prescribed faces first: solids, then the domain's walls and inflows.
    if (flags && solidVelocity) enforceTiledSolidVelocity(g, *flags, *solidVelocity, vel);
    for (int a = 0; a < 3; ++a) {
        TiledField& comp = vel->component(a);
        const TileIndex& index = comp.index();
        const int n = g.count(a);
        const bool lowSet = boundary.isPrescribed(a, false), highSet = boundary.isPrescribed(a, true);
        const float low = boundary.face(a, false).velocity[a], high = boundary.face(a, true).velocity[a];
        forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
            float* t = comp.tile(slot);
            for (int k = k0; k < k0 + nk; ++k)
                for (int j = j0; j < j0 + nj; ++j)
                    for (int i = i0; i < i0 + ni; ++i) {
                        const int c = a == 0 ? i : (a == 1 ? j : k);
                        if (c == 0 && lowSet) t[index.offsetInTile(i, j, k)] = low;
                        if (c == n && highSet) t[index.offsetInTile(i, j, k)] = high;
                    }
        });
    }
    // b = (target - div u) dx over the unknowns; x = p dt / dx, warm-started from the last pressure.
    const double toX = double(dt) / double(g.dx);
    std::vector<float> b(count, 0.f), r(count, 0.f), z(count, 0.f), d(count, 0.f), q(count, 0.f);
    std::vector<double> x(count, 0.0);
    const TiledField &u = vel->component(0), &v = vel->component(1), &w = vel->component(2);
    forEachCell(F, [&](size_t n, int i, int j, int k, const TileWindow&) {
        if (F.kind[n] != kUnknown) return;
        const double div = double(u.at(i + 1, j, k)) - u.at(i, j, k) + v.at(i, j + 1, k) - v.at(i, j, k) +
                           w.at(i, j, k + 1) - w.at(i, j, k);
        const double t = target ? double(target->values()[n]) * g.dx : 0.0;
        b[n] = float(t - div);
        x[n] = double(pressure->values()[n]) * toX;
    });
    auto dot = [&](const float* p, const float* s) {
        return deterministicSum(int(cells.slotCount()), [&](int t) {
            double sum = 0.0;
            for (size_t n = size_t(t) * per, e = n + per; n < e; ++n) sum += double(p[n]) * double(s[n]);
            return sum;
        });
    };
    std::vector<float> xf(count);
    auto residual = [&]() {
        forEachSample(count, [&](size_t n) { xf[n] = float(x[n]); });
        applyA(F, xf.data(), q.data());
        forEachSample(count, [&](size_t n) { r[n] = F.kind[n] == kUnknown ? b[n] - q[n] : 0.f; });
        return dot(r.data(), r.data());
    };
    struct System {
        TiledPoisson* self;
        std::vector<Level>* levels;
        std::vector<float>&b, &r, &z, &d, &q;
        std::vector<double>& x;
        const std::function<double(const float*, const float*)> dot;
        const std::function<double()> residual;
        std::array<double, 2> start() { return {dot(b.data(), b.data()), residual()}; }
        void resetSolution() { std::fill(x.begin(), x.end(), 0.0); }
        double trueResidual() { return residual(); }
        double precondition()
        {
            Level& L = levels->front();
            forEachSample(r.size(), [&](size_t n) { L.b[n] = r[n], L.x[n] = 0.f; });
            vcycle(*levels, 0);
            forEachSample(r.size(), [&](size_t n) { z[n] = L.x[n]; });
            return dot(r.data(), z.data());
        }
        void restartDirection() { forEachSample(d.size(), [&](size_t n) { d[n] = z[n]; }); }
        double applyOperator() { return applyA(levels->front(), d.data(), q.data()); }
        double update(double alpha)
        {
            forEachSample(x.size(), [&](size_t n) {
                x[n] += alpha * double(d[n]);
                r[n] -= float(alpha) * q[n];
            });
            return dot(r.data(), r.data());
        }
        void direction(float beta)
        {
            forEachSample(d.size(), [&](size_t n) { d[n] = z[n] + beta * d[n]; });
        }
    } system{this, &mLevels, b, r, z, d, q, x, dot, residual};
    const SolveStats stats =
        solveConjugateGradient(system, settings.tolerance, settings.maxIterations, "pressure projection");
    // u -= (x_hi - x_lo) on every stored face with an unknown beside it (Dirichlet and open sides
    // read 0); faces touching a solid or on a wall or inflow face keep their prescribed velocity;
    // a stored face beside no active cell is air at rest.
    auto xAt = [&](int i, int j, int k) -> double {
        if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) return 0.0;
        const int32_t s = cells.slotOfSample(i, j, k);
        if (s < 0) return 0.0;
        const size_t n = size_t(s) * per + cells.offsetInTile(i, j, k);
        return F.kind[n] == kUnknown ? x[n] : 0.0;
    };
    auto kindAt = [&](int i, int j, int k) -> uint8_t {
        if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) return kOutside;
        const int32_t s = cells.slotOfSample(i, j, k);
        return s < 0 ? uint8_t(kEmpty) : F.kind[size_t(s) * per + cells.offsetInTile(i, j, k)];
    };
    for (int a = 0; a < 3; ++a) {
        TiledField& comp = vel->component(a);
        const TileIndex& index = comp.index();
        const int n = g.count(a);
        const bool lowSet = boundary.isPrescribed(a, false), highSet = boundary.isPrescribed(a, true);
        forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
            float* t = comp.tile(slot);
            for (int k = k0; k < k0 + nk; ++k)
                for (int j = j0; j < j0 + nj; ++j)
                    for (int i = i0; i < i0 + ni; ++i) {
                        int lo[3] = {i, j, k};
                        lo[a] -= 1;
                        const int c = a == 0 ? i : (a == 1 ? j : k);
                        const uint8_t kl = kindAt(lo[0], lo[1], lo[2]), kh = kindAt(i, j, k);
                        float& f = t[index.offsetInTile(i, j, k)];
                        const bool beside = (kl == kUnknown || kl == kSolid) || (kh == kUnknown || kh == kSolid);
                        if (!beside) {
                            f = 0.f;
                            continue;
                        }
                        if (kl == kSolid || kh == kSolid || (c == 0 && lowSet) || (c == n && highSet)) continue;
                        if (kl != kUnknown && kh != kUnknown) continue;
                        f -= float(xAt(i, j, k) - xAt(lo[0], lo[1], lo[2]));
                    }
        });
    }
    for (size_t n = 0; n < count; ++n) pressure->values()[n] = F.kind[n] == kUnknown ? float(x[n] / toX) : 0.f;
    return stats;
}

}  // namespace stoke
