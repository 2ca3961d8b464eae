// Particle-to-grid and grid-to-particle transfers on the MAC grid (Zhu and Bridson 2005; Bridson,
// ch. 7): each velocity component is splatted to its faces with trilinear weights and normalised
// by the summed weights; the particles read the grid back with the same weights, as PIC (the new
// grid velocity) blended with FLIP (their own velocity plus the grid's change).
#pragma once

#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/liquid/liquid_particles.h"
#include "solver/liquid/particle_bins.h"

namespace stoke {

// vel <- the weighted average of the particles' velocities at each face; faces no particle
// reaches get 0 and weight 0. weights (optional) receives the summed weights per face. bins: the
// particles sorted by cell (particle_bins.h); each face's sum runs in a fixed order, so the result
// is the same bytes for any thread count. affine: APIC, each particle's velocity at the face is
// v_p + C_p (x_face - x_p).
void particlesToGrid(const GridSpec& grid, const LiquidParticles& particles, const ParticleBins& bins,
                     MacVelocity* vel, MacVelocity* weights = nullptr, bool affine = false);
// The same, binning the particles itself.
void particlesToGrid(const GridSpec& grid, const LiquidParticles& particles, MacVelocity* vel,
                     MacVelocity* weights = nullptr, bool affine = false);

// Cells holding a particle become liquid (kCellFluid), the others air (0); solid cells are kept.
void classifyLiquidCells(const GridSpec& grid, const ParticleBins& bins, FlagGrid* flags);

// APIC's grid-to-particle transfer: v_p = sum w u, C_p = sum grad(w) u per component (exact for
// a linear field, so a rigid rotation is kept).
void gridToParticlesApic(const GridSpec& grid, const MacVelocity& vel, LiquidParticles* particles);

// Trilinear sample of the MAC field at a world point (each component on its own staggered lattice,
// clamped at the domain).
Vec3 sampleMac(const GridSpec& grid, const MacVelocity& vel, const Vec3& world);

// v_p <- flipRatio (v_p + u_new(x_p) - u_old(x_p)) + (1 - flipRatio) u_new(x_p).
void gridToParticles(const GridSpec& grid, const MacVelocity& before, const MacVelocity& after, float flipRatio,
                     LiquidParticles* particles);

}  // namespace stoke
