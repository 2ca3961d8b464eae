// The device pressure projection; see cl_pressure.h. The host builds the levels once: the per-axis
// transfer tables and a program compiled for each level's size. Each level's cell bytes (kind and
// diagonal, poisson::StencilGrid's encoding and computeDiagonals) and the sealed regions are
// derived from the flags on the host, again whenever the flags change (setFlags).
#include "solver/cl/cl_pressure.h"
#include "solver/step/conjugate_gradient.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "kernels/layout.h"
#include "solver/core/errors.h"
#include "solver/step/poisson_system.h"

namespace stoke {

static_assert(STOKE_POISSON_DIAGONAL_BITS == poisson::kDiagonalBits && STOKE_POISSON_UNKNOWN == poisson::kUnknownBit &&
                  STOKE_POISSON_DIRICHLET == poisson::kDirichletBit && STOKE_POISSON_SOLID == poisson::kSolidBit,
              "kernels/layout.h and solver/step/poisson_system.h disagree on the cell byte");

namespace {

constexpr int kCoarsestSize = 4;  // as the CPU multigrid: the coarsest level is at most 4 a side

uint8_t kindOf(uint8_t flag)
{
    if (flag & kCellSolid) return poisson::kSolidBit;
    if (flag & kCellFluid) return poisson::kUnknownBit;
    return poisson::kDirichletBit;
}

// Per-axis transfer between nFine fine cells and nCoarse = (nFine + 1) / 2 coarse cells: coarse
// cell I has the fine children 2I and 2I + 1. A fine cell interpolates 3/4 of its parent and 1/4 of
// the parent's neighbour on its side; beyond the domain a Neumann face extends the parent (weight
// 1) and a Dirichlet face reads the ghost's zero (3/4 alone).
struct AxisTables {
    std::vector<cl_int2> pc;
    std::vector<cl_float2> pw;
    std::vector<cl_int4> rf;
    std::vector<cl_float4> rw;

