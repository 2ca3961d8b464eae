// Buoyancy and vorticity confinement on the sparse domain's tiles (issue 15), with the dense
// stage's per-cell formulas (force_terms.h) and its boundary rules: a face takes the mean of the
// forces of its two cells (the edge cell twice at a domain face), differences are one-sided at the
// domain's faces. Cells outside the active tiles are air at rest: no force, no vorticity. Faces
// touching a solid cell (flags, null without colliders) get none.
#pragma once

#include <cstdint>

#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/tiled_mac.h"
#include "solver/core/vec3.h"

namespace stoke {

void addTiledBuoyancy(const GridSpec& grid, const TiledArray<uint8_t>* flags, const TiledField& density,
                      const TiledField& temperatureK, float ambientK, float alpha, float beta, const Vec3& up, float dt,
                      TiledMac* vel);

// f = epsilon dx (N x omega), with the strength epsilon + boost * boostField where boostField is
// given (fire's flame). `cells` is the domain's cell tile index.
void addTiledConfinement(const GridSpec& grid, const TileIndex& cells, const TiledArray<uint8_t>* flags,
                         float epsilon, float dt, const TiledField* boostField, float boost, TiledMac* vel);

}  // namespace stoke
