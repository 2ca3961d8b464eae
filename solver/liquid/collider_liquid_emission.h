// Liquid poured by colliders (colliders[].emit.liquid, docs/scenes.md): a skinned character that
// drips, a keyframed cup that pours, a nozzle. Each substep a collider emitting on the frame adds
// rate x dt of liquid as particles of the scene's volume per particle (dx^3 / particles_per_cell)
// in the shell of cells one cell thick just outside its posed surface (0 < distance <= dx at the
// cell centre), each at the surface's velocity there plus the emitter's `velocity`.
//
// How many is a function of time alone: the substep (t0, t1] emits
//   floor(rate elapsed(t1) / v) - floor(rate elapsed(t0) / v)
// particles, elapsed(t) the emission time up to t within the frame range and v the volume per
// particle, so no remainder is carried between substeps and a resumed run emits what a straight
// one does. Both backends call this on the host and take the same particles (the OpenCL solver
// uploads them).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "solver/core/cell_flags.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/sim/collider.h"
#include "solver/sim/scene.h"

namespace stoke {

// The particles the scene's liquid-emitting colliders add in the substep that ends at `timeEnd`
// (s) in `frame` and lasts `dt`, with ids from *nextId on (advanced past them), appended to *out.
// `colliders` are posed at the substep's end; `flags` holds their solid cells. Returns how many.
size_t emitColliderLiquid(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders,
                          const FlagGrid& flags, int frame, double timeEnd, float dt, uint32_t* nextId,
                          LiquidParticles* out);

}  // namespace stoke
