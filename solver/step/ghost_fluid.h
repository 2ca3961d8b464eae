// The ghost-fluid free-surface condition of the liquid's projection (Enright, Nguyen, Gibou and
// Fedkiw 2003; Gibou, Fedkiw, Cheng and Kang 2002; Bridson, ch. 7). p = 0 on the surface itself,
// which lies between a liquid cell and an air neighbour at the fraction
// theta = phi_liquid / (phi_liquid - phi_air) of the way across, so the air's ghost pressure is
// (theta - 1) / theta p_liquid. In the Poisson row of the liquid cell that face contributes
// 1 / theta to the diagonal instead of the stair-step's 1 (p = 0 at the air cell's centre), and
// the face's velocity update scales the liquid side's pressure by 1 / theta. That makes the surface
// second order where the stair-step condition is first order. The OpenCL path has the same rule in
// kernels/liquid_surface.cl (stoke_theta).
#pragma once

#include <algorithm>

namespace stoke {

// A surface closer than this fraction of a cell to a liquid cell's centre is put there: 1 / theta
// stays bounded, and so does the condition number.
constexpr double kGhostFluidMinTheta = 1e-3;

// theta across the face from a liquid cell (phi < 0) to an air cell, from the level set at the two
// centres; 1 (the stair-step value) where the level set disagrees with the cell kinds.
inline double ghostFluidTheta(float phiLiquid, float phiAir)
{
    const double a = phiLiquid, b = phiAir;
    if (!(a < 0.0 && b >= 0.0)) return 1.0;
    return std::max(kGhostFluidMinTheta, a / (a - b));
}

}  // namespace stoke
