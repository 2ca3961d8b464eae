// Advection on the sparse domain (issue 15), by the dense advection itself (advection.h: the RK2
// backtrace, trilinear sampling and MacCormack's limited correction, their shared backtraces and
// vector kernels): the active tiles are grouped into bricks (tile_bricks.h), each gathered with an
// apron wide enough for every read of its samples (twice the farthest backtrace, for MacCormack's
// backward pass, plus the stencils), advected as a dense box and scattered back. A backtrace that
// leaves the active region reads ambient values (the fields' backgrounds: air at rest). Inside the
// box the sweeps work in the box's own index space, so a sample may differ from the dense grid's
// in the last bits (a departure point is rounded at another magnitude), nowhere more.
#pragma once

#include <vector>

#include "solver/core/grid_spec.h"
#include "solver/core/tiled_mac.h"
#include "solver/step/advection_scheme.h"

namespace stoke {

// The scalar fields (on the cell index `cells`) carried along vel for dt seconds, in place, and the
// velocity itself into velOut (fields on vel's face indexes; not vel).
void advectTiled(AdvectionScheme scheme, const GridSpec& grid, const TileIndex& cells, const TiledMac& vel, float dt,
                 const std::vector<TiledField*>& scalars, TiledMac* velOut);

}  // namespace stoke
