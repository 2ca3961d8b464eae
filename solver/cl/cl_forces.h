// Body forces on the device (kernels/forces.cl, kernels/vorticity.cl): buoyancy and vorticity
// confinement, the twins of addBuoyancy and VorticityConfinement (solver/step/forces.h).
#pragma once

#include <memory>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_scratch.h"
#include "solver/core/vec3.h"

namespace stoke {

class ClForces {
public:
    // With `scratch`, the vorticity fields are its slots 0 to 3 (borrowed: dead outside the
    // forces); without, its own.
    ClForces(ClRuntime& rt, const GridSpec& grid, ClScratch* scratch = nullptr);

    void addBuoyancy(const ClBytes& flags, const ClFloats& density, const ClFloats& temperatureK, float ambientK,
                     float alpha, float beta, const Vec3& up, float dt, ClMac* vel);
    // With boostField (fire's flame, 0..1) a cell's strength is epsilon + boost * field, as
    // VorticityConfinement::apply (solver/step/forces.h).
    void confineVorticity(const ClBytes& flags, float epsilon, float dt, ClMac* vel,
                          const ClFloats* boostField = nullptr, float boost = 0.f);

private:
    // The launch range over component axis's faces: one per face, or per face row on CPU devices.
    cl::NDRange faceRows(int axis) const;
    ClRuntime& mRt;
    GridSpec mGrid;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mBuoyancy[3], mFaceForce[3], mCurl, mForce;
    ClFloats mWx, mWy, mWz, mMag;
};

}  // namespace stoke
