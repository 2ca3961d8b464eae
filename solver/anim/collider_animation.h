// Keyframed rigid motion of a collider (docs/scenes.md, Colliders): the keys keyframes.h samples.
#pragma once

#include <vector>

#include "solver/core/vec3.h"

namespace stoke {

enum class Interpolation { Linear, Step, Smooth };

// One key: the collider's shape, given in its own frame, is scaled, then rotated, then moved.
struct TransformKey {
    double timeSeconds = 0.0;
    Vec3 translate;                           // m
    double rotate[4] = {1.0, 0.0, 0.0, 0.0};  // unit quaternion w, x, y, z
    Vec3 scale{1.f, 1.f, 1.f};                // factors > 0 per axis
};

struct ColliderAnimation {
    Interpolation interpolation = Interpolation::Linear;
    std::vector<TransformKey> keys;  // times strictly increasing; empty: a static collider
};

}  // namespace stoke
