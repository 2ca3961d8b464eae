// Implicit viscous diffusion (Stam 1999, "Stable Fluids", sec. 3.3; Bridson 2015, ch. 10):
// backward Euler, (I - nu dt L) u_new = u_old, for each MAC component on its own faces, solved
// with matrix-free conjugate gradients (Shewchuk 1994). L is the 7-point Laplacian. Faces whose
// velocity is prescribed are Dirichlet unknowns held at their current value, no-slip walls and
// inflows enter as a ghost sample mirrored about the wall (u_ghost = 2 u_wall - u, second order),
// free-slip walls and open faces drop the missing link (zero normal gradient).
#include "solver/step/viscosity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/core/parallel.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/transport_faces.h"

namespace stoke {

namespace {

// The linear system of one velocity component: its sample counts, which faces are fixed, and the
// links a face has at the edge of the domain.
struct ComponentSystem {
    int axis = 0;
    int sx = 0, sy = 0, sz = 0;  // samples of this component
    int nx = 0, ny = 0, nz = 0;  // cells
    float c = 0.f;  // nu dt / dx^2
    const uint8_t* flags = nullptr;
    bool prescribed[2] = {false, false};  // the domain faces normal to `axis`: min, max side
    // Links across the domain boundary along direction d, side s: weight 2 for a ghost (no-slip
    // wall, inflow), 0 for a zero-gradient face; ghost is c * 2 * the wall's velocity component.
    float edgeWeight[3][2] = {};
    float edgeGhost[3][2] = {};

    ComponentSystem(const GridSpec& g, const FlagGrid& f, const DomainBoundary& b, int a, float cc)
        : axis(a), nx(g.nx), ny(g.ny), nz(g.nz), c(cc), flags(f.data())
    {
        sx = nx + (a == 0 ? 1 : 0);
        sy = ny + (a == 1 ? 1 : 0);
        sz = nz + (a == 2 ? 1 : 0);
        prescribed[0] = b.isPrescribed(a, false);
        prescribed[1] = b.isPrescribed(a, true);
        for (int d = 0; d < 3; ++d)
            for (int s = 0; s < 2; ++s) {
                const FaceBoundary& fb = b.face(d, s == 1);
                const bool ghost = d != a &&
                    ((fb.type == BoundaryType::Wall && fb.noSlip) ||
                     fb.type == BoundaryType::Inflow);
                edgeWeight[d][s] = ghost ? 2.f : 0.f;
                edgeGhost[d][s] = ghost ? c * 2.f * fb.velocity[a] : 0.f;
            }
    }

    size_t slabSamples() const { return size_t(sx) * size_t(sy); }

    // What a row (j, k) of faces shares: its y and z links and the cells beside its faces.
    struct Row {
        bool fixed = false;  // the row lies on a prescribed domain face normal to y or z
        bool hasYm = false, hasYp = false, hasZm = false, hasZp = false;
        float weight = 0.f;  // link weights along y and z
        float ghost = 0.f;  // ghost contributions along y and z
        size_t cellLo = 0, cellHi = 0;  // linear cell index of the two cells beside face i = 0
    };

    void link(int d, int index, int count, bool* hasLo, bool* hasHi, Row* r) const
    {
        *hasLo = index > 0;
        *hasHi = index < count - 1;
        r->weight += (*hasLo ? 1.f : edgeWeight[d][0]) + (*hasHi ? 1.f : edgeWeight[d][1]);
        r->ghost += (*hasLo ? 0.f : edgeGhost[d][0]) + (*hasHi ? 0.f : edgeGhost[d][1]);
    }

    Row row(int j, int k) const
    {
        Row r;
        link(1, j, sy, &r.hasYm, &r.hasYp, &r);
        link(2, k, sz, &r.hasZm, &r.hasZp, &r);
        if (axis == 1) r.fixed = (j == 0 && prescribed[0]) || (j == ny && prescribed[1]);
        if (axis == 2) r.fixed = (k == 0 && prescribed[0]) || (k == nz && prescribed[1]);
        const int jLo = axis == 1 ? std::max(j - 1, 0) : j,
                  jHi = axis == 1 ? std::min(j, ny - 1) : j;
        const int kLo = axis == 2 ? std::max(k - 1, 0) : k,
                  kHi = axis == 2 ? std::min(k, nz - 1) : k;
        r.cellLo = size_t(nx) * (size_t(jLo) + size_t(ny) * size_t(kLo));
        r.cellHi = size_t(nx) * (size_t(jHi) + size_t(ny) * size_t(kHi));
        return r;
    }

