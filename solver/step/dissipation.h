// Dissipation: density and heat decay exponentially over a substep (exact for d(q)/dt = -rate q, so
// the result does not depend on how a frame is split), and the inside of solids is cleared (no
// smoke, heat, fuel or flame inside a collider).
#pragma once

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"

namespace stoke {

// keepDensity = exp(-rate_density dt), keepHeat = exp(-rate_temperature dt); temperature decays
// towards ambientK. fuel and flame (null without fire) are only cleared inside solids; flags may
// be empty (no solid cells).
void dissipate(const GridSpec& grid, const FlagGrid& flags, float keepDensity, float keepHeat, float ambientK,
               Array3f* density, Array3f* temperatureK, Array3f* fuel, Array3f* flame);

// The same over n consecutive samples of plain arrays: the dense grid's slabs, or a tile of the
// sparse domain's pool. flags may be null (no solid cells); fuel and flame null without fire.
void dissipateSpan(size_t n, const uint8_t* flags, float keepDensity, float keepHeat, float ambientK, float* density,
                   float* temperatureK, float* fuel, float* flame);

}  // namespace stoke
