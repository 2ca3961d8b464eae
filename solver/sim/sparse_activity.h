// The scene's part of the sparse domain's activity (solver/step/tile_activity.h): the tiles the
// active sources, the emitting and moving colliders and the inflow faces touch, added to what the
// fields make active, then the padding.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "solver/step/tile_activity.h"

namespace stoke {

struct Scene;
class Collider;

// The active tiles of a gas state during `frame`: its fields (fuel and flame null without fire),
// the sources, the colliders, the inflow faces, the padding.
TileMask activeTiles(const Scene& scene, const Array3f& density, const Array3f& temperatureK, const Array3f* fuel,
                     const Array3f* flame, const MacVelocity& vel,
                     const std::vector<std::unique_ptr<Collider>>& colliders, int frame);

// The tiles the scene's sources, emitting or moving colliders and inflow faces touch during `frame`.
void markSceneActivity(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame,
                       TileMask* mask);

// The cells along each axis of the smallest box of whole tiles, clipped to the grid, that holds
// every active tile of `mask`: what the sparse projection solves on (solver/step/sparse_projection.h).
// {0, 0, 0} with no tile active.
std::array<int, 3> activeTileBox(const TileMask& mask, const GridSpec& grid);

}  // namespace stoke