    void build(int nFine, int nCoarse, bool lowDirichlet, bool highDirichlet)
    {
        pc.assign(size_t(nFine), cl_int2{{0, 0}});
        pw.assign(size_t(nFine), cl_float2{{0.f, 0.f}});
        for (int i = 0; i < nFine; ++i) {
            if (nFine == 1) {
                pw[0] = cl_float2{{1.f, 0.f}};
                break;
            }
            const int parent = i >> 1;
            int other = (i & 1) ? parent + 1 : parent - 1;
            float wp = 0.75f, wo = 0.25f;
            if (other < 0 || other >= nCoarse) {
                const bool dirichlet = other < 0 ? lowDirichlet : highDirichlet;
                other = parent;
                wp = dirichlet ? 0.75f : 1.f;
                wo = 0.f;
            }
            pc[size_t(i)] = cl_int2{{parent, other}};
            pw[size_t(i)] = cl_float2{{wp, wo}};
        }
        rf.assign(size_t(nCoarse), cl_int4{{0, 0, 0, 0}});
        rw.assign(size_t(nCoarse), cl_float4{{0.f, 0.f, 0.f, 0.f}});
        std::vector<int> used(size_t(nCoarse), 0);
        auto add = [&](int coarse, int fine, float w) {
            if (w == 0.f) return;
            int& u = used[size_t(coarse)];
            if (u >= 4) throw SimulationError("OpenCL pressure: a coarse cell with more than 4 children");
            rf[size_t(coarse)].s[u] = fine;
            rw[size_t(coarse)].s[u] = w;
            ++u;
        };
        for (int i = 0; i < nFine; ++i) {
            add(pc[size_t(i)].s[0], i, pw[size_t(i)].s[0]);
            add(pc[size_t(i)].s[1], i, pw[size_t(i)].s[1]);
        }
    }
};

template <typename T>
ClBuffer<T> uploaded(ClRuntime& rt, const std::vector<T>& host)
{
    ClBuffer<T> b(rt, host.size());
    b.upload(rt, host.data());
    return b;
}

}  // namespace

struct ClPressure::Level {
    int nx = 0, ny = 0, nz = 0;
    size_t count = 0;
    ClBytes type;
    ClFloats b, x, res;  // unused on level 0, which works on CG's r, z and q
    std::unique_ptr<ClProgram> program;
    cl::Kernel scale, colour, residual, coarsest, restrict_, prolong;
    // Transfers from the level above (finer) to this one.
    ClBuffer<cl_int2> pc[3];
    ClBuffer<cl_float2> pw[3];
    ClBuffer<cl_int4> rf[3];
    ClBuffer<cl_float4> rw[3];
    float restrictScale = 0.5f;
    cl::NDRange range() const { return cl::NDRange(size_t(nx), size_t(ny), size_t(nz)); }
};

ClPressure::ClPressure(ClRuntime& rt, ClReducer& reducer, const GridSpec& grid, const FlagGrid& flags,
                       const DomainBoundary& boundary, ClScratch* scratch)
    : mRt(rt), mReducer(reducer), mGrid(grid), mBoundary(boundary)
{
    // The levels' sizes: halve until at most kCoarsestSize a side.
    std::vector<poisson::StencilGrid>& grids = mHostLevels;
    grids.resize(1);
    grids[0].resize(grid.nx, grid.ny, grid.nz);
    for (int f = 0; f < 6; ++f) grids[0].openFace[size_t(f)] = boundary.faces[size_t(f)].type == BoundaryType::Open;
    while (std::max({grids.back().nx, grids.back().ny, grids.back().nz}) > kCoarsestSize) {
        const poisson::StencilGrid& f = grids.back();
        poisson::StencilGrid c;
        c.resize((f.nx + 1) / 2, (f.ny + 1) / 2, (f.nz + 1) / 2);
        c.openFace = f.openFace;
        grids.push_back(std::move(c));
    }

    const size_t n = grid.cellCount();
    ClFloats* vectors[5] = {&mB, &mR, &mZ, &mD, &mQ};
    for (size_t v = 0; v < 5; ++v) *vectors[v] = scratch ? scratch->slot(v, n) : ClFloats(rt, n);
    mX = ClBuffer<double>(rt, n);
    for (size_t l = 0; l < grids.size(); ++l) {
        const poisson::StencilGrid& g = grids[l];
        auto level = std::make_unique<Level>();
        level->nx = g.nx;
        level->ny = g.ny;
        level->nz = g.nz;
        level->count = g.count();
        level->type = ClBytes(rt, g.count());
        ClDefines defs = gridDefines(g.nx, g.ny, g.nz);
        std::vector<std::string> files = {"pressure.cl"};
        if (l == 0) {
            files.push_back("divergence.cl");
            files.push_back("projection.cl");
        } else {
            const poisson::StencilGrid& f = grids[l - 1];
            defs.set("STOKE_FNX", f.nx).set("STOKE_FNY", f.ny).set("STOKE_FNZ", f.nz);
            files.push_back("multigrid.cl");
            level->b = ClFloats(rt, g.count());
            level->x = ClFloats(rt, g.count());
            level->res = ClFloats(rt, g.count());
            const int nf[3] = {f.nx, f.ny, f.nz}, nc[3] = {g.nx, g.ny, g.nz};
            for (int a = 0; a < 3; ++a) {
                AxisTables t;
                t.build(nf[a], nc[a], g.openFace[size_t(2 * a)], g.openFace[size_t(2 * a + 1)]);
                level->pc[a] = uploaded(rt, t.pc);
                level->pw[a] = uploaded(rt, t.pw);
                level->rf[a] = uploaded(rt, t.rf);
                level->rw[a] = uploaded(rt, t.rw);
            }
            // The coarse equation scaled like the fine one (A_2h = (2h)^-2 L_2h; restriction by
            // P^T over the children's count): 4 / 8 in 3D, doubled per axis not coarsened.
            level->restrictScale = 0.5f * (f.nx == 1 ? 2.f : 1.f) * (f.ny == 1 ? 2.f : 1.f) * (f.nz == 1 ? 2.f : 1.f);
        }
        level->program = std::make_unique<ClProgram>(rt, files, defs);
        level->scale = level->program->kernel("smooth_scale");
        level->colour = level->program->kernel("smooth_colour");
        level->residual = level->program->kernel("stencil_residual");
        level->coarsest = level->program->kernel("coarsest_solve");
        if (l > 0) {
            level->restrict_ = level->program->kernel("mg_restrict");
            level->prolong = level->program->kernel("mg_prolong");
        }
        mLevels.push_back(std::move(level));
    }
    const ClProgram& fine = *mLevels[0]->program;
    mRhs = fine.kernel("pressure_rhs");
    mApply = fine.kernel("stencil_apply");
    mTrueResidual = fine.kernel("true_residual");
    mSubMeansX = fine.kernel("subtract_means_x");
    mUpdate = fine.kernel("cg_update");
    mDirection = fine.kernel("cg_direction");
    mSubMeans = fine.kernel("subtract_means");
    mToX = fine.kernel("pressure_to_x");
    mToP = fine.kernel("x_to_pressure");
    const char* enforce[3] = {"enforce_u", "enforce_v", "enforce_w"};
    const char* gradient[3] = {"subtract_gradient_u", "subtract_gradient_v", "subtract_gradient_w"};
    const char* ghostGradient[3] = {"subtract_gradient_ghost_u", "subtract_gradient_ghost_v",
                                    "subtract_gradient_ghost_w"};
    for (int a = 0; a < 3; ++a) {
        mEnforce[a] = fine.kernel(enforce[a]);
        mGradient[a] = fine.kernel(gradient[a]);
        mGhostGradient[a] = fine.kernel(ghostGradient[a]);
    }
    mAddExtra = fine.kernel("add_extra_diagonal");
    mGhostScale = fine.kernel("smooth_scale_ghost");
    mGhostColour = fine.kernel("smooth_colour_ghost");
    mGhostResidual = fine.kernel("stencil_residual_ghost");
    mSubtractExtraX = fine.kernel("subtract_extra_diagonal_x");

    // The flood fill's storage, sized once so that setFlags allocates nothing.
    mHostLabel.assign(n, 0);
    mLabel = ClBytes(rt, n, mHostLabel.data());
    mMeans = ClFloats(rt, kMaxSealedRegions);
    mRegionCells.reserve(kMaxSealedRegions);
    for (size_t c = 0; c < n; ++c) grids[0].type[c] = kindOf(flags[c]);
    rebuildTopology();
}

bool ClPressure::setFlags(const FlagGrid& flags)
{
    poisson::StencilGrid& g = mHostLevels[0];
    if (flags.nx() != g.nx || flags.ny() != g.ny || flags.nz() != g.nz)
        throw SimulationError("OpenCL pressure: the flags' grid does not match the solver's");
    uint8_t diff = 0;
    for (size_t c = 0; c < g.count(); ++c) {
        const uint8_t kind = kindOf(flags[c]);
        diff |= uint8_t((g.type[c] & poisson::kKindBits) ^ kind);
        g.type[c] = uint8_t((g.type[c] & poisson::kDiagonalBits) | kind);
    }
    if (diff == 0) return false;
    rebuildTopology();
    return true;
}

void ClPressure::rebuildTopology()
{
    // The fine level's kinds are set; its diagonals, then the coarse levels. A coarse cell is
    // Dirichlet if any child is, else fluid if any child is, else solid.
    std::vector<poisson::StencilGrid>& grids = mHostLevels;
    grids[0].computeDiagonals();
    for (size_t l = 1; l < grids.size(); ++l) {
        const poisson::StencilGrid& f = grids[l - 1];
        poisson::StencilGrid& c = grids[l];
        for (int K = 0; K < c.nz; ++K)
            for (int J = 0; J < c.ny; ++J)
                for (int I = 0; I < c.nx; ++I) {
                    uint8_t kinds = 0;
                    for (int dk = 0; dk < 2; ++dk)
                        for (int dj = 0; dj < 2; ++dj)
                            for (int di = 0; di < 2; ++di) {
                                const int i = 2 * I + di, j = 2 * J + dj, k = 2 * K + dk;
                                if (i < f.nx && j < f.ny && k < f.nz)
                                    kinds |= uint8_t(f.type[f.rowOffset(j, k) + size_t(i)] & poisson::kKindBits);
                            }
                    c.type[c.rowOffset(J, K) + size_t(I)] =
                        (kinds & poisson::kDirichletBit) ? poisson::kDirichletBit
                                                         : ((kinds & poisson::kUnknownBit) ? poisson::kUnknownBit
                                                                                           : poisson::kSolidBit);
                }
        c.computeDiagonals();
    }
    for (size_t l = 0; l < grids.size(); ++l) mLevels[l]->type.upload(mRt, grids[l].type.data());

    // Sealed regions: groups of fluid cells that no Dirichlet condition reaches (a closed box, a
    // pocket behind a collider), found by a flood fill from the Dirichlet boundary.
    const poisson::StencilGrid& g = grids[0];
    const size_t n = g.count();
    std::vector<int8_t>& region = mRegion;  // -2: reached from a Dirichlet face, -1: not yet
    region.assign(n, -1);
    mQueue.reserve(n);
    mRegionCells.clear();
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    auto unknown = [&](size_t c) { return (g.type[c] & poisson::kUnknownBit) != 0; };
    auto touchesDirichlet = [&](int i, int j, int k) {
        const int p[3] = {i, j, k}, sz[3] = {nx, ny, nz};
        for (int a = 0; a < 3; ++a)
            for (int side = 0; side < 2; ++side) {
                int q[3] = {p[0], p[1], p[2]};
                q[a] += side ? 1 : -1;
                if (q[a] < 0 || q[a] >= sz[a]) {
                    if (g.openFace[size_t(2 * a + side)]) return true;
                    continue;
                }
                if (g.type[g.rowOffset(q[1], q[2]) + size_t(q[0])] & poisson::kDirichletBit) return true;
            }
        return false;
    };
    // Breadth first, the queue a vector read from its front (each cell enters it at most once).
    auto flood = [&](size_t start, int id) {
        region[start] = int8_t(id);
        mQueue.clear();
        mQueue.push_back(uint32_t(start));
        for (size_t head = 0; head < mQueue.size(); ++head) {
            const size_t c = mQueue[head];
            const int i = int(c % size_t(nx)), j = int((c / size_t(nx)) % size_t(ny)),
                      k = int(c / (size_t(nx) * size_t(ny)));
            const int p[3] = {i, j, k}, sz[3] = {nx, ny, nz};
            for (int a = 0; a < 3; ++a)
                for (int side = 0; side < 2; ++side) {
                    int q[3] = {p[0], p[1], p[2]};
                    q[a] += side ? 1 : -1;
                    if (q[a] < 0 || q[a] >= sz[a]) continue;
                    const size_t m = g.rowOffset(q[1], q[2]) + size_t(q[0]);
                    if (!unknown(m) || region[m] != -1) continue;
                    region[m] = int8_t(id);
                    mQueue.push_back(uint32_t(m));
                }
        }
        return double(mQueue.size());
    };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t c = g.rowOffset(j, k) + size_t(i);
                if (unknown(c) && region[c] == -1 && touchesDirichlet(i, j, k)) flood(c, -2);
            }
    for (size_t c = 0; c < n; ++c) {
        if (!unknown(c) || region[c] != -1) continue;
        if (int(mRegionCells.size()) == kMaxSealedRegions)
            throw SimulationError("OpenCL pressure: the scene has more than " + std::to_string(kMaxSealedRegions) +
                                  " sealed fluid regions (no open face or empty cell reaches them); the OpenCL "
                                  "backend supports at most that many");
        mRegionCells.push_back(flood(c, int(mRegionCells.size())));
    }
    mRt.finish();  // mHostLabel is mLabel's memory on a CPU device: no kernel may be reading it
    for (size_t c = 0; c < n; ++c) mHostLabel[c] = region[c] >= 0 ? uint8_t(region[c] + 1) : 0;
    mLabel.upload(mRt, mHostLabel.data());
    if (++mBuilds == 1) {
        std::vector<int8_t>().swap(mRegion);
        std::vector<uint32_t>().swap(mQueue);
    }
}

