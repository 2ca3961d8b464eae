// Advection of cell-centred scalars and of the MAC velocity itself through a MAC velocity field:
// semi-Lagrangian with an RK2 backtrace and trilinear sampling (Stam 1999), and MacCormack with
// the clamp to the neighbourhood's extrema of the first-order result (Selle et al. 2008).
#pragma once

#include <vector>

#include "solver/core/array3.h"
#include "solver/core/grid_spec.h"
#include "solver/core/mac_grid.h"
#include "solver/core/vec3.h"
#include "solver/step/advection_scheme.h"

namespace stoke {

// Trilinear interpolation of a cell-centred field at a world point; points outside the grid read
// the nearest boundary values.
float sampleCellCentred(const GridSpec& grid, const Array3f& field, const Vec3& world);

// Velocity (m/s) at a world point, each component interpolated from its own faces.
Vec3 sampleVelocity(const GridSpec& grid, const MacVelocity& vel, const Vec3& world);

// The instruction sets the advection sweeps can run on. Every set gives the same bits (the vector
// lanes repeat the scalar code's IEEE operations in its order), so the choice is speed alone.
enum class AdvectionKernels { Scalar, Sse2, Avx2 };

// The widest set this CPU runs.
AdvectionKernels bestAdvectionKernels();

// out[c][m] = field c trilinearly sampled at (gx[m], gy[m], gz[m]) (index space: sample n at n),
// for m < n and `count` <= 8 fields of one shape: the advection sweeps' row kernel, for a sweep
// with departure points of its own (the up-res one, solver/step/wavelet_turbulence.cpp). Gives
// sampleCellCentred's bits on any instruction set.
void sampleRow(AdvectionKernels kernels, const Array3f* const* fields, int count, const float* gx,
               const float* gy, const float* gz, int n, float* const* out);

// sampleRow for fields of which only a ring of `slots` z-slabs (a power of two) is stored, slab z in
// slot z mod slots from `rings[c]`, each of the whole field's nx x ny x nz shape.
void sampleRingRow(AdvectionKernels kernels, const float* const* rings, int count, int nx, int ny, int nz, int slots,
                   const float* gx, const float* gy, const float* gz, int n, float* const* out);

// out[m] = MacCormack's limited value from the forward result fwd, the source src, the backward
// result back and the bounds lo, hi (interp::macCormack), for m < n. out must not be an input (the
// last vector of a row may overlap the one before it).
void correctRow(AdvectionKernels kernels, const float* fwd, const float* src, const float* back, const float* lo,
                const float* hi, int n, float* out);

// The RK2 departure points (cell-index space) of cells i0 .. i0 + n - 1 of row (j, k) travelling
// through vel for s cells per (m/s): the sweeps' own, for a caller that samples them itself.
void departureRow(AdvectionKernels kernels, const MacVelocity& vel, float s, int j, int k, int i0, int n,
                  float* gx, float* gy, float* gz);

// Owns the scratch arrays advection needs so a step allocates nothing.
class Advector {
public:
    explicit Advector(const GridSpec& grid);

    // dst = src carried along vel for dt seconds. dst may be &src (advected in place).
    void advectScalar(AdvectionScheme scheme, const MacVelocity& vel, float dt, const Array3f& src,
                      Array3f* dst);

    // dst[f] = src[f] carried along vel for dt seconds, for every cell-centred field f, sharing one
    // backtrace and its trilinear weights between the fields. dst[f] may be src[f] (in place, so
    // that a field needs no copy); no other two fields may share storage. Gives each field the
    // bits advectScalar gives it.
    void advectScalars(AdvectionScheme scheme, const MacVelocity& vel, float dt,
                       const std::vector<const Array3f*>& src, const std::vector<Array3f*>& dst);

    // dst = vel carried along itself for dt seconds. dst must not alias vel.
    void advectVelocity(AdvectionScheme scheme, const MacVelocity& vel, float dt, MacVelocity* dst);

    // Selects the instruction set (tests compare them); false, changing nothing, where this CPU
    // lacks it. Grids the vector kernels cannot take (nx = 1) run the scalar code regardless.
    bool useKernels(AdvectionKernels kernels);
    AdvectionKernels kernels() const { return mKernels; }

private:
    struct Group;
    void semiLagrangianGroup(const Group& g);
    void macCormackGroup(const Group& g);
    void fallbackField(const Group& g, int field);
    template <int kAxis>
    void advectComponent(AdvectionScheme scheme, const MacVelocity& vel, float s, const Array3f& src,
                         Array3f* dst);

    GridSpec mGrid;
    AdvectionKernels mKernels;
    // MacCormack's intermediate fields (largest component size each); for scalar fields they hold
    // the rings of slabs the pipelined sweeps keep.
    Array3f mForward, mBackward;
};

}  // namespace stoke
