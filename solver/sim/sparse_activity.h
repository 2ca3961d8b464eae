// The scene's part of the sparse domain's activity (solver/step/tile_activity.h): the tiles the
// active sources, the emitting and moving colliders and the inflow faces touch, added to what the
// fields make active, then the padding.
#pragma once

#include <memory>
#include <vector>

#include "solver/step/tile_activity.h"

namespace stoke {

struct Scene;
class Collider;
class GasSolver;

// The active tiles of a gas solver's state during `frame`: fields, sources, colliders, inflow
// faces, padding. Reads the solver's host views (a device backend reads them back).
TileMask activeTiles(const Scene& scene, const GasSolver& solver, int frame);

// The tiles the scene's sources, emitting or moving colliders and inflow faces touch during `frame`.
void markSceneActivity(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame,
                       TileMask* mask);

}  // namespace stoke