ClPressure::~ClPressure() = default;

void ClPressure::enforceBoundary(const ClBytes& flags, const ClMac& solid, ClMac* vel)
{
    for (int a = 0; a < 3; ++a) {
        const FaceBoundary& lo = mBoundary.face(a, false);
        const FaceBoundary& hi = mBoundary.face(a, true);
        const size_t faces = faceCount(mGrid, a);
        const bool moves = solid.component(a).count() == faces;
        if (!moves && solid.component(a).count() > 1)
            throw std::invalid_argument("OpenCL pressure: the solid velocity's component " + std::to_string(a) +
                                        " has " + std::to_string(solid.component(a).count()) + " samples, not " +
                                        std::to_string(faces) + " (or one, for solids at rest)");
        launch(mRt, mEnforce[a], faceRange(mGrid, a), vel->component(a).get(), solid.component(a).get(), flags.get(),
               cl_int(mBoundary.isPrescribed(a, false)), cl_int(mBoundary.isPrescribed(a, true)), lo.velocity[a],
               hi.velocity[a], cl_int(moves ? 1 : 0));
    }
}

void ClPressure::removeMeans(ClFloats* a)
{
    if (mRegionCells.empty()) return;
    const size_t n = mGrid.cellCount();
    std::vector<float> means(kMaxSealedRegions, 0.f);
    for (size_t c = 0; c < mRegionCells.size(); ++c)
        means[c] = float(mReducer.maskedSum(*a, mLabel, int(c) + 1, n) / mRegionCells[c]);
    mMeans.upload(mRt, means.data());
    launch(mRt, mSubMeans, cl::NDRange(n), a->get(), mLabel.get(), mMeans.get());
}

