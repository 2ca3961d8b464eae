// Advection on the sparse domain (issue 15): every sample of an active tile is traced back through
// the tiled velocity and sampled from the tiled field with the dense path's own formulas (the RK2
// departure point, trilinear blend and MacCormack limiter of interp_trilinear.h), so a sample
// whose reads are all stored gets the dense bits. A backtrace that leaves the active region reads
// ambient values (the fields' backgrounds: air at rest).
#pragma once

#include <vector>

#include "solver/core/tiled_mac.h"
#include "solver/step/advection_scheme.h"

namespace stoke {

// Every field (all on one tile index) carried along `vel` for dt seconds on a grid of voxel size dx
// (m), in place, sharing one backtrace; each gets the bits advectTiledScalar gives it.
void advectTiledScalars(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx,
                        const std::vector<TiledField*>& fields);

// `field` carried along `vel` for dt seconds on a grid of voxel size dx (m), in place.
void advectTiledScalar(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledField* field);

// dst = vel carried along itself for dt seconds; dst holds fields on vel's face indexes.
void advectTiledVelocity(AdvectionScheme scheme, const TiledMac& vel, float dt, float dx, TiledMac* dst);

}  // namespace stoke
