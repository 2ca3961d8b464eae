// The device viscosity solve; see cl_viscosity.h. The CG loop is the one both backends run
// (solver/step/conjugate_gradient.h) over the same system as ViscositySolver's: the same start
// (x0 = u_old, b from the first residual), the same float vector updates and alpha, beta rounded
// to float from double ratios; only the dot products are summed in another order (ClReducer's
// fixed tree).
#include "solver/cl/cl_viscosity.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/step/conjugate_gradient.h"

namespace stoke {

namespace {

// Unconverged is worse than converged, then more iterations, then a larger residual (as the CPU).
bool worse(const SolveStats& a, const SolveStats& b)
{
    if (a.converged != b.converged) return !a.converged;
    if (a.iterations != b.iterations) return a.iterations > b.iterations;
    return a.relativeResidual > b.relativeResidual;
}

}  // namespace

ClViscosity::ClViscosity(ClRuntime& rt, ClReducer& reducer, const GridSpec& grid, const DomainBoundary& boundary)
    : mRt(rt), mReducer(reducer), mGrid(grid), mBoundary(boundary)
{
    mProgram = std::make_unique<ClProgram>(rt, std::vector<std::string>{"viscosity.cl"}, gridDefines(grid));
    const char* diagonal[3] = {"visc_diagonal_u", "visc_diagonal_v", "visc_diagonal_w"};
    const char* init[3] = {"visc_init_u", "visc_init_v", "visc_init_w"};
    const char* apply[3] = {"visc_apply_u", "visc_apply_v", "visc_apply_w"};
    for (int a = 0; a < 3; ++a) {
        mDiagonal[a] = mProgram->kernel(diagonal[a]);
        mInit[a] = mProgram->kernel(init[a]);
        mApply[a] = mProgram->kernel(apply[a]);
    }
    mUpdate = mProgram->kernel("visc_update");
    mDirection = mProgram->kernel("visc_direction");
    mClearFree = mProgram->kernel("visc_clear_free");
    const size_t n = std::max({faceCount(grid, 0), faceCount(grid, 1), faceCount(grid, 2)});
    mR = ClFloats(rt, n);
    mP = ClFloats(rt, n);
    mAp = ClFloats(rt, n);
    mDiag = ClFloats(rt, n);
}

SolveStats ClViscosity::diffuse(const ClBytes& flags, float nu, float dt, double tolerance, int maxIterations,
                                ClMac* vel)
{
    const GridSpec& g = mGrid;
    if (!(nu >= 0.f) || !std::isfinite(nu))
        throw std::invalid_argument("viscosity: nu must be finite and >= 0, got " + std::to_string(nu));
    if (!(dt >= 0.f) || !std::isfinite(dt))
        throw std::invalid_argument("viscosity: dt must be finite and >= 0, got " + std::to_string(dt));
    if (!(tolerance > 0.0)) throw std::invalid_argument("viscosity: the tolerance must be > 0");
    if (maxIterations < 0) throw std::invalid_argument("viscosity: maxIterations must be >= 0");
    if (flags.count() != g.cellCount() || vel->u.count() != faceCount(g, 0) || vel->v.count() != faceCount(g, 1) ||
        vel->w.count() != faceCount(g, 2))
        throw std::invalid_argument("viscosity: the flags or the velocity do not match the grid's shape");

    SolveStats worst;
    worst.converged = true;
    if (nu == 0.f || dt == 0.f || g.cellCount() == 0) return worst;
    const float c = nu * dt / (g.dx * g.dx);
    for (int axis = 0; axis < 3; ++axis) {
        const SolveStats st = solveComponent(axis, flags, c, tolerance, maxIterations, &vel->component(axis));
        if (axis == 0 || worse(st, worst)) worst = st;
    }
    return worst;
}

SolveStats ClViscosity::solveComponent(int axis, const ClBytes& flags, float c, double tolerance, int maxIterations,
                                       ClFloats* x)
{
    const GridSpec& g = mGrid;
    const size_t n = faceCount(g, axis);
    const cl::NDRange faces = mRt.samples(g.nx + (axis == 0), g.ny + (axis == 1), g.nz + (axis == 2));
    const cl::NDRange flat(n);

    // Links across the domain edge along d, side s: a ghost (weight 2, 2 c u_wall on the right-hand
    // side) for a no-slip wall or an inflow, zero gradient (weight 0) otherwise. Along the
    // component's own axis the edge faces are either fixed (prescribed) or open (zero gradient).
    cl_float8 weight{}, ghost{};
    for (int d = 0; d < 3; ++d)
        for (int s = 0; s < 2; ++s) {
            const FaceBoundary& fb = mBoundary.face(d, s == 1);
            const bool mirrored =
                d != axis && ((fb.type == BoundaryType::Wall && fb.noSlip) || fb.type == BoundaryType::Inflow);
            weight.s[2 * d + s] = mirrored ? 2.f : 0.f;
            ghost.s[2 * d + s] = mirrored ? c * 2.f * fb.velocity[axis] : 0.f;
        }
    launch(mRt, mDiagonal[axis], faces, flags.get(), cl_int(mBoundary.isPrescribed(axis, false)),
           cl_int(mBoundary.isPrescribed(axis, true)), c, weight, mDiag.get());
    // The one CG loop (solver/step/conjugate_gradient.h) as on the CPU (solver/step/viscosity.cpp):
    // unpreconditioned, the recursive residual, b kept only for its norm.
    struct System {
        ClViscosity& m;
        int axis;
        ClFloats* x;
        cl::NDRange faces, flat;
        cl_float c;
        cl_float8 weight, ghost;
        size_t n;
        double rr = 0.0;
        std::array<double, 2> start()
        {
            launch(m.mRt, m.mInit[axis], faces, x->get(), m.mDiag.get(), c, weight, ghost, m.mR.get(), m.mP.get(),
                   m.mAp.get());
            const double bb = m.mReducer.dot(m.mAp, m.mAp, n);
            rr = m.mReducer.dot(m.mR, m.mR, n);
            return {bb, rr};
        }
        void resetSolution() { launch(m.mRt, m.mClearFree, flat, x->get(), m.mDiag.get()); }
        double trueResidual() const { return rr; }
        double precondition() const { return rr; }
        void restartDirection() { m.mP.copyFrom(m.mRt, m.mR); }
        double applyOperator()
        {
            launch(m.mRt, m.mApply[axis], faces, m.mDiag.get(), m.mP.get(), c, m.mAp.get());
            return m.mReducer.dot(m.mP, m.mAp, n);
        }
        double update(double alpha)
        {
            launch(m.mRt, m.mUpdate, flat, x->get(), m.mR.get(), m.mP.get(), m.mAp.get(), float(alpha));
            return rr = m.mReducer.dot(m.mR, m.mR, n);
        }
        void direction(float beta) { launch(m.mRt, m.mDirection, flat, m.mP.get(), m.mR.get(), beta); }
    } system{*this, axis, x, faces, flat, c, weight, ghost, n};
    return solveConjugateGradient(system, tolerance, maxIterations, "viscosity");
}

}  // namespace stoke
