// The pressure Poisson system of the sparse domain (issue 15) solved over its active tiles only:
// multigrid-preconditioned CG (McAdams, Sifakis and Teran 2010, as the dense solver, pressure.h)
// with the levels built over tiles. Level 0 is the active cell tiles; a level's coarse tile covers
// 2 x 2 x 2 of the finer level's tiles and is stored when any of them is. A cell is an unknown
// (fluid), solid (Neumann faces) or empty (Dirichlet, p = 0): every cell of an inactive tile is
// empty, which is the sparse domain's open border; a coarse cell is empty if any child is, else an
// unknown if any child is, else solid, as the dense levels coarsen. Transfers are piecewise
// constant (prolongation) and half its transpose (restriction, the scaling of the rediscretised
// coarse operator); red-black Gauss-Seidel smooths, red-black going down and black-red coming up,
// so the V-cycle is symmetric, as CG needs; the coarsest level takes a fixed number of symmetric
// sweeps. Memory grows with the active tiles: five floats and two bytes an active cell on level 0,
// about a seventh of that on the coarser levels.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "solver/core/boundary.h"
#include "solver/core/grid_spec.h"
#include "solver/core/tiled_mac.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/pressure_settings.h"

namespace stoke {

class TiledPoisson {
public:
    // Whether the system has a Dirichlet condition (an open domain face or an inactive tile): a
    // closed, wholly active domain is singular, which this solver does not take (the box solver
    // of sparse_projection.h, with its singular components, does).
    static bool solvable(const GridSpec& grid, const DomainBoundary& boundary, const TileIndex& cells);

    // Projects vel (m/s) over dt (s), as PressureSolver::project does: faces touching a solid take
    // solidVelocity's, wall and inflow faces of the domain their velocity's normal component; the
    // rest becomes divergence-free (or of divergence `target`, 1/s, where given). pressure
    // (kinematic, m^2/s^2) is the warm start and the result. flags/solidVelocity/target may be null.
    SolveStats project(const PressureSettings& settings, const GridSpec& grid, const DomainBoundary& boundary,
                       const TileIndex& cells, const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity,
                       float dt, TiledMac* vel, TiledField* pressure, const TiledField* target);

    struct Level {
        TileIndex index;
        std::array<int, 3> cells{};
        std::vector<uint8_t> kind;      // per pooled sample: kUnknown, kSolid, kEmpty, or kOutside
        std::vector<uint8_t> diagonal;  // non-Neumann faces of an unknown
        std::vector<float> x, b, r;
    };
    enum : uint8_t { kOutside = 0, kUnknown = 1, kSolid = 2, kEmpty = 3 };

private:
    void build(const GridSpec& grid, const DomainBoundary& boundary, const TileIndex& cells,
               const TiledArray<uint8_t>* flags);
    std::vector<Level> mLevels;
    std::array<bool, 6> mOpen{};
};

}  // namespace stoke