void ClPressure::removeMeansX()
{
    if (mRegionCells.empty()) return;
    const size_t n = mGrid.cellCount();
    std::vector<float> means(kMaxSealedRegions, 0.f);
    for (size_t c = 0; c < mRegionCells.size(); ++c)
        means[c] = float(mReducer.maskedSumX(mX.get(), mLabel, int(c) + 1, n) / mRegionCells[c]);
    mMeans.upload(mRt, means.data());
    launch(mRt, mSubMeansX, cl::NDRange(n), mX.get(), mLabel.get(), mMeans.get());
}

void ClPressure::vcycle()
{
    // Level 0 smooths z against r with q as the residual's scratch (CG recomputes q afterwards).
    const size_t L = mLevels.size();
    auto bOf = [&](size_t l) -> ClFloats& { return l == 0 ? mR : mLevels[l]->b; };
    auto xOf = [&](size_t l) -> ClFloats& { return l == 0 ? mZ : mLevels[l]->x; };
    auto resOf = [&](size_t l) -> ClFloats& { return l == 0 ? mQ : mLevels[l]->res; };
    const cl::Buffer* extra = mGhost ? &mGhost->extraDiagonal->get() : nullptr;
    auto half = [&](size_t l, int colour) {
        Level& lv = *mLevels[l];
        if (l == 0 && extra) {
            launch(mRt, mGhostColour, cl::NDRange(size_t((lv.nx + 1) / 2), size_t(lv.ny), size_t(lv.nz)), bOf(l).get(),
                   lv.type.get(), xOf(l).get(), cl_int(colour), *extra);
            return;
        }
        const cl::NDRange range = mRt.rows() ? cl::NDRange(size_t(lv.ny), size_t(lv.nz))
                                             : cl::NDRange(size_t((lv.nx + 1) / 2), size_t(lv.ny), size_t(lv.nz));
        launch(mRt, lv.colour, range, bOf(l).get(),
               lv.type.get(), xOf(l).get(), cl_int(colour));
    };
    for (size_t l = 0; l + 1 < L; ++l) {
        Level& lv = *mLevels[l];
        // Red from zero (x = b / diag), black, red, black.
        if (l == 0 && extra)
            launch(mRt, mGhostScale, cl::NDRange(lv.count), bOf(l).get(), lv.type.get(), xOf(l).get(), *extra);
        else
            launch(mRt, lv.scale, cl::NDRange(lv.count), bOf(l).get(), lv.type.get(), xOf(l).get());
        half(l, 1);
        half(l, 0);
        half(l, 1);
        if (l == 0 && extra)
            launch(mRt, mGhostResidual, cl::NDRange(size_t(lv.nx), size_t(lv.ny), size_t(lv.nz)), bOf(l).get(),
                   xOf(l).get(), lv.type.get(), resOf(l).get(), *extra);
        else
            launch(mRt, lv.residual, mRt.samples(lv.nx, lv.ny, lv.nz), bOf(l).get(), xOf(l).get(), lv.type.get(),
                   resOf(l).get());
        Level& c = *mLevels[l + 1];
        launch(mRt, c.restrict_, mRt.samples(c.nx, c.ny, c.nz), resOf(l).get(), c.type.get(), c.b.get(), c.rf[0].get(),
               c.rw[0].get(), c.rf[1].get(), c.rw[1].get(), c.rf[2].get(), c.rw[2].get(), c.restrictScale);
    }
    Level& last = *mLevels[L - 1];
    launch(mRt, last.coarsest, cl::NDRange(1), bOf(L - 1).get(), last.type.get(), xOf(L - 1).get(),
           cl_int(kCoarsestSweeps));
    for (size_t l = L - 1; l-- > 0;) {
        Level& lv = *mLevels[l];
        Level& c = *mLevels[l + 1];
        launch(mRt, c.prolong, mRt.samples(lv.nx, lv.ny, lv.nz), xOf(l + 1).get(), lv.type.get(), xOf(l).get(),
               c.pc[0].get(), c.pw[0].get(), c.pc[1].get(), c.pw[1].get(), c.pc[2].get(), c.pw[2].get());
        // The mirror image of the way down: black, red, black, red.
        half(l, 1);
        half(l, 0);
        half(l, 1);
        half(l, 0);
    }
}