    // Calls out(n, fixed, (A src)_n, ghost_n, diag_n) for every face n of slice k, where A is the
    // full operator over every sample of src (fixed neighbours included), ghost_n the Dirichlet
    // contribution of ghost links to the right-hand side and diag_n = A_nn. Works out every face's
    // links from the flags and the boundary: the setup's operator.
    template <typename Out>
    void applySlice(const float* src, int k, const Out& out) const
    {
        for (int j = 0; j < sy; ++j) {
            const Row r = row(j, k);
            const size_t base = size_t(sx) * (size_t(j) + size_t(sy) * size_t(k));
            const size_t dy = size_t(sx), dz = slabSamples();
            for (int i = 0; i < sx; ++i) {
                const size_t n = base + size_t(i);
                bool fixed = r.fixed;
                size_t lo, hi;
                if (axis == 0) {
                    lo = r.cellLo + size_t(std::max(i - 1, 0));
                    hi = r.cellHi + size_t(std::min(i, nx - 1));
                    fixed = fixed || (i == 0 && prescribed[0]) || (i == nx && prescribed[1]);
                } else {
                    lo = r.cellLo + size_t(i);
                    hi = r.cellHi + size_t(i);
                }
                fixed = fixed || isSolid(flags[lo]) || isSolid(flags[hi]);
                if (fixed) {
                    out(n, true, 0.f, 0.f, 0.f);
                    continue;
                }
                float w = r.weight, ghost = r.ghost, sum = 0.f;
                if (i > 0) {
                    sum += src[n - 1];
                    w += 1.f;
                } else {
                    w += edgeWeight[0][0];
                    ghost += edgeGhost[0][0];
                }
                if (i < sx - 1) {
                    sum += src[n + 1];
                    w += 1.f;
                } else {
                    w += edgeWeight[0][1];
                    ghost += edgeGhost[0][1];
                }
                if (r.hasYm) sum += src[n - dy];
                if (r.hasYp) sum += src[n + dy];
                if (r.hasZm) sum += src[n - dz];
                if (r.hasZp) sum += src[n + dz];
                const float diag = 1.f + c * w;
                out(n, false, diag * src[n] - c * sum, ghost, diag);
            }
        }
    }

    // out = A_ff src on slice k, the CG loop's operator: diag holds A_nn on free faces and 0 on
    // fixed ones, and src is 0 on fixed faces, so they drop out of the neighbour sums. Missing
    // neighbours are read from the row itself with weight 0, which keeps the x loop branch-free
    // (and vectorizable); it gives the bits of applySlice for finite src.
    void applyFreeSlice(const float* diag, const float* src, int k, float* out) const
    {
        const size_t dy = size_t(sx), dz = slabSamples();
        const bool hasZm = k > 0, hasZp = k < sz - 1;
        const float fzm = hasZm ? 1.f : 0.f, fzp = hasZp ? 1.f : 0.f;
        for (int j = 0; j < sy; ++j) {
            const size_t base = size_t(sx) * (size_t(j) + size_t(sy) * size_t(k));
            const float* p = src + base;
            const float* d = diag + base;
            float* __restrict o = out + base;
            const bool hasYm = j > 0, hasYp = j < sy - 1;
            const float fym = hasYm ? 1.f : 0.f, fyp = hasYp ? 1.f : 0.f;
            const float* pym = hasYm ? p - dy : p;
            const float* pyp = hasYp ? p + dy : p;
            const float* pzm = hasZm ? p - dz : p;
            const float* pzp = hasZp ? p + dz : p;
            const float cc = c;
            auto one = [&](int i, float xm, float xp) {
                const float sum =
                    xm + xp + fym * pym[i] + fyp * pyp[i] + fzm * pzm[i] + fzp * pzp[i];
                o[i] = d[i] != 0.f ? d[i] * p[i] - cc * sum : 0.f;
            };
            if (sx == 1) {
                one(0, 0.f, 0.f);
                continue;
            }
            one(0, 0.f, p[1]);
            for (int i = 1; i < sx - 1; ++i) one(i, p[i - 1], p[i + 1]);
            one(sx - 1, p[sx - 2], 0.f);
        }
    }
};

// One component's solve for the one CG loop (conjugate_gradient.h), unpreconditioned (z is r).
// The right-hand side is needed only for its norm, so it is not kept: the residual the loop
// checks is the recursive one. diag: scratch for the diagonal of the free-face operator (0 on
// fixed faces).
struct ViscosityCg {
    const ComponentSystem& s;
    float *x, *r, *p, *ap, *diag;
    double rr = 0.0;  // r . r, as the last update left it

