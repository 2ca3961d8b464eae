// The liquid's initial particles and the counter-based random numbers both backends jitter new
// particles with, so that the CPU and the OpenCL solvers seed, emit and reseed the same particles.
#pragma once

#include <cstdint>

#include "solver/core/cell_flags.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/sim/scene.h"

namespace stoke {

// A uniform number in [0, 1) from (a, b, seed) (Wellons' lowbias32 mix): the same on every run and
// device (kernels/flip.cl has its twin, stoke_uniform).
inline float liquidUniform(uint32_t a, uint32_t b, uint32_t seed)
{
    uint32_t h = a * 0x9E3779B9u ^ (b + 0x7F4A7C15u + (seed << 6) + (seed >> 2));
    h ^= h >> 16;
    h *= 0x7FEB352Du;
    h ^= h >> 15;
    h *= 0x846CA68Bu;
    h ^= h >> 16;
    return float(h >> 8) * (1.f / 16777216.f);
}

// Seeds the scene's liquid regions into `particles` (about particles_per_cell a cell, outside the
// solid cells of `flags`), ids from 0 in cell order; returns the next free id.
uint32_t seedLiquidRegions(const Scene& scene, const FlagGrid& flags, LiquidParticles* particles);

}  // namespace stoke