double ClPressure::precondition()
{
    const size_t n = mGrid.cellCount();
    removeMeans(&mR);
    vcycle();
    removeMeans(&mZ);
    return mReducer.dot(mR, mZ, n);
}

double ClPressure::trueResidual()
{
    const size_t n = mGrid.cellCount();
    launch(mRt, mTrueResidual, mRt.samples(mGrid.nx, mGrid.ny, mGrid.nz), mB.get(), mX.get(), mLevels[0]->type.get(),
           mR.get());
    if (mGhost) launch(mRt, mSubtractExtraX, cl::NDRange(n), mR.get(), mX.get(), mGhost->extraDiagonal->get());
    return mReducer.dot(mR, mR, n);
}

// The device Poisson system for the one CG loop (solver/step/conjugate_gradient.h): each call a few
// kernels and, for the dot products, one reduction read back.
struct ClPressure::CgSystem {
    ClPressure& m;
    const ClGhostFluid* ghost;

    size_t cells() const { return m.mGrid.cellCount(); }
    std::array<double, 2> start()
    {
        const double bb = m.mReducer.dot(m.mB, m.mB, cells());
        if (!std::isfinite(bb)) return {bb, 0.0};
        return {bb, m.trueResidual()};
    }
    void resetSolution() { m.mX.fill(m.mRt, 0.0); }
    double trueResidual() { return m.trueResidual(); }
    double precondition() { return m.precondition(); }
    void restartDirection() { m.mD.copyFrom(m.mRt, m.mZ); }
    double applyOperator()
    {
        const GridSpec& g = m.mGrid;
        launch(m.mRt, m.mApply, m.mRt.samples(g.nx, g.ny, g.nz), m.mD.get(), m.mLevels[0]->type.get(), m.mQ.get());
        if (ghost)
            launch(m.mRt, m.mAddExtra, cl::NDRange(cells()), m.mQ.get(), m.mD.get(), ghost->extraDiagonal->get());
        return m.mReducer.dot(m.mD, m.mQ, cells());
    }
    double update(double alpha)
    {
        launch(m.mRt, m.mUpdate, cl::NDRange(cells()), m.mX.get(), m.mR.get(), m.mD.get(), m.mQ.get(), float(alpha));
        return m.mReducer.dot(m.mR, m.mR, cells());
    }
    void direction(float beta) { launch(m.mRt, m.mDirection, cl::NDRange(cells()), m.mD.get(), m.mZ.get(), beta); }
};

