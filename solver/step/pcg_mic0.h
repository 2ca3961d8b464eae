// Modified incomplete Cholesky, MIC(0), preconditioner for the pressure Poisson system (Bridson,
// "Fluid Simulation for Computer Graphics", 2nd ed., section 5.4, tuning 0.97 and safety 0.25). The
// factorisation and its triangular solves run in lexicographic order, one cell after another: it
// is the reference preconditioner, not the fast one.
#pragma once

#include <vector>

#include "solver/step/poisson_system.h"

namespace stoke {

class Mic0Preconditioner {
public:
    // Factors the stencil of g (kinds and diagonals set, and its extra diagonal where it has one).
    void build(const poisson::StencilGrid& g);
    // z = (L L^T)^-1 r; z is also the forward solve's intermediate.
    void apply(const poisson::StencilGrid& g, const float* r, float* z) const;

private:
    std::vector<float> mPrecon;  // 1 / sqrt(e) per fluid cell, 0 elsewhere
};

}  // namespace stoke
