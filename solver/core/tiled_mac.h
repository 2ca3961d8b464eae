// A MAC velocity (m/s) stored in tiles (the sparse domain, issue 15): each component a tiled field
// over its own face lattice (u has nx + 1 samples in x), background 0 (air at rest).
#pragma once

#include <array>

#include "solver/core/tiled_array.h"

namespace stoke {

struct TiledMac {
    std::array<TiledField, 3> comp;
    TiledField& component(int axis) { return comp[size_t(axis)]; }
    const TiledField& component(int axis) const { return comp[size_t(axis)]; }
};

}  // namespace stoke