    size_t slab() const { return s.slabSamples(); }
    double sliceDot(const float* a, const float* b, int k) const
    {
        double sum = 0.0;
        const size_t begin = size_t(k) * slab(), end = begin + slab();
        for (size_t n = begin; n < end; ++n) sum += double(a[n]) * double(b[n]);
        return sum;
    }
    std::array<double, 2> start()
    {
        // x0 = u_old. b = u_old + ghosts + c * (fixed neighbours), computed as r0 + A_ff x0 where
        // A_ff only couples free faces: p holds the free part of x0 for that product.
        parallelFor(s.sz, [&](int k) {
            s.applySlice(x, k, [&](size_t n, bool fixed, float, float, float) { p[n] = fixed ? 0.f : x[n]; });
        });
        parallelFor(s.sz, [&](int k) {
            s.applySlice(p, k, [&](size_t n, bool fixed, float ax, float, float) { ap[n] = fixed ? 0.f : ax; });
        });
        const double bb = deterministicSum(s.sz, [&](int k) {
            double sum = 0.0;
            s.applySlice(x, k, [&](size_t n, bool fixed, float ax, float ghost, float d) {
                const float res = fixed ? 0.f : x[n] + ghost - ax;
                const float b = fixed ? 0.f : res + ap[n];
                r[n] = res;
                p[n] = res;
                diag[n] = d;
                sum += double(b) * double(b);
            });
            return sum;
        });
        rr = deterministicSum(s.sz, [&](int k) { return sliceDot(r, r, k); });
        return {bb, rr};
    }
    void resetSolution()
    {
        // The solution is zero on every free face.
        parallelFor(s.sz, [&](int k) {
            const size_t begin = size_t(k) * slab(), end = begin + slab();
            for (size_t n = begin; n < end; ++n) x[n] = diag[n] != 0.f ? 0.f : x[n];
        });
    }
    double trueResidual() const { return rr; }
    double precondition() const { return rr; }
    void restartDirection()
    {
        parallelFor(s.sz, [&](int k) {
            const size_t begin = size_t(k) * slab(), end = begin + slab();
            for (size_t n = begin; n < end; ++n) p[n] = r[n];
        });
    }
    double applyOperator()
    {
        return deterministicSum(s.sz, [&](int k) {
            s.applyFreeSlice(diag, p, k, ap);
            return sliceDot(p, ap, k);
        });
    }
    double update(double alphaD)
    {
        const float alpha = float(alphaD);
        // Fixed faces have p = ap = r = 0, so the updates below leave them as they are.
        rr = deterministicSum(s.sz, [&](int k) {
            double sum = 0.0;
            const size_t begin = size_t(k) * slab(), end = begin + slab();
            for (size_t n = begin; n < end; ++n) {
                x[n] += alpha * p[n];
                r[n] -= alpha * ap[n];
                sum += double(r[n]) * double(r[n]);
            }
            return sum;
        });
        return rr;
    }
    void direction(float beta)
    {
        parallelFor(s.sz, [&](int k) {
            const size_t begin = size_t(k) * slab(), end = begin + slab();
            for (size_t n = begin; n < end; ++n) p[n] = r[n] + beta * p[n];
        });
    }
};

// Unconverged is worse than converged, then more iterations, then a larger residual.
bool worse(const SolveStats& a, const SolveStats& b)
{
    if (a.converged != b.converged) return !a.converged;
    if (a.iterations != b.iterations) return a.iterations > b.iterations;
    return a.relativeResidual > b.relativeResidual;
}

}  // namespace

ViscositySolver::ViscositySolver(const GridSpec& grid) : mGrid(grid)
{
    // Scratch sized for the largest component, reused by all three. The right-hand side is
    // needed only for its norm, so mRhs carries the operator's diagonal through the CG loop.
    transport::resizeToLargestComponent(grid, &mR);
    transport::resizeToLargestComponent(grid, &mP);
    transport::resizeToLargestComponent(grid, &mAp);
    transport::resizeToLargestComponent(grid, &mRhs);
}

SolveStats ViscositySolver::diffuse(const FlagGrid& flags, const DomainBoundary& boundary, float nu,
                                    float dt, double tolerance, int maxIterations, MacVelocity* vel)
{
    const GridSpec& g = mGrid;
    if (!(nu >= 0.f) || !std::isfinite(nu))
        throw std::invalid_argument("viscosity: nu must be finite and >= 0, got " +
                                    std::to_string(nu));
    if (!(dt >= 0.f) || !std::isfinite(dt))
        throw std::invalid_argument("viscosity: dt must be finite and >= 0, got " +
                                    std::to_string(dt));
    if (!(tolerance > 0.0)) throw std::invalid_argument("viscosity: the tolerance must be > 0");
    if (maxIterations < 0) throw std::invalid_argument("viscosity: maxIterations must be >= 0");
    const bool shapesOk = flags.nx() == g.nx && flags.ny() == g.ny && flags.nz() == g.nz &&
        vel->u.nx() == g.nx + 1 && vel->u.ny() == g.ny && vel->u.nz() == g.nz &&
        vel->v.nx() == g.nx && vel->v.ny() == g.ny + 1 && vel->v.nz() == g.nz &&
        vel->w.nx() == g.nx && vel->w.ny() == g.ny && vel->w.nz() == g.nz + 1;
    if (!shapesOk)
        throw std::invalid_argument(
            "viscosity: the flags or the velocity do not match the grid's shape");

    SolveStats worst;
    worst.converged = true;
    if (nu == 0.f || dt == 0.f || g.cellCount() == 0) return worst;
    const float c = nu * dt / (g.dx * g.dx);
    bool first = true;
    for (int axis = 0; axis < 3; ++axis) {
        const ComponentSystem s(g, flags, boundary, axis, c);
        ViscosityCg cg{s, vel->component(axis).data(), mR.data(), mP.data(), mAp.data(), mRhs.data()};
        const SolveStats st = solveConjugateGradient(cg, tolerance, maxIterations, "viscosity");
        if (first || worse(st, worst)) worst = st;
        first = false;
    }
    return worst;
}

}  // namespace stoke
