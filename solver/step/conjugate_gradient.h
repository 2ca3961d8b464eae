// The one preconditioned conjugate-gradient loop (Hestenes and Stiefel 1952; Shewchuk, "An
// Introduction to the Conjugate Gradient Method Without the Agonizing Pain", section B3) behind every
// symmetric positive (semi-)definite solve in stoke: the gas projection (MGPCG or MIC(0) PCG,
// solver/step/pressure.cpp, which is also the liquid's ghost-fluid projection), the viscosity
// solve (solver/step/viscosity.cpp), and their OpenCL twins (solver/cl/cl_pressure.cpp,
// cl_viscosity.cpp), which run this same loop over device buffers.
// As OpenVDB's tools/PoissonSolver.h takes its preconditioner as a template parameter, the loop
// takes a System that owns the vectors, the operator and the preconditioner:
//
//   std::array<double, 2> start()   sets up b and the residual r = b - A x of the initial guess;
//                                   returns {b . b, r . r}
//   void resetSolution()            x = 0 (a non-finite initial guess; b = 0)
//   double trueResidual()           r = b - A x recomputed from b where the system keeps b;
//                                   returns r . r (a system without b returns the recursive r . r)
//   double precondition()           z = M r; returns r . z
//   void restartDirection()         d = z
//   double applyOperator()          q = A d; returns d . q
//   double update(double alpha)     x += alpha d, r -= alpha q; returns r . r
//   void direction(float beta)      d = z + beta d
//
// The residual norm is the 2-norm, relative to |b|: the solve stops when |b - A x| <= tolerance |b|
// (docs/architecture.md). When the recursively updated residual reaches the tolerance the true one
// is recomputed, and the loop stops only if that one meets it too (otherwise it restarts from it),
// so float rounding in the recursion cannot report a false convergence. The reported residual is
// always the true one.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "solver/core/errors.h"

namespace stoke {

struct SolveStats {
    int iterations = 0;
    double relativeResidual = 0.0;  // |b - A x| / |b| at the end (0 when b = 0)
    bool converged = false;
};

// `what` names the solve in the error a non-finite right-hand side raises ("pressure projection").
template <class System>
SolveStats solveConjugateGradient(System& s, double tolerance, int maxIterations, const char* what)
{
    auto [bb, rr] = s.start();
    if (!std::isfinite(bb)) throw SimulationError(std::string(what) + ": the velocity field holds a NaN or an Inf");
    if (!std::isfinite(rr)) {
        // A non-finite initial guess (a pressure from a run that went wrong): start from zero.
        s.resetSolution();
        rr = s.trueResidual();
    }
    SolveStats stats;
    const double bNorm = std::sqrt(bb);
    if (bNorm == 0.0) {
        s.resetSolution();
        stats.converged = true;
        return stats;
    }
    const double target = tolerance * bNorm;
    double resNorm = std::sqrt(rr);  // the true residual whenever resIsTrue
    bool resIsTrue = true, restart = true;
    double rz = 0.0;
    int it = 0;
    while (true) {
        if (resIsTrue && resNorm <= target) break;
        if (it >= maxIterations) break;
        if (restart) {
            rz = s.precondition();
            s.restartDirection();
            restart = false;
        }
        const double dq = s.applyOperator();
        if (!(dq > 0.0) || !(rz > 0.0)) {
            // Breakdown: rounding has left nothing this direction can reduce. Once, restart from
            // the true residual; if that breaks down too, stop.
            if (resIsTrue) break;
            resNorm = std::sqrt(s.trueResidual());
            resIsTrue = true;
            restart = true;
            continue;
        }
        const double rrRec = s.update(rz / dq);
        ++it;
        resIsTrue = false;
        if (std::sqrt(rrRec) <= target) {
            // Recompute the residual from b: float rounding in the recursion could hide a true
            // residual above the tolerance. If it is, CG restarts from it.
            resNorm = std::sqrt(s.trueResidual());
            resIsTrue = true;
            restart = true;
            continue;
        }
        const double rzNew = s.precondition();
        const float beta = float(rzNew / rz);
        rz = rzNew;
        s.direction(beta);
    }
    if (!resIsTrue) resNorm = std::sqrt(s.trueResidual());
    stats.iterations = it;
    stats.relativeResidual = resNorm / bNorm;
    stats.converged = resNorm <= target;
    return stats;
}

}  // namespace stoke
