// Velocity extrapolation into the air (Bridson, ch. 7.5): after the projection only faces that
// touch a liquid cell carry a meaningful velocity; particles near the surface and the next
// step's advection read faces beyond it, so each air face takes, layer by layer, the average of
// its already-known face neighbours.
#pragma once

#include "solver/core/cell_flags.h"
#include "solver/core/mac_grid.h"

namespace stoke {

// Faces with a liquid (fluid, not solid) cell on either side are known; `layers` rings of unknown
// faces around them are filled; faces beyond stay as they are.
void extrapolateVelocity(const FlagGrid& flags, int layers, MacVelocity* vel);

}  // namespace stoke
