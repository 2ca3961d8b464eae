// Buoyancy and vorticity confinement on the sparse domain (issue 15), by the dense stage itself
// (forces.h): the active tiles are grouped into bricks (tile_bricks.h), each gathered with an
// apron of three cells (a face's force needs its cells' forces, a force its neighbours' |omega|,
// an omega its neighbours' velocities), pushed as a dense box and its own faces scattered back.
// The stage reads no coordinates, so every stored face gets the dense grid's bits for the same
// inputs; cells outside the active tiles are air at rest.
#pragma once

#include <cstdint>

#include "solver/core/grid_spec.h"
#include "solver/core/tiled_mac.h"
#include "solver/core/vec3.h"

namespace stoke {

struct TiledForceInputs {
    const TiledArray<uint8_t>* flags = nullptr;  // solid cells; null without colliders
    const TiledField* density = nullptr;
    const TiledField* temperatureK = nullptr;
    const TiledField* boostField = nullptr;      // fire's flame, or null
    float ambientK = 293.15f, alpha = 0.f, beta = 0.f;  // buoyancy (forces.h, addBuoyancy)
    Vec3 up;
    float epsilon = 0.f, boost = 0.f;            // confinement (forces.h, VorticityConfinement)
};

// out = vel plus dt seconds of buoyancy and confinement; out holds fields on vel's face indexes.
void addTiledForces(const GridSpec& grid, const TileIndex& cells, const TiledForceInputs& in, float dt,
                    const TiledMac& vel, TiledMac* out);

}  // namespace stoke
