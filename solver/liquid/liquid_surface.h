// The liquid's surface as a level set built from its particles (Zhu and Bridson 2005): the
// distance to the kernel-weighted mean position of the nearby particles less the particle radius
// (the union of the particles' spheres where none is within the kernel), deep liquid cells set to
// the band's inside value so the sign is right far from the surface, then smoothed. Also
// the liquid's volume, from a smoothed Heaviside of that level set.
#pragma once

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/liquid/particle_bins.h"

namespace stoke {

// The sizes buildLiquidSurface works with for a particle radius (cells) and band (m): the radius
// r (m), the Zhu-Bridson kernel's radius R = max(2 dx, 2 r) (m), and the reach (cells) from a
// particle's cell within which it can change a cell's value.
struct SurfaceKernel {
    float radius = 0.f, kernelRadius = 0.f;
    int reachCells = 0;
};
SurfaceKernel surfaceKernel(const GridSpec& grid, float radiusCells, float band);

// phi (m, negative inside, clamped to +-band) at every cell centre. radiusCells: particle radius in
// cells; smoothing: passes of a 7-point average that keeps phi's sign in cells away from the surface.
// bins: the particles sorted by cell (particle_bins.h); each cell gathers the particles within
// reach in a fixed order, so the result is the same bytes for any thread count.
void buildLiquidSurface(const GridSpec& grid, const ParticleBins& bins, float radiusCells, int smoothing, float band,
                        Array3f* phi);
// The same, binning the particles itself.
void buildLiquidSurface(const GridSpec& grid, const LiquidParticles& particles, float radiusCells, int smoothing,
                        float band, Array3f* phi);

// The volume (m^3) inside the level set: sum of clamp(1/2 - phi / dx, 0, 1) dx^3.
double liquidVolume(const GridSpec& grid, const Array3f& phi);

}  // namespace stoke
