// The advection schemes advection.h implements (the scene's gas.advection): semi-Lagrangian, first
// order (Stam 1999), and MacCormack, second order where the field is smooth (Selle et al. 2008).
#pragma once

namespace stoke {

enum class AdvectionScheme { SemiLagrangian, MacCormack };

}  // namespace stoke