SolveStats ClPressure::project(const PressureSettings& settings, const ClBytes& flags, const ClMac& solid, float dt,
                               ClMac* vel, ClFloats* pressure, const ClFloats* target, const ClGhostFluid* ghost)
{
    if (!(dt > 0.f) || !std::isfinite(dt))
        throw SimulationError("pressure projection: dt must be a positive number of seconds, got " +
                              std::to_string(dt));
    if (!(settings.tolerance > 0.0) || settings.maxIterations < 0)
        throw SimulationError("pressure projection: the tolerance must be > 0 and maxIterations >= 0");
    const size_t n = mGrid.cellCount();
    const ClBytes& type = mLevels[0]->type;
    // The fine level's smoother reads the ghost terms during this solve only.
    struct GhostScope {
        const ClGhostFluid*& slot;
        ~GhostScope() { slot = nullptr; }
    } scope{mGhost};
    mGhost = ghost;
    enforceBoundary(flags, solid, vel);

    launch(mRt, mRhs, cellRange(mGrid), vel->u.get(), vel->v.get(), vel->w.get(), type.get(),
           target ? target->get() : mB.get(), cl_int(target ? 1 : 0), mGrid.dx, mB.get());
    removeMeans(&mB);
    const double toX = double(dt) / double(mGrid.dx);
    launch(mRt, mToX, cl::NDRange(n), pressure->get(), type.get(), float(toX), mX.get());
    removeMeansX();
    CgSystem system{*this, ghost};
    const SolveStats stats =
        solveConjugateGradient(system, settings.tolerance, settings.maxIterations, "pressure projection");
    removeMeansX();
    for (int a = 0; a < 3; ++a) {
        const cl_int lowSet = mBoundary.isPrescribed(a, false), highSet = mBoundary.isPrescribed(a, true);
        if (ghost)
            launch(mRt, mGhostGradient[a], faceRange(mGrid, a), vel->component(a).get(), mX.get(), type.get(), lowSet,
                   highSet, ghost->faceScale->component(a).get());
        else
            launch(mRt, mGradient[a], faceRange(mGrid, a), vel->component(a).get(), mX.get(), type.get(), lowSet,
                   highSet);
    }
    launch(mRt, mToP, cl::NDRange(n), mX.get(), float(1.0 / toX), pressure->get());
    return stats;
}

}  // namespace stoke
