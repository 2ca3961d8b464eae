// The scene's liquid.whitewater block (docs/scenes.md, "Whitewater"): where spray, foam and bubbles
// are made and how they move (solver/liquid/whitewater.h). Plain data: the scene includes it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stoke {

// A potential's clamp (Ihmsen et al. 2012, eq. 1): below `min` it makes nothing, from `max` on it
// makes the most.
struct PotentialClamp {
    float min = 0.f, max = 1.f;
};

struct WhitewaterSettings {
    bool enabled = false;                 // the liquid block has a "whitewater" key
    PotentialClamp trappedAir{0.5f, 4.f}; // m/s: neighbours' relative speed towards each other
    PotentialClamp waveCrest{0.1f, 1.f};  // dimensionless: the surface's convexity moving outwards
    PotentialClamp kinetic{0.2f, 3.f};    // J/kg: 0.5 |u|^2
    float trappedAirRate = 400.f;         // particles per second per cell at full potentials
    float waveCrestRate = 400.f;
    float foamLifetime = 2.f;             // s: foam dissolves; spray and bubbles turn to foam first
    float sprayDrag = 0.1f;               // 1/s: the air's drag on spray
    float bubbleBuoyancy = 2.f;           // x |g| upwards
    float bubbleDrag = 4.f;               // 1/s: towards the liquid's velocity
    size_t maxParticles = 2000000;        // new ones beyond are not made (counted as dropped)
    uint32_t seed = 0;
};

}  // namespace stoke
