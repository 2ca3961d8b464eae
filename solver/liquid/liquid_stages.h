// The FLIP/APIC liquid step as one stage list (solver/sim/stage.h): particles emitted, splatted to
// the MAC grid, cells classified liquid or air, the velocity extrapolated into the air and kept for
// FLIP, gravity, the level set and volume control, the ghost-fluid projection, the extrapolation
// again, grid to particles, the RK2 advance, the reseeding, the whitewater. The CPU backend (liquid_solver.h) and
// the OpenCL backend (solver/cl/cl_liquid_solver.h) implement LiquidStageOps.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "solver/sim/stage.h"

namespace stoke {

class LiquidStageOps {
public:
    virtual ~LiquidStageOps() = default;
    // Colliders posed and voxelised, the sources' particles emitted.
    virtual void sources(const StepContext& ctx) = 0;
    // Particles to the MAC faces (weighted average; APIC adds the affine part).
    virtual void p2g(const StepContext& ctx) = 0;
    // Cells holding a particle are liquid, the others air unless solid.
    virtual void classify(const StepContext& ctx) = 0;
    // The splatted velocity carried kLiquidExtrapolationLayers faces into the air.
    virtual void extrapolate(const StepContext& ctx) = 0;
    // The grid velocity kept for the FLIP update, then gravity on every face.
    virtual void gravity(const StepContext& ctx) = 0;
    // The level set the projection places the surface by, and the volume control's divergence.
    virtual void surface(const StepContext& ctx) = 0;
    // The ghost-fluid free-surface projection.
    virtual void project(const StepContext& ctx) = 0;
    // The projected velocity extrapolated into the air and the boundary faces set.
    virtual void extrapolateProjected(const StepContext& ctx) = 0;
    // Grid to particles: FLIP blended with PIC, or APIC.
    virtual void g2p(const StepContext& ctx) = 0;
    // RK2 through the grid, out of solids, held by walls, gone through open faces.
    virtual void advectParticles(const StepContext& ctx) = 0;
    // Crowded cells thinned, sparse deep cells topped up.
    virtual void reseed(const StepContext& ctx) = 0;
    // Spray, foam and bubbles made and moved (solver/liquid/whitewater.h); nothing without them.
    virtual void whitewater(const StepContext& ctx) = 0;
    virtual void finishStage() {}
    // The particles are scanned (kWritesParticles); a NaN in the grid reaches them in g2p.
    virtual void checkWrites(int frame, StageId stage, unsigned writes) const = 0;
};

constexpr size_t kLiquidStageCount = 12;
const std::array<Stage<LiquidStageOps>, kLiquidStageCount>& liquidStages();

// "frame F, stage S: liquid particle ID holds a NaN or Inf".
std::string invalidParticleMessage(int frame, StageId stage, uint32_t id);

}  // namespace stoke
