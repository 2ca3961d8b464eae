#include "solver/liquid/free_surface_pressure.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "solver/step/conjugate_gradient.h"

namespace stoke {
namespace {

constexpr double kMinTheta = 1e-3;  // a surface closer than this to a liquid cell's centre is put there
constexpr double kTau = 0.97, kSigma = 0.25;  // MIC(0) parameters (Bridson)

bool isLiquid(uint8_t f) { return isFluid(f) && !isSolid(f); }
bool isAir(uint8_t f) { return !isFluid(f) && !isSolid(f); }

}  // namespace

SolveStats projectFreeSurface(const GridSpec& g, const FlagGrid& flags, const Array3f& phi,
                              const DomainBoundary& boundary, const MacVelocity& solidVelocity,
                              const PressureSettings& settings, float dt, bool ghostFluid, MacVelocity* vel,
                              Array3f* pressure, const Array3f* target)
{
    enforceBoundaryVelocity(flags, boundary, solidVelocity, vel);
    const int n[3] = {g.nx, g.ny, g.nz};
    const size_t cells = g.cellCount();
    pressure->resize(g.nx, g.ny, g.nz, 0.f);
    const double h = g.dx;

    // theta to the neighbour across face (cell, dir): 1 for the stair-step condition.
    auto theta = [&](size_t liquid, size_t air) {
        if (!ghostFluid) return 1.0;
        const double a = phi[liquid], b = phi[air];
        if (!(a < 0.0 && b >= 0.0)) return 1.0;  // the level set disagrees with the cell kinds
        return std::max(kMinTheta, a / (a - b));
    };
    // The six neighbours; -1 beyond the domain.
    auto neighbour = [&](int i, int j, int k, int dir) -> long {
        int c[3] = {i, j, k};
        c[dir / 2] += dir % 2 ? 1 : -1;
        if (c[dir / 2] < 0 || c[dir / 2] >= n[dir / 2]) return -1;
        return long(flags.index(c[0], c[1], c[2]));
    };
    auto openFace = [&](int dir) { return boundary.faces[size_t(dir)].type == BoundaryType::Open; };

    // The matrix (scaled by h^2 / dt... as A p = h^2 / dt (target - div)): diagonal and the +x, +y,
    // +z couplings, dense over the grid (zero off the liquid).
    std::vector<double> diag(cells, 0.0), ax(cells, 0.0), ay(cells, 0.0), az(cells, 0.0), rhs(cells, 0.0);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t c = flags.index(i, j, k);
                if (!isLiquid(flags[c])) continue;
                for (int dir = 0; dir < 6; ++dir) {
                    const long m = neighbour(i, j, k, dir);
                    if (m < 0) {
                        if (openFace(dir)) diag[c] += 1.0;  // p = 0 beyond an open face
                        continue;
                    }
                    const uint8_t f = flags[size_t(m)];
                    if (isSolid(f)) continue;
                    if (isLiquid(f)) {
                        diag[c] += 1.0;
                        if (dir == 1) ax[c] = -1.0;
                        if (dir == 3) ay[c] = -1.0;
                        if (dir == 5) az[c] = -1.0;
                    } else {
                        diag[c] += 1.0 / theta(c, size_t(m));
                    }
                }
                double div = 0.0;
                div += (*vel).u(i + 1, j, k) - (*vel).u(i, j, k);
                div += (*vel).v(i, j + 1, k) - (*vel).v(i, j, k);
                div += (*vel).w(i, j, k + 1) - (*vel).w(i, j, k);
                div /= h;
                const double want = target ? double((*target)[c]) : 0.0;
                rhs[c] = h * h / dt * (want - div);
            }

