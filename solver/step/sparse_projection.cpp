#include "solver/step/sparse_projection.h"

#include <algorithm>
#include <cmath>

#include "solver/core/parallel.h"
#include "solver/step/pressure.h"

namespace stoke {

TiledProjection::TiledProjection() = default;
TiledProjection::~TiledProjection() = default;

SolveStats TiledProjection::project(const PressureSettings& settings, const GridSpec& grid,
                                    const DomainBoundary& boundary, const TileIndex& cells,
                                    const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity, float dt,
                                    TiledMac* vel, TiledField* pressure, const TiledField* target)
{
    if (cells.slotCount() == 0) return {};
    // The box of whole active tiles, and how much of it is active.
    size_t box = 1, boxCells = 1;
    for (int a = 0; a < 3; ++a) {
        int lo = cells.tiles(a), hi = 0;
        for (size_t s = 0; s < cells.slotCount(); ++s) {
            lo = std::min(lo, cells.coords(s)[size_t(a)]);
            hi = std::max(hi, cells.coords(s)[size_t(a)] + 1);
        }
        box *= size_t(hi - lo);
        boxCells *= size_t(std::min(grid.count(a), hi * cells.tile()) - lo * cells.tile());
    }
    const double fill = double(cells.slotCount()) / double(box);
    mOnTiles = (fill <= kBoxFill || boxCells > kBoxMaxCells) && TiledPoisson::solvable(grid, boundary, cells);
    if (mOnTiles)
        return mTiles.project(settings, grid, boundary, cells, flags, solidVelocity, dt, vel, pressure, target);
    // The dense solver is sized for its box: it is made again only when the box changes.
    if (mBox.fit(grid, cells) || !mSolver) mSolver = std::make_unique<PressureSolver>(mBox.grid());
    mBox.gatherFlags(cells, flags, &mFlags);
    mBox.gatherCells(*pressure, &mPressure);  // the warm start
    if (target) mBox.gatherCells(*target, &mTarget);
    mBox.gatherFaces(vel, &mVel);
    mBox.gatherFaces(solidVelocity, &mSolid);
    const SolveStats stats = mSolver->project(settings, mFlags, mBox.boundary(boundary), mSolid, dt, &mVel, &mPressure,
                                              target ? &mTarget : nullptr);
    mBox.scatterFaces(cells, mVel, vel);
    mBox.scatterCells(cells, mPressure, pressure);
    return stats;
}

double maxTiledDivergence(const GridSpec& g, const TileIndex& cells, const TiledArray<uint8_t>* flags,
                          const TiledMac& vel, const TiledField* prescribed)
{
    const TiledField &u = vel.component(0), &v = vel.component(1), &w = vel.component(2);
    std::vector<double> partial(cells.slotCount(), 0.0);
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        double m = 0.0;
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i) {
                    if (flags && isSolid(flags->at(i, j, k))) continue;
                    const double d = (double(u.at(i + 1, j, k)) - u.at(i, j, k) + v.at(i, j + 1, k) - v.at(i, j, k) +
                                      w.at(i, j, k + 1) - w.at(i, j, k)) /
                                     g.dx;
                    const double p = prescribed ? prescribed->at(i, j, k) : 0.0;
                    m = std::max(m, std::fabs(d - p));
                }
        partial[slot] = m;
    });
    double m = 0.0;
    for (double p : partial) m = std::max(m, p);
    return m;
}

void enforceTiledSolidVelocity(const GridSpec& g, const TiledArray<uint8_t>& flags, const TiledMac& solidVelocity,
                               TiledMac* vel)
{
    for (int a = 0; a < 3; ++a) {
        TiledField& dst = vel->component(a);
        const TiledField& solid = solidVelocity.component(a);
        const TileIndex& index = dst.index();
        const int n = g.count(a);
        forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
            float* t = dst.tile(slot);
            const float* s = solid.tile(slot);
            for (int k = k0; k < k0 + nk; ++k)
                for (int j = j0; j < j0 + nj; ++j)
                    for (int i = i0; i < i0 + ni; ++i) {
                        int lo[3] = {i, j, k}, hi[3] = {i, j, k};
                        lo[a] = std::max(lo[a] - 1, 0);
                        hi[a] = std::min(hi[a], n - 1);
                        if (isSolid(uint8_t(flags.at(lo[0], lo[1], lo[2]) | flags.at(hi[0], hi[1], hi[2])))) {
                            const size_t o = index.offsetInTile(i, j, k);
                            t[o] = s[o];
                        }
                    }
        });
    }
}

}  // namespace stoke
