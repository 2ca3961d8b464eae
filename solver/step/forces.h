// Body forces on the gas: buoyancy (Fedkiw, Stam and Jensen 2001, eq. 8) and vorticity
// confinement (same paper, eq. 11), integrated with forward Euler over dt into the MAC velocity.
#pragma once

#include "solver/core/array3.h"
#include "solver/core/cell_flags.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/vec3.h"

namespace stoke {

// f = (-alpha * density + beta * (T - T_ambient)) * up, in m/s^2, with `up` a unit vector
// (opposite to gravity). Sampled at each face from the two cells beside it.
void addBuoyancy(const GridSpec& grid, const FlagGrid& flags, const Array3f& density,
                 const Array3f& temperatureK, float ambientK, float alpha, float beta, const Vec3& up,
                 float dt, MacVelocity* vel);

// A uniform acceleration (m/s^2, e.g. gravity on a liquid) on every face: each component += g dt.
void addGravity(const Vec3& gravity, float dt, MacVelocity* vel);

// Scratch for vorticity confinement (cell-centred vorticity and its magnitude).
class VorticityConfinement {
public:
    explicit VorticityConfinement(const GridSpec& grid);
    // f = epsilon * dx * (N x omega), N = grad|omega| / |grad|omega||. No force in solid cells.
    // With `boostField` (fire's flame, 0..1) the strength of a cell is epsilon + boost * field, so
    // that the small curls of flames survive while the smoke above stays calm.
    // `scratch` (optional) lends four arrays of at least nx*ny*nz floats for the vorticity and its
    // magnitude (the solver's free velocity copy and a scalar), so the solver keeps no 16 bytes per
    // cell for them; without it the class allocates its own on first use.
    struct Scratch {
        float *wx = nullptr, *wy = nullptr, *wz = nullptr, *mag = nullptr;
    };
    void apply(const FlagGrid& flags, float epsilon, float dt, MacVelocity* vel, const Array3f* boostField = nullptr,
               float boost = 0.f, const Scratch* scratch = nullptr);

private:
    GridSpec mGrid;
    Array3f mWx, mWy, mWz, mMag;
};

}  // namespace stoke