    // MIC(0) over the liquid cells in index order.
    std::vector<double> precon(cells, 0.0);
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t c = flags.index(i, j, k);
                if (!isLiquid(flags[c]) || diag[c] == 0.0) continue;
                double e = diag[c];
                if (i > 0) {
                    const size_t m = c - 1;
                    const double a = ax[m] * precon[m];
                    e -= a * a + kTau * ax[m] * (ay[m] + az[m]) * precon[m] * precon[m];
                }
                if (j > 0) {
                    const size_t m = c - size_t(g.nx);
                    const double a = ay[m] * precon[m];
                    e -= a * a + kTau * ay[m] * (ax[m] + az[m]) * precon[m] * precon[m];
                }
                if (k > 0) {
                    const size_t m = c - size_t(g.nx) * size_t(g.ny);
                    const double a = az[m] * precon[m];
                    e -= a * a + kTau * az[m] * (ax[m] + ay[m]) * precon[m] * precon[m];
                }
                if (e < kSigma * diag[c]) e = diag[c];
                precon[c] = 1.0 / std::sqrt(e);
            }
    const size_t sx = 1, sy = size_t(g.nx), sz = size_t(g.nx) * size_t(g.ny);
    auto applyA = [&](const std::vector<double>& x, std::vector<double>* y) {
        for (size_t c = 0; c < cells; ++c) {
            if (diag[c] == 0.0) {
                (*y)[c] = 0.0;
                continue;
            }
            double s = diag[c] * x[c];
            const int i = int(c % size_t(g.nx)), j = int((c / sy) % size_t(g.ny)), k = int(c / sz);
            if (i + 1 < g.nx) s += ax[c] * x[c + sx];
            if (i > 0) s += ax[c - sx] * x[c - sx];
            if (j + 1 < g.ny) s += ay[c] * x[c + sy];
            if (j > 0) s += ay[c - sy] * x[c - sy];
            if (k + 1 < g.nz) s += az[c] * x[c + sz];
            if (k > 0) s += az[c - sz] * x[c - sz];
            (*y)[c] = s;
        }
    };
    std::vector<double> q(cells, 0.0);
    auto applyPrecon = [&](const std::vector<double>& r, std::vector<double>* z) {
        for (size_t c = 0; c < cells; ++c) {
            if (diag[c] == 0.0) continue;
            const int i = int(c % size_t(g.nx)), j = int((c / sy) % size_t(g.ny)), k = int(c / sz);
            double t = r[c];
            if (i > 0) t -= ax[c - sx] * precon[c - sx] * q[c - sx];
            if (j > 0) t -= ay[c - sy] * precon[c - sy] * q[c - sy];
            if (k > 0) t -= az[c - sz] * precon[c - sz] * q[c - sz];
            q[c] = t * precon[c];
        }
        for (size_t cc = cells; cc-- > 0;) {
            if (diag[cc] == 0.0) {
                (*z)[cc] = 0.0;
                continue;
            }
            const int i = int(cc % size_t(g.nx)), j = int((cc / sy) % size_t(g.ny)), k = int(cc / sz);
            double t = q[cc];
            if (i + 1 < g.nx) t -= ax[cc] * precon[cc] * (*z)[cc + sx];
            if (j + 1 < g.ny) t -= ay[cc] * precon[cc] * (*z)[cc + sy];
            if (k + 1 < g.nz) t -= az[cc] * precon[cc] * (*z)[cc + sz];
            (*z)[cc] = t * precon[cc];
        }
    };
    auto dotp = [&](const std::vector<double>& a, const std::vector<double>& b) {
        double s = 0.0;
        for (size_t c = 0; c < cells; ++c) s += a[c] * b[c];
        return s;
    };

    // The one CG loop (solver/step/conjugate_gradient.h) over double vectors, serial in cell order.
    struct System {
        decltype(applyA)& A;
        decltype(applyPrecon)& M;
        decltype(dotp)& dot;
        const std::vector<double>& b;
        std::vector<double> p, r, z, s, as;
        std::array<double, 2> start() { return {dot(b, b), trueResidual()}; }
        void resetSolution() { std::fill(p.begin(), p.end(), 0.0); }
        double trueResidual()
        {
            A(p, &as);
            for (size_t c = 0; c < r.size(); ++c) r[c] = b[c] - as[c];
            return dot(r, r);
        }
        double precondition()
        {
            M(r, &z);
            return dot(z, r);
        }
        void restartDirection() { s = z; }
        double applyOperator()
        {
            A(s, &as);
            return dot(s, as);
        }
        double update(double alpha)
        {
            for (size_t c = 0; c < p.size(); ++c) {
                p[c] += alpha * s[c];
                r[c] -= alpha * as[c];
            }
            return dot(r, r);
        }
        void direction(float beta)
        {
            for (size_t c = 0; c < s.size(); ++c) s[c] = z[c] + double(beta) * s[c];
        }
    } cg{applyA, applyPrecon, dotp, rhs, std::vector<double>(cells, 0.0), std::vector<double>(cells, 0.0),
         std::vector<double>(cells, 0.0), std::vector<double>(cells, 0.0), std::vector<double>(cells, 0.0)};
    const SolveStats stats =
        solveConjugateGradient(cg, double(settings.tolerance), settings.maxIterations, "liquid pressure projection");
    const std::vector<double>& p = cg.p;
    for (size_t c = 0; c < cells; ++c) (*pressure)[c] = float(p[c]);

    // u -= dt / h grad p on every face with liquid on a side and no solid; the air side's pressure
    // is the ghost value.
    const double scale = dt / h;
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& comp = vel->component(axis);
        for (int k = 0; k < comp.nz(); ++k)
            for (int j = 0; j < comp.ny(); ++j)
                for (int i = 0; i < comp.nx(); ++i) {
                    int lo[3] = {i, j, k};
                    lo[axis] -= 1;
                    const bool hasLo = lo[axis] >= 0, hasHi = (axis == 0 ? i : axis == 1 ? j : k) < n[axis];
                    const long a = hasLo ? long(flags.index(lo[0], lo[1], lo[2])) : -1;
                    const long b = hasHi ? long(flags.index(i, j, k)) : -1;
                    const bool la = a >= 0 && isLiquid(flags[size_t(a)]), lb = b >= 0 && isLiquid(flags[size_t(b)]);
                    if (!la && !lb) continue;
                    if ((a >= 0 && isSolid(flags[size_t(a)])) || (b >= 0 && isSolid(flags[size_t(b)]))) continue;
                    double pa, pb;
                    if (a < 0) {
                        if (!openFace(2 * axis)) continue;  // a wall: enforceBoundaryVelocity set it
                        pa = 0.0;
                        pb = p[size_t(b)];
                    } else if (b < 0) {
                        if (!openFace(2 * axis + 1)) continue;
                        pa = p[size_t(a)];
                        pb = 0.0;
                    } else if (la && lb) {
                        pa = p[size_t(a)];
                        pb = p[size_t(b)];
                    } else if (la) {
                        const double th = theta(size_t(a), size_t(b));
                        pa = p[size_t(a)];
                        pb = (th - 1.0) / th * pa;
                    } else {
                        const double th = theta(size_t(b), size_t(a));
                        pb = p[size_t(b)];
                        pa = (th - 1.0) / th * pb;
                    }
                    comp(i, j, k) -= float(scale * (pb - pa));
                }
    }
    (void)isAir;
    return stats;
}

}  // namespace stoke
