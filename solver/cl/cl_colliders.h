// Moving and emitting colliders for the device solver (kernels/colliders.cl): the twins of
// SmokeSolver::updateColliders and applyColliderEmission. The colliders are posed and voxelised on
// the host (a skinned mesh becomes a signed distance field there, solver/sim/mesh_collider.h); the
// device gets the flags and the solid's face velocities, or an emitting collider's shell weights
// over its own box, and applies them to the fields.
#pragma once

#include <memory>
#include <vector>

#include "solver/cl/cl_grid.h"
#include "solver/core/cell_flags.h"
#include "solver/sim/collider.h"
#include "solver/sim/scene.h"

namespace stoke {

class ClColliders {
public:
    ClColliders(ClRuntime& rt, const GridSpec& grid);

    // Poses the colliders at t1Seconds after a substep of dtSeconds, voxelises them into *flags and
    // *solidVelocity (host mirrors, resized in place) and uploads both.
    void pose(const std::vector<std::unique_ptr<Collider>>& colliders, double t1Seconds, double dtSeconds,
              FlagGrid* flags, MacVelocity* solidVelocity, ClBytes* flagsDev, ClMac* solidDev);
    // Density, fuel and flame to 0 and temperature to ambientK in solid cells (fuel and flame both
    // or neither).
    void clearSolids(const ClBytes& flags, float ambientK, ClFloats* density, ClFloats* temperatureK,
                     ClFloats* fuel = nullptr, ClFloats* flame = nullptr);
    // applyColliderEmission on the device: the weights are computed on the host over each emitting
    // collider's box and only that box is uploaded. fuel may be null (no fire).
    void emit(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders, int frame, float dt,
              ClFloats* density, ClFloats* temperatureK, ClFloats* fuel);

private:
    ClRuntime& mRt;
    GridSpec mGrid;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mClear, mEmit;
    // The largest box so far: grown when a box needs more, so a run allocates a few times at most.
    std::vector<float> mWeights;
    ClFloats mWeightsDev;
};

}  // namespace stoke
