#include "solver/step/sparse_projection.h"

#include <algorithm>
#include <cmath>

#include "solver/core/parallel.h"
#include "solver/step/pressure.h"

namespace stoke {
namespace {

// Whether a cell (clamped into the grid) lies in an active tile.
bool activeCell(const TileIndex& cells, int i, int j, int k)
{
    return cells.inside(i, j, k) && cells.slotOfSample(i, j, k) >= 0;
}

}  // namespace

TiledProjection::TiledProjection() = default;
TiledProjection::~TiledProjection() = default;

SolveStats TiledProjection::project(const PressureSettings& settings, const GridSpec& grid,
                                    const DomainBoundary& boundary, const TileIndex& cells,
                                    const TiledArray<uint8_t>* flags, const TiledMac* solidVelocity, float dt,
                                    TiledMac* vel, TiledField* pressure, const TiledField* target)
{
    if (cells.slotCount() == 0) return {};
    if (TiledPoisson::solvable(grid, boundary, cells)) {
        mBoxGrid = GridSpec();
        return mTiles.project(settings, grid, boundary, cells, flags, solidVelocity, dt, vel, pressure, target);
    }
    // A closed, wholly active domain: the dense solver over the whole box, which removes the
    // singular components' means.
    // The box of whole active tiles, clipped to the grid.
    std::array<int, 3> lo{grid.nx, grid.ny, grid.nz}, hi{0, 0, 0};
    const int T = cells.tile();
    for (size_t s = 0; s < cells.slotCount(); ++s)
        for (size_t a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], cells.coords(s)[a] * T);
            hi[a] = std::max(hi[a], std::min(grid.count(int(a)), (cells.coords(s)[a] + 1) * T));
        }
    if (!mSolver || lo != mLo || hi != mHi) {
        mLo = lo;
        mHi = hi;
        mBoxGrid.nx = hi[0] - lo[0];
        mBoxGrid.ny = hi[1] - lo[1];
        mBoxGrid.nz = hi[2] - lo[2];
        mBoxGrid.dx = grid.dx;
        mBoxGrid.origin = grid.origin + Vec3(float(lo[0]), float(lo[1]), float(lo[2])) * grid.dx;
        mSolver = std::make_unique<PressureSolver>(mBoxGrid);
        mVel.resize(mBoxGrid);
        mSolid.resize(mBoxGrid);
        mFlags.resize(mBoxGrid.nx, mBoxGrid.ny, mBoxGrid.nz, 0);
        mPressure.resize(mBoxGrid.nx, mBoxGrid.ny, mBoxGrid.nz, 0.f);
    }
    const GridSpec& b = mBoxGrid;
    // The box's own faces: a domain face keeps its condition, the others are open (p = 0 beyond).
    DomainBoundary box = boundary;
    for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        const bool onDomain = f % 2 ? hi[size_t(axis)] == grid.count(axis) : lo[size_t(axis)] == 0;
        if (!onDomain) box.faces[size_t(f)] = FaceBoundary{BoundaryType::Open, false, Vec3()};
    }
    // Gather: flags, the warm start, the target divergence, the faces.
    parallelFor(b.nz, [&](int k) {
        for (int j = 0; j < b.ny; ++j)
            for (int i = 0; i < b.nx; ++i) {
                const int gi = lo[0] + i, gj = lo[1] + j, gk = lo[2] + k;
                const bool on = cells.slotOfSample(gi, gj, gk) >= 0;
                const bool solid = on && flags && isSolid(flags->at(gi, gj, gk));
                mFlags(i, j, k) = solid ? uint8_t(kCellSolid) : (on ? uint8_t(kCellFluid) : uint8_t(0));
                mPressure(i, j, k) = on ? pressure->at(gi, gj, gk) : 0.f;
            }
    });
    if (target) {
        mTarget.resize(b.nx, b.ny, b.nz, 0.f);
        parallelFor(b.nz, [&](int k) {
            for (int j = 0; j < b.ny; ++j)
                for (int i = 0; i < b.nx; ++i) mTarget(i, j, k) = target->at(lo[0] + i, lo[1] + j, lo[2] + k);
        });
    }
    for (int a = 0; a < 3; ++a) {
        Array3f& c = mVel.component(a);
        Array3f& sc = mSolid.component(a);
        const TiledField& src = vel->component(a);
        const TiledField* solid = solidVelocity ? &solidVelocity->component(a) : nullptr;
        parallelFor(c.nz(), [&](int k) {
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i) {
                    c(i, j, k) = src.at(lo[0] + i, lo[1] + j, lo[2] + k);
                    sc(i, j, k) = solid ? solid->at(lo[0] + i, lo[1] + j, lo[2] + k) : 0.f;
                }
        });
    }
    const SolveStats stats = mSolver->project(settings, mFlags, box, mSolid, dt, &mVel, &mPressure,
                                              target ? &mTarget : nullptr);
    // Scatter: every stored face from the box, or 0 where no active cell is beside it.
    for (int a = 0; a < 3; ++a) {
        TiledField& dst = vel->component(a);
        const TileIndex& index = dst.index();
        const Array3f& c = mVel.component(a);
        forEachTile(index, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
            float* t = dst.tile(slot);
            for (int k = k0; k < k0 + nk; ++k)
                for (int j = j0; j < j0 + nj; ++j)
                    for (int i = i0; i < i0 + ni; ++i) {
                        int m[3] = {i, j, k};
                        m[a] -= 1;
                        const bool beside = activeCell(cells, i, j, k) || activeCell(cells, m[0], m[1], m[2]);
                        const int bi = i - lo[0], bj = j - lo[1], bk = k - lo[2];
                        t[index.offsetInTile(i, j, k)] = beside ? c(bi, bj, bk) : 0.f;
                    }
        });
    }
    forEachTile(cells, [&](size_t slot, int i0, int j0, int k0, int ni, int nj, int nk) {
        float* t = pressure->tile(slot);
        for (int k = k0; k < k0 + nk; ++k)
            for (int j = j0; j < j0 + nj; ++j)
                for (int i = i0; i < i0 + ni; ++i)
                    t[cells.offsetInTile(i, j, k)] = mPressure(i - lo[0], j - lo[1], k - lo[2]);
    });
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
