// The liquid's initial particles and the counter-based random numbers both backends jitter new
// particles with, so that the CPU and the OpenCL solvers seed, emit and reseed the same particles.
#pragma once

#include <cstdint>

#include "kernels/layout.h"
#include "kernels/random.h"
#include "solver/core/cell_flags.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/sim/scene.h"

namespace stoke {

// A uniform number in [0, 1) from (a, b, seed), the same on every run and device (kernels/random.h,
// which the OpenCL liquid's kernels include too).
inline float liquidUniform(uint32_t a, uint32_t b, uint32_t seed) { return stoke_uniform(a, b, seed); }

// The volume (m^3) a particle stands for when the liquid starts from nothing (emitters only): a
// cell's volume over particles_per_cell. A scene that seeds liquid measures it from the seeded
// level set instead (volumeControlDivergence), which absorbs the surface's offset from the particles.
inline double liquidNominalVolumePerParticle(const Scene& scene)
{
    const double dx = scene.grid.dx;
    return dx * dx * dx / double(scene.liquid.particlesPerCell > 0 ? scene.liquid.particlesPerCell : 1);
}

// The salts of the jitter of the particles source `source` emits and the reseeding adds in substep
// `step` (particle m of a cell takes salt + m, and + 3 m for the reseeding).
inline uint32_t liquidEmitSalt(uint64_t step, size_t source) { return uint32_t(step * 131 + source * 7919); }
inline uint32_t liquidReseedSalt(uint64_t step) { return uint32_t(step * 977); }

// The index box of the cells a liquid source may fill: those whose index range covers the shape's
// bounds, clamped to the grid (lo > hi on an axis it misses).
void liquidSourceCells(const GridSpec& grid, const Shape& shape, int lo[3], int hi[3]);

// Seeds the scene's liquid regions into `particles` (about particles_per_cell a cell, outside the
// solid cells of `flags`), ids from 0 in cell order; returns the next free id.
uint32_t seedLiquidRegions(const Scene& scene, const FlagGrid& flags, LiquidParticles* particles);

}  // namespace stoke
