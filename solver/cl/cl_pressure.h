// Pressure projection on the device: multigrid-preconditioned conjugate gradients (McAdams,
// Sifakis and Teran 2010) with red-black Gauss-Seidel smoothing, honouring solid cells, walls,
// open and inflow faces as solver/step/pressure.cpp does, and deterministic reductions
// (cl_reduce.h). Vectors are float on the device; scalars (alpha, beta, norms) are double on the
// host. As on the CPU, the recursive residual's convergence is confirmed by the true residual
// b - A x, and groups of fluid cells no Dirichlet face reaches have their means removed (at most
// kMaxSealedRegions such groups; more is an error naming the count).
//
// The set-up is done on the host: the levels' programs and transfer tables once (they depend on the
// grid and the domain faces only), the cell kinds, diagonals, coarse cell kinds and sealed regions
// from the flags at construction and again by setFlags when moving colliders change them.
#pragma once

#include <memory>
#include <vector>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_reduce.h"
#include "solver/cl/cl_scratch.h"
#include "solver/core/boundary.h"
#include "solver/core/cell_flags.h"
#include "solver/sim/scene.h"
#include "solver/step/poisson_system.h"
#include "solver/step/pressure.h"

namespace stoke {

// The liquid's ghost-fluid free surface (solver/step/ghost_fluid.h) on top of the
// stair-step system the cell kinds give (air cells are Dirichlet): each liquid cell's diagonal
// grows by extraDiagonal (the sum of 1 / theta - 1 over its air faces) and each liquid-air face's
// pressure difference is scaled by faceScale (1 / theta; 1 elsewhere). The multigrid
// preconditioner's fine level smooths with the same diagonal; its coarse levels keep the
// stair-step operator.
struct ClGhostFluid {
    const ClFloats* extraDiagonal = nullptr;
    const ClMac* faceScale = nullptr;
};

class ClPressure {
public:
    static constexpr int kMaxSealedRegions = 32;
    static constexpr int kCoarsestSweeps = 24;

    // With `scratch`, the CG's float vectors (b, r, z, d, q) are its slots 0 to 4, borrowed for the
    // length of project(); without, its own.
    ClPressure(ClRuntime& rt, ClReducer& reducer, const GridSpec& grid, const FlagGrid& flags,
               const DomainBoundary& boundary, ClScratch* scratch = nullptr);
    ~ClPressure();

    // Re-derives everything the solve takes from the flags (the levels' cell bytes, the sealed
    // regions) when they differ from the last flags seen; returns whether they did. Allocates only
    // the first time they differ; throws SimulationError for more than kMaxSealedRegions sealed
    // regions.
    bool setFlags(const FlagGrid& flags);

    // Sets every prescribed face (ClPressure::project calls it first). solidVelocity is the solids'
    // face velocities, or ClMac::atRest's one-sample placeholder when every solid is at rest.
    void enforceBoundary(const ClBytes& flags, const ClMac& solidVelocity, ClMac* vel);

    // Projects vel over dt (s); `pressure` (kinematic, m^2/s^2) is the warm start and the result.
    // targetDivergence (1/s), where given, is the divergence the result must have.
    SolveStats project(const PressureSettings& settings, const ClBytes& flags, const ClMac& solidVelocity, float dt,
                       ClMac* vel, ClFloats* pressure, const ClFloats* targetDivergence = nullptr,
                       const ClGhostFluid* ghost = nullptr);

    int levelCount() const { return int(mLevels.size()); }

private:
    struct Level;
    // From mHostLevels[0]'s kinds: its diagonals, the coarse levels, the sealed regions; uploaded.
    void rebuildTopology();
    struct CgSystem;  // the one CG loop's view of this solver (cl_pressure.cpp)
    double precondition();
    void vcycle();
    void removeMeans(ClFloats* a);
    void removeMeansX();
    double trueResidual();

    ClRuntime& mRt;
    ClReducer& mReducer;
    GridSpec mGrid;
    DomainBoundary mBoundary;
    std::vector<std::unique_ptr<Level>> mLevels;  // 0 the fine grid
    std::vector<poisson::StencilGrid> mHostLevels;  // the levels' cell bytes on the host
    ClBytes mLabel;                                // sealed region + 1, 0 elsewhere
    std::vector<uint8_t> mHostLabel;               // mLabel's host view (its memory on a CPU device)
    // The flood fill's region per cell and its queue: freed after the first build, kept once the
    // flags have changed (moving colliders rebuild every substep).
    std::vector<int8_t> mRegion;
    std::vector<uint32_t> mQueue;
    int mBuilds = 0;
    std::vector<double> mRegionCells;
    ClFloats mMeans;
    ClFloats mB, mR, mZ, mD, mQ;
    ClBuffer<double> mX;  // the solution p dt / dx, stoke_xreal (double with fp64, else float) on the device
    cl::Kernel mRhs, mApply, mTrueResidual, mUpdate, mDirection, mSubMeans, mSubMeansX, mToX, mToP;
    cl::Kernel mEnforce[3], mGradient[3], mGhostGradient[3], mAddExtra, mSubtractExtraX;
    cl::Kernel mGhostScale, mGhostColour, mGhostResidual;  // the fine level's smoother with the ghost diagonal
    const ClGhostFluid* mGhost = nullptr;                   // during project()
};

}  // namespace stoke
