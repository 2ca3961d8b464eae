// Pressure projection on the MAC grid with voxelised solids (Bridson, "Fluid Simulation for
// Computer Graphics", 2nd ed., ch. 5), solved by conjugate gradients preconditioned either by one
// multigrid V-cycle (McAdams, Sifakis and Teran 2010) or by MIC(0).
//
// Unknowns are the fluid cells. Faces to solid cells and wall or inflow domain faces are Neumann
// (their velocity is prescribed); open domain faces have p = 0 in the ghost cell beyond
// (Dirichlet), and so do cells that are neither fluid nor solid, taken as empty air as for liquids
// (a gas simulation has none). The solver works with x = p dt / dx (m/s), for which the scaled
// system is L x = b with b = -dx div u* (the net inflow of the cell, m/s) and the update is
// u -= x_plus - x_minus on every face whose velocity is not prescribed; p = x dx / dt on return.
//
// A group of fluid cells that no Dirichlet condition reaches (a closed box, or a pocket sealed by a
// collider) makes L singular, with the constants on that group as its null space. There b has its
// mean over the group removed (the flux the walls and solids impose cannot be balanced there, and
// removing the mean is the least-squares answer), the initial guess and every preconditioned
// residual are kept mean-free over it, so CG works in the range of L and the pressure returned is
// mean-free on each such group.
//
// Precision: vectors are float, the solution x is double and every reduction is a double sum of
// per-slice partials added in slice order. The CG loop is the one of conjugate_gradient.h: when
// the recursively updated residual reaches the tolerance, the true residual b - L x is recomputed
// here in double from the velocity; CG stops only if that one meets the tolerance too.
//
// Memory a fine cell: x (8 bytes), r, z, d, q (16), the cell byte (1) and the multigrid levels
// (about 1.9): some 27 bytes, 6.7 floats; MIC(0), when used, adds a float. Everything is kept
// between calls, and the set-up (cell kinds, components, levels, factorisations) is redone only
// when the flags or the open faces change.
#include "solver/step/pressure.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/step/conjugate_gradient.h"
#include "solver/step/ghost_fluid.h"
#include "solver/step/multigrid.h"
#include "solver/step/pcg_mic0.h"
#include "solver/step/poisson_system.h"

namespace stoke {

using namespace poisson;

namespace {

void requireShape(const char* what, int nx, int ny, int nz, int ex, int ey, int ez)
{
    if (nx != ex || ny != ey || nz != ez)
        throw SimulationError(std::string("pressure projection: ") + what + " is " +
                              std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                              std::to_string(nz) + ", expected " + std::to_string(ex) + "x" +
                              std::to_string(ey) + "x" + std::to_string(ez));
}

void requireMacShape(const char* what, const MacVelocity& v, int nx, int ny, int nz)
{
    const std::string name(what);
    requireShape((name + ".u").c_str(), v.u.nx(), v.u.ny(), v.u.nz(), nx + 1, ny, nz);
    requireShape((name + ".v").c_str(), v.v.nx(), v.v.ny(), v.v.nz(), nx, ny + 1, nz);
    requireShape((name + ".w").c_str(), v.w.nx(), v.w.ny(), v.w.nz(), nx, ny, nz + 1);
}

bool isFluidCell(uint8_t f) { return isFluid(f) && !isSolid(f); }

// Solid wins over fluid; neither is empty. Arithmetic rather than branches, so the loop over the
// flags vectorises.
uint8_t kindOf(uint8_t flag)
{
    const uint8_t solid = uint8_t((flag & kCellSolid) != 0);
    const uint8_t fluid = uint8_t((flag & kCellFluid) != 0);
    return uint8_t(solid * kSolidBit +
                   (1 - solid) * (fluid * kUnknownBit + (1 - fluid) * kDirichletBit));
}

// Faces of one velocity component between two rows of cells along y or z: a face touching a solid
// cell takes the solid's velocity. A domain face passes its one inside row as both.
void enforceBetweenRows(const uint8_t* fm, const uint8_t* fp, const float* solid, float* vel, int n)
{
    for (int i = 0; i < n; ++i)
        if ((fm[i] | fp[i]) & kCellSolid) vel[i] = solid[i];
}

// Sets the faces of component `axis` in the face slice k (0 .. nz, w has nz + 1).
void enforceSlice(int axis, int k, const FlagGrid& flags, const DomainBoundary& boundary,
                  const Array3f& solid, Array3f* vel)
{
    const int nx = flags.nx(), ny = flags.ny(), nz = flags.nz();
    const FaceBoundary& low = boundary.face(axis, false);
    const FaceBoundary& high = boundary.face(axis, true);
    const bool lowSet = boundary.isPrescribed(axis, false);
    const bool highSet = boundary.isPrescribed(axis, true);
    const int fx = vel->nx(), fy = vel->ny();
    for (int j = 0; j < fy; ++j) {
        float* out = vel->data() + vel->index(0, j, k);
        const float* s = solid.data() + solid.index(0, j, k);
        if (axis == 0) {
            const uint8_t* f = flags.data() + flags.index(0, j, k);
            if (lowSet) out[0] = low.velocity.x;
            else if (isSolid(f[0])) out[0] = s[0];
            for (int i = 1; i < nx; ++i)
                if ((f[i - 1] | f[i]) & kCellSolid) out[i] = s[i];
            if (highSet) out[nx] = high.velocity.x;
            else if (isSolid(f[nx - 1])) out[nx] = s[nx];
            continue;
        }
        const int ia = axis == 1 ? j : k;
        const int na = axis == 1 ? ny : nz;
        if ((ia == 0 && lowSet) || (ia == na && highSet)) {
            std::fill(out, out + fx, (ia == 0 ? low : high).velocity[axis]);
            continue;
        }
        const int jm = axis == 1 ? std::max(j - 1, 0) : j, jp = axis == 1 ? std::min(j, ny - 1) : j;
        const int km = axis == 2 ? std::max(k - 1, 0) : k, kp = axis == 2 ? std::min(k, nz - 1) : k;
        enforceBetweenRows(flags.data() + flags.index(0, jm, km),
                           flags.data() + flags.index(0, jp, kp), s, out, fx);
    }
}

}  // namespace

// --- free functions ------------------------------------------------------------------------------

void enforceBoundaryVelocity(const FlagGrid& flags, const DomainBoundary& boundary,
                             const MacVelocity& solidVelocity, MacVelocity* vel)
{
    const int nx = flags.nx(), ny = flags.ny(), nz = flags.nz();
    requireMacShape("velocity", *vel, nx, ny, nz);
    requireMacShape("solid velocity", solidVelocity, nx, ny, nz);
    for (int axis = 0; axis < 3; ++axis) {
        Array3f* c = &vel->component(axis);
        parallelFor(c->nz(), [&](int k) {
            enforceSlice(axis, k, flags, boundary, solidVelocity.component(axis), c);
        });
    }
}

void computeDivergence(const GridSpec& grid, const FlagGrid& flags, const MacVelocity& vel,
                       Array3f* divergence)
{
    const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
    requireShape("flags", flags.nx(), flags.ny(), flags.nz(), nx, ny, nz);
    requireMacShape("velocity", vel, nx, ny, nz);
    if (divergence->nx() != nx || divergence->ny() != ny || divergence->nz() != nz)
        divergence->resize(nx, ny, nz);
    const double invDx = 1.0 / double(grid.dx);
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                double d = 0.0;
                if (isFluidCell(flags(i, j, k)))
                    d = ((double(vel.u(i + 1, j, k)) - vel.u(i, j, k)) +
                         (double(vel.v(i, j + 1, k)) - vel.v(i, j, k)) +
                         (double(vel.w(i, j, k + 1)) - vel.w(i, j, k))) * invDx;
                (*divergence)(i, j, k) = float(d);
            }
    });
}

double maxDivergence(const GridSpec& grid, const FlagGrid& flags, const MacVelocity& vel,
                     const Array3f* prescribed)
{
    const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
    requireShape("flags", flags.nx(), flags.ny(), flags.nz(), nx, ny, nz);
    requireMacShape("velocity", vel, nx, ny, nz);
    if (prescribed)
        requireShape("prescribed divergence", prescribed->nx(), prescribed->ny(), prescribed->nz(), nx, ny, nz);
    const double invDx = 1.0 / double(grid.dx);
    return parallelMax(nz, [&](int k) {
        double m = 0.0;
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                if (isFluidCell(flags(i, j, k))) {
                    const double d = (double(vel.u(i + 1, j, k)) - vel.u(i, j, k)) +
                                     (double(vel.v(i, j + 1, k)) - vel.v(i, j, k)) +
                                     (double(vel.w(i, j, k + 1)) - vel.w(i, j, k));
                    const double target = prescribed ? double((*prescribed)(i, j, k)) : 0.0;
                    m = std::max(m, std::abs(d * invDx - target));
                }
        return m;
    });
}

// --- connected groups of fluid cells -------------------------------------------------------------

namespace {

// Fluid cells as runs along x; runs that touch (share a face) are joined by union-find, and every
// group that no Dirichlet face reaches becomes a singular component. Runs keep this cheap: there
// are about ny nz of them, not nx ny nz cells.
struct FluidRun {
    int begin, end;  // cells [begin, end) of the row
    int component;   // index of its singular component, or -1 where a Dirichlet face reaches it
    int row;         // j + ny k
};

class FluidComponents {
public:
    // dirichletCells: whether any cell is empty (else only open domain faces are Dirichlet).
    void build(const StencilGrid& g, bool dirichletCells);

    // Components are numbered by size, largest first; the first largeCount() are summed by
    // slices (a buffer of nz partial sums each), the others, small ones, run by run.
    static constexpr int kLargeComponents = 16;
    int singularCount() const { return int(mCellCount.size()); }
    int largeCount() const { return mLargeCount; }
    double cellCount(int c) const { return mCellCount[size_t(c)]; }
    const FluidRun& run(size_t a) const { return mRuns[a]; }
    size_t smallRunsBegin(int c) const { return mSmallRunStart[size_t(c - mLargeCount)]; }
    size_t smallRunsEnd(int c) const { return mSmallRunStart[size_t(c - mLargeCount) + 1]; }
    size_t smallRun(size_t n) const { return mSmallRuns[n]; }
    // The runs of row (j, k).
    const FluidRun* rowBegin(const StencilGrid& g, int j, int k) const
    {
        return mRuns.data() + mRowStart[size_t(j) + size_t(g.ny) * size_t(k)];
    }
    const FluidRun* rowEnd(const StencilGrid& g, int j, int k) const
    {
        return mRuns.data() + mRowStart[size_t(j) + size_t(g.ny) * size_t(k) + 1];
    }

private:
    int find(int a)
    {
        while (mParent[size_t(a)] != a) {
            mParent[size_t(a)] = mParent[size_t(mParent[size_t(a)])];
            a = mParent[size_t(a)];
        }
        return a;
    }
    void unite(int a, int b)
    {
        a = find(a);
        b = find(b);
        if (a != b) mParent[size_t(std::min(a, b))] = std::max(a, b);  // the Dirichlet root is last
    }

    std::vector<FluidRun> mRuns;
    std::vector<size_t> mRowStart;
    std::vector<int> mParent;
    std::vector<int> mLabel;
    std::vector<int> mRank;
    std::vector<double> mCellCount;
    int mLargeCount = 0;
    std::vector<size_t> mSmallRunStart;  // runs of small component c: mSmallRuns[start[c - L] ..)
    std::vector<size_t> mSmallRuns;
};

void FluidComponents::build(const StencilGrid& g, bool dirichletCells)
{
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const size_t rows = size_t(ny) * size_t(nz);
    mRowStart.assign(rows + 1, 0);
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j) {
            const uint8_t* t = g.type.data() + g.rowOffset(j, k);
            size_t n = 0;
            for (int i = 0; i < nx; ++i)
                n += (t[i] & kUnknownBit) && (i == 0 || !(t[i - 1] & kUnknownBit));
            mRowStart[size_t(j) + size_t(ny) * size_t(k) + 1] = n;
        }
    });
    for (size_t r = 0; r < rows; ++r) mRowStart[r + 1] += mRowStart[r];
    mRuns.resize(mRowStart[rows]);

    // component holds 1 while building where the run touches a Dirichlet face.
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j) {
            const uint8_t* t = g.type.data() + g.rowOffset(j, k);
            const RowView<uint8_t> v = rowView(g, g.type.data(), g.zeroT.data(), j, k);
            FluidRun* run = mRuns.data() + mRowStart[size_t(j) + size_t(ny) * size_t(k)];
            for (int i = 0; i < nx;) {
                if (!(t[i] & kUnknownBit)) {
                    ++i;
                    continue;
                }
                const int b = i;
                while (i < nx && (t[i] & kUnknownBit)) ++i;
                bool dirichlet = (b == 0 && g.openFace[0]) || (i == nx && g.openFace[1]) ||
                                 (b > 0 && (t[b - 1] & kDirichletBit)) ||
                                 (i < nx && (t[i] & kDirichletBit)) || (j == 0 && g.openFace[2]) ||
                                 (j + 1 == ny && g.openFace[3]) || (k == 0 && g.openFace[4]) ||
                                 (k + 1 == nz && g.openFace[5]);
                for (int c = b; c < i && dirichletCells && !dirichlet; ++c)
                    dirichlet = ((v.ym[c] | v.yp[c] | v.zm[c] | v.zp[c]) & kDirichletBit) != 0;
                *run++ = {b, i, dirichlet ? 1 : 0, j + ny * k};
            }
        }
    });

    const int count = int(mRuns.size());
    const int root = count;  // stands for every Dirichlet face
    mParent.resize(size_t(count) + 1);
    for (int a = 0; a <= count; ++a) mParent[size_t(a)] = a;
    for (int a = 0; a < count; ++a)
        if (mRuns[size_t(a)].component) unite(a, root);
    auto joinRows = [&](size_t ra, size_t rb) {
        size_t a = mRowStart[ra], b = mRowStart[rb];
        const size_t ea = mRowStart[ra + 1], eb = mRowStart[rb + 1];
        while (a < ea && b < eb) {
            const FluidRun &x = mRuns[a], &y = mRuns[b];
            if (x.begin < y.end && y.begin < x.end) unite(int(a), int(b));
            if (x.end < y.end) ++a;
            else ++b;
        }
    };
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) {
            const size_t r = size_t(j) + size_t(ny) * size_t(k);
            if (j + 1 < ny) joinRows(r, r + 1);
            if (k + 1 < nz) joinRows(r, r + size_t(ny));
        }

    mLabel.assign(size_t(count) + 1, -1);
    mCellCount.clear();
    const int dirichletRoot = find(root);
    for (int a = 0; a < count; ++a) {
        FluidRun& run = mRuns[size_t(a)];
        const int top = find(a);
        if (top == dirichletRoot) {
            run.component = -1;
            continue;
        }
        int& label = mLabel[size_t(top)];
        if (label < 0) {
            label = int(mCellCount.size());
            mCellCount.push_back(0.0);
        }
        run.component = label;
        mCellCount[size_t(label)] += double(run.end - run.begin);
    }

    // Relabel by size, largest first (ties by first appearance), and list the runs of the small
    // components: sums over the large ones go by slices, over the small ones by their runs.
    const int m = int(mCellCount.size());
    std::vector<int>& order = mLabel;  // reused: the labels are no longer needed
    order.resize(size_t(m));
    for (int c = 0; c < m; ++c) order[size_t(c)] = c;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return mCellCount[size_t(a)] > mCellCount[size_t(b)];
    });
    mRank.resize(size_t(m));
    std::vector<double> counts(static_cast<size_t>(m));
    for (int c = 0; c < m; ++c) {
        mRank[size_t(order[size_t(c)])] = c;
        counts[size_t(c)] = mCellCount[size_t(order[size_t(c)])];
    }
    mCellCount.swap(counts);
    mLargeCount = std::min(m, kLargeComponents);
    mSmallRunStart.assign(size_t(m - mLargeCount) + 1, 0);
    for (FluidRun& run : mRuns) {
        if (run.component < 0) continue;
        run.component = mRank[size_t(run.component)];
        if (run.component >= mLargeCount) ++mSmallRunStart[size_t(run.component - mLargeCount) + 1];
    }
    for (size_t c = 1; c < mSmallRunStart.size(); ++c) mSmallRunStart[c] += mSmallRunStart[c - 1];
    mSmallRuns.resize(mSmallRunStart.back());
    std::vector<size_t> fill(mSmallRunStart.begin(), mSmallRunStart.end() - 1);
    for (size_t a = 0; a < mRuns.size(); ++a) {
        const int c = mRuns[a].component;
        if (c >= mLargeCount) mSmallRuns[fill[size_t(c - mLargeCount)]++] = a;
    }
}

}  // namespace

// --- the solver ----------------------------------------------------------------------------------

struct PressureSolver::Impl {
    GridSpec grid;
    StencilGrid fine;
    bool topologyBuilt = false;
    FluidComponents components;
    MultigridPreconditioner multigrid;
    bool multigridReady = false;
    Mic0Preconditioner mic0;
    bool mic0Ready = false;

    std::vector<double> x;          // the solution, p dt / dx (m/s)
    std::vector<float> r, z, d, q;  // CG's residual, preconditioned residual, direction, L d
    std::vector<uint8_t> sliceChanged;
    std::vector<double> partial;     // per slice and singular component
    std::vector<double> meanB;       // mean of b over each singular component
    std::vector<double> means;       // scratch: means of a vector over each singular component
    std::vector<double> rowScratch;  // two rows per slice
    SliceReducer reducer;
    // The liquid's ghost-fluid terms (ghost_fluid.h) for the solve under way: its level set, and
    // the extra diagonal fine.extraDiagonal points at while it runs.
    const Array3f* phi = nullptr;
    std::vector<float> extraDiagonal;

    explicit Impl(const GridSpec& g) : grid(g)
    {
        fine.resize(g.nx, g.ny, g.nz);
        const size_t n = fine.count();
        x.assign(n, 0.0);
        r.assign(n, 0.f);
        z.assign(n, 0.f);
        d.assign(n, 0.f);
        q.assign(n, 0.f);
        sliceChanged.assign(size_t(g.nz), 0);
        rowScratch.assign(size_t(g.nz) * 2 * size_t(g.nx), 0.0);
    }

    void updateTopology(const FlagGrid& flags, const DomainBoundary& boundary);
    template <typename Value>
    void componentMeans(const Value& value, std::vector<double>* out);
    template <typename T>
    void removeComponentMeans(T* a);
    std::array<double, 2> residualFromVelocity(const MacVelocity& vel);
    double precondition(PressureSolverType type);
    double dot(const float* a, const float* b);
    struct CgSystem;
    SolveStats solve(const PressureSettings& settings, const MacVelocity& vel);
    // The prescribed divergence (1/s) for this solve, or null; the rhs gains target * dx.
    const Array3f* target = nullptr;
    double targetToFlux = 0.0;
    double targetFlux(size_t n) const { return target ? double((*target)[n]) * targetToFlux : 0.0; }
    void subtractGradient(const DomainBoundary& boundary, MacVelocity* vel) const;
    void computeGhostDiagonal();
    void addGhostFluidGradient(MacVelocity* vel) const;
};

void PressureSolver::Impl::updateTopology(const FlagGrid& flags, const DomainBoundary& boundary)
{
    std::array<bool, 6> open{};
    for (int f = 0; f < 6; ++f)
        open[size_t(f)] = boundary.faces[size_t(f)].type == BoundaryType::Open;
    bool changed = !topologyBuilt || open != fine.openFace;
    fine.openFace = open;
    std::fill(sliceChanged.begin(), sliceChanged.end(), 0);
    parallelFor(fine.nz, [&](int k) {
        const size_t b = size_t(k) * fine.sliceSize(), e = b + fine.sliceSize();
        const uint8_t* f = flags.data();
        uint8_t* t = fine.type.data();
        uint8_t diff = 0, kinds = 0;
        for (size_t c = b; c < e; ++c) {
            const uint8_t kind = kindOf(f[c]);
            diff |= uint8_t((t[c] & kKindBits) ^ kind);
            kinds |= kind;
            t[c] = uint8_t((t[c] & kDiagonalBits) | kind);
        }
        sliceChanged[size_t(k)] = uint8_t((diff != 0) | (kinds & kDirichletBit));
    });
    bool dirichletCells = false;
    for (uint8_t c : sliceChanged) {
        changed = changed || (c & 1);
        dirichletCells = dirichletCells || (c & kDirichletBit);
    }
    if (!changed) return;
    fine.computeDiagonals();
    components.build(fine, dirichletCells);
    multigridReady = false;
    mic0Ready = false;
    topologyBuilt = true;
    const int m = components.singularCount();
    partial.resize(size_t(fine.nz) * size_t(components.largeCount()));
    meanB.assign(size_t(m), 0.0);
    means.assign(size_t(m), 0.0);
}

// out[c] = mean over singular component c of value(index, i, j, k).
template <typename Value>
void PressureSolver::Impl::componentMeans(const Value& value, std::vector<double>* out)
{
    const int m = components.singularCount(), large = components.largeCount();
    parallelFor(fine.nz, [&](int k) {
        double* p = partial.data() + size_t(k) * size_t(large);
        std::fill(p, p + large, 0.0);
        for (int j = 0; j < fine.ny; ++j) {
            const size_t off = fine.rowOffset(j, k);
            for (const FluidRun* run = components.rowBegin(fine, j, k);
                 run != components.rowEnd(fine, j, k); ++run)
                if (run->component >= 0 && run->component < large)
                    for (int i = run->begin; i < run->end; ++i)
                        p[run->component] += value(off + size_t(i), i, j, k);
        }
    });
    for (int c = 0; c < large; ++c) {
        double s = 0.0;
        for (int k = 0; k < fine.nz; ++k) s += partial[size_t(k) * size_t(large) + size_t(c)];
        (*out)[size_t(c)] = s / components.cellCount(c);
    }
    parallelFor(m - large, [&](int n) {
        const int c = large + n;
        double s = 0.0;
        for (size_t a = components.smallRunsBegin(c); a < components.smallRunsEnd(c); ++a) {
            const FluidRun& run = components.run(components.smallRun(a));
            const int j = run.row % fine.ny, k = run.row / fine.ny;
            const size_t off = fine.rowOffset(j, k);
            for (int i = run.begin; i < run.end; ++i) s += value(off + size_t(i), i, j, k);
        }
        (*out)[size_t(c)] = s / components.cellCount(c);
    });
}

template <typename T>
void PressureSolver::Impl::removeComponentMeans(T* a)
{
    if (components.singularCount() == 0) return;
    componentMeans([&](size_t n, int, int, int) { return double(a[n]); }, &means);
    parallelFor(fine.nz, [&](int k) {
        for (int j = 0; j < fine.ny; ++j) {
            T* row = a + fine.rowOffset(j, k);
            for (const FluidRun* run = components.rowBegin(fine, j, k);
                 run != components.rowEnd(fine, j, k); ++run)
                if (run->component >= 0) {
                    const double mean = means[size_t(run->component)];
                    for (int i = run->begin; i < run->end; ++i) row[i] = T(double(row[i]) - mean);
                }
        }
    });
}

// r = b - L x over the fluid cells (zero elsewhere), b from the velocity; returns {b.b, r.r}.
// Formed in double, a row at a time so the loops vectorise.
std::array<double, 2> PressureSolver::Impl::residualFromVelocity(const MacVelocity& vel)
{
    const int nx = fine.nx, ny = fine.ny;
    const size_t nxy = fine.sliceSize();
    const bool singular = components.singularCount() > 0;
    return reducer.sums<2>(fine.nz, [&](int k) {
        double* bRow = rowScratch.data() + size_t(k) * 2 * size_t(nx);
        double* rRow = bRow + nx;
        double bb = 0.0, rr = 0.0;
        for (int j = 0; j < ny; ++j) {
            const size_t off = fine.rowOffset(j, k);
            const uint8_t* t = fine.type.data() + off;
            const RowView<double> xv = rowView(fine, x.data(), fine.zeroD.data(), j, k);
            const float* e = fine.extraRow(j, k);
            const float* u = vel.u.data() + vel.u.index(0, j, k);
            const float* v = vel.v.data() + vel.v.index(0, j, k);
            const float* w = vel.w.data() + vel.w.index(0, j, k);
            for (int i = 0; i < nx; ++i)
                bRow[i] = -double(unknownMask(t[i])) *
                          ((double(u[i + 1]) - u[i]) + (double(v[size_t(i) + size_t(nx)]) - v[i]) +
                           (double(w[size_t(i) + nxy]) - w[i]));
            if (target)
                for (int i = 0; i < nx; ++i) bRow[i] += double(unknownMask(t[i])) * targetFlux(off + size_t(i));
            if (singular)
                for (const FluidRun* run = components.rowBegin(fine, j, k);
                     run != components.rowEnd(fine, j, k); ++run)
                    if (run->component >= 0)
                        for (int i = run->begin; i < run->end; ++i)
                            bRow[i] -= meanB[size_t(run->component)];
            auto res = [&](int i, double n) {
                return bRow[i] -
                       double(unknownMask(t[i])) * ((double(diagonalOf(t[i])) + double(e[i])) * xv.c[i] - n);
            };
            rRow[0] = res(0, xv.neighbourSum(0, nx));
            for (int i = 1; i < nx - 1; ++i)
                rRow[i] = res(i, xv.verticalSum(i) + (xv.c[i - 1] + xv.c[i + 1]));
            if (nx > 1) rRow[nx - 1] = res(nx - 1, xv.neighbourSum(nx - 1, nx));
            float* out = r.data() + off;
            for (int i = 0; i < nx; ++i) out[i] = float(rRow[i]);
            bb += rowDot(bRow, bRow, nx);
            rr += rowDot(rRow, rRow, nx);
        }
        return std::array<double, 2>{bb, rr};
    });
}

double PressureSolver::Impl::dot(const float* a, const float* b)
{
    const size_t nxy = fine.sliceSize();
    return reducer.sum(fine.nz, [&](int k) {
        return rowDot(a + size_t(k) * nxy, b + size_t(k) * nxy, int(nxy));
    });
}

// z = M r; returns r . z. On singular components r and z are kept in the range of L: rounding
// in r -= alpha q slowly feeds r a constant part, which would make r . z meaningless.
double PressureSolver::Impl::precondition(PressureSolverType type)
{
    removeComponentMeans(r.data());
    double rz;
    if (type == PressureSolverType::Mgpcg) {
        rz = multigrid.apply(fine, r.data(), z.data(), q.data());
    } else {
        mic0.apply(fine, r.data(), z.data());
        rz = dot(r.data(), z.data());
    }
    if (components.singularCount() > 0) {
        removeComponentMeans(z.data());
        rz = dot(r.data(), z.data());
    }
    return rz;
}

// The gas's Poisson system for the one CG loop (conjugate_gradient.h): float vectors, the solution
// in double, b recomputed from the velocity for the true residual.
struct PressureSolver::Impl::CgSystem {
    Impl& m;
    const MacVelocity& vel;
    PressureSolverType type;

    std::array<double, 2> start()
    {
        if (m.components.singularCount() > 0) {
            m.componentMeans(
                [&](size_t n, int i, int j, int k) {
                    return -((double(vel.u(i + 1, j, k)) - vel.u(i, j, k)) +
                             (double(vel.v(i, j + 1, k)) - vel.v(i, j, k)) +
                             (double(vel.w(i, j, k + 1)) - vel.w(i, j, k))) +
                           m.targetFlux(n);
                },
                &m.meanB);
            m.removeComponentMeans(m.x.data());
        }
        return m.residualFromVelocity(vel);
    }
    void resetSolution() { std::fill(m.x.begin(), m.x.end(), 0.0); }
    double trueResidual() { return m.residualFromVelocity(vel)[1]; }
    double precondition() { return m.precondition(type); }
    void restartDirection() { std::copy(m.z.begin(), m.z.end(), m.d.begin()); }
    double applyOperator() { return applyStencil(m.fine, m.d.data(), m.q.data(), &m.reducer); }
    double update(double alpha)
    {
        const size_t nxy = m.fine.sliceSize();
        return m.reducer.sum(m.fine.nz, [&](int k) {
            const size_t b = size_t(k) * nxy;
            for (size_t n = b, e = b + nxy; n < e; ++n) {
                m.x[n] += alpha * double(m.d[n]);
                m.r[n] = float(double(m.r[n]) - alpha * double(m.q[n]));
            }
            return rowDot(m.r.data() + b, m.r.data() + b, int(nxy));
        });
    }
    void direction(float beta)
    {
        const size_t nxy = m.fine.sliceSize();
        parallelFor(m.fine.nz, [&](int k) {
            for (size_t n = size_t(k) * nxy, e = n + nxy; n < e; ++n) m.d[n] = m.z[n] + beta * m.d[n];
        });
    }
};

SolveStats PressureSolver::Impl::solve(const PressureSettings& settings, const MacVelocity& vel)
{
    CgSystem system{*this, vel, settings.solver};
    const SolveStats stats =
        solveConjugateGradient(system, settings.tolerance, settings.maxIterations, "pressure projection");
    if (components.singularCount() > 0) removeComponentMeans(x.data());
    return stats;
}

// u -= x_plus - x_minus on every face whose velocity is not prescribed; x is 0 outside the fluid
// cells and beyond open domain faces.
void PressureSolver::Impl::subtractGradient(const DomainBoundary& boundary, MacVelocity* vel) const
{
    const int nx = fine.nx, ny = fine.ny, nz = fine.nz;
    const double* xs = x.data();
    const uint8_t* ts = fine.type.data();
    // open(tm, tp): 1 where the face between the two cells is free, 0 where it is prescribed;
    // the update is a multiply by it rather than a branch, so the loops vectorise.
    auto open = [](uint8_t tm, uint8_t tp) { return double(((tm | tp) & kSolidBit) == 0); };
    auto between = [&](float* out, const double* xm, const double* xp, const uint8_t* tm,
                       const uint8_t* tp, int n) {
        for (int i = 0; i < n; ++i)
            out[i] = float(double(out[i]) - open(tm[i], tp[i]) * (xp[i] - xm[i]));
    };
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j) {
            const size_t off = fine.rowOffset(j, k);
            const double* xr = xs + off;
            const uint8_t* t = ts + off;
            float* u = vel->u.data() + vel->u.index(0, j, k);
            if (!boundary.isPrescribed(0, false) && !(t[0] & kSolidBit))
                u[0] = float(double(u[0]) - xr[0]);
            for (int i = 1; i < nx; ++i)
                u[i] = float(double(u[i]) - open(t[i - 1], t[i]) * (xr[i] - xr[i - 1]));
            if (!boundary.isPrescribed(0, true) && !(t[nx - 1] & kSolidBit))
                u[nx] = float(double(u[nx]) + xr[nx - 1]);
        }
        for (int j = 0; j <= ny; ++j) {
            float* v = vel->v.data() + vel->v.index(0, j, k);
            const bool domain = j == 0 || j == ny;
            if (domain && boundary.isPrescribed(1, j == ny)) continue;
            const int jm = std::max(j - 1, 0), jp = std::min(j, ny - 1);
            between(v, j == 0 ? fine.zeroD.data() : xs + fine.rowOffset(jm, k),
                    j == ny ? fine.zeroD.data() : xs + fine.rowOffset(jp, k),
                    ts + fine.rowOffset(jm, k), ts + fine.rowOffset(jp, k), nx);
        }
    });
    parallelFor(nz + 1, [&](int k) {
        if ((k == 0 || k == nz) && boundary.isPrescribed(2, k == nz)) return;
        const int km = std::max(k - 1, 0), kp = std::min(k, nz - 1);
        for (int j = 0; j < ny; ++j) {
            float* w = vel->w.data() + vel->w.index(0, j, k);
            between(w, k == 0 ? fine.zeroD.data() : xs + fine.rowOffset(j, km),
                    k == nz ? fine.zeroD.data() : xs + fine.rowOffset(j, kp),
                    ts + fine.rowOffset(j, km), ts + fine.rowOffset(j, kp), nx);
        }
    });
}

// extraDiagonal: over the air neighbours inside the domain of each cell with an unknown,
// 1 / theta - 1 (the stair-step diagonal counts each as 1). Beyond an open domain face the
// condition stays p = 0 at the ghost cell's centre, as for the gas.
void PressureSolver::Impl::computeGhostDiagonal()
{
    const int nx = fine.nx, ny = fine.ny, nz = fine.nz;
    extraDiagonal.resize(fine.count());
    const float* ph = phi->data();
    const uint8_t* t = fine.type.data();
    const size_t sy = size_t(nx), sz = fine.sliceSize();
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t c = fine.rowOffset(j, k) + size_t(i);
                double e = 0.0;
                if (t[c] & kUnknownBit) {
                    auto add = [&](bool inside, size_t m) {
                        if (inside && (t[m] & kDirichletBit)) e += 1.0 / ghostFluidTheta(ph[c], ph[m]) - 1.0;
                    };
                    add(i > 0, c - 1);
                    add(i + 1 < nx, c + 1);
                    add(j > 0, c - sy);
                    add(j + 1 < ny, c + sy);
                    add(k > 0, c - sz);
                    add(k + 1 < nz, c + sz);
                }
                extraDiagonal[c] = float(e);
            }
    });
}

// The ghost-fluid part of the update: across a face between a cell with an unknown and an air
// cell the difference is (0 - x_liquid) / theta, not the (0 - x_liquid) subtractGradient applied;
// this adds the rest. Each face is visited from the cell on its high side.
void PressureSolver::Impl::addGhostFluidGradient(MacVelocity* vel) const
{
    const int nx = fine.nx, ny = fine.ny, nz = fine.nz;
    const float* ph = phi->data();
    const uint8_t* t = fine.type.data();
    const size_t stride[3] = {1, size_t(nx), fine.sliceSize()};
    parallelFor(nz, [&](int k) {
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const size_t c = fine.rowOffset(j, k) + size_t(i);
                if (!(t[c] & (kUnknownBit | kDirichletBit))) continue;
                const int at[3] = {i, j, k};
                for (int axis = 0; axis < 3; ++axis) {
                    if (at[axis] == 0) continue;
                    const size_t m = c - stride[axis];
                    double diff;  // x_high - x_low, the air side's x being 0
                    double theta;
                    if ((t[m] & kUnknownBit) && (t[c] & kDirichletBit)) {
                        diff = -x[m];
                        theta = ghostFluidTheta(ph[m], ph[c]);
                    } else if ((t[m] & kDirichletBit) && (t[c] & kUnknownBit)) {
                        diff = x[c];
                        theta = ghostFluidTheta(ph[c], ph[m]);
                    } else {
                        continue;
                    }
                    float& face = vel->component(axis)(i, j, k);
                    face = float(double(face) - (1.0 / theta - 1.0) * diff);
                }
            }
    });
}

// --- PressureSolver ------------------------------------------------------------------------------

PressureSolver::PressureSolver(const GridSpec& grid)
{
    if (grid.nx < 1 || grid.ny < 1 || grid.nz < 1 || !(grid.dx > 0.f))
        throw SimulationError("pressure solver: the grid needs at least one cell along each axis "
                              "and a voxel size dx > 0");
    mImpl = std::make_unique<Impl>(grid);
}

PressureSolver::~PressureSolver() = default;

SolveStats PressureSolver::project(const PressureSettings& settings, const FlagGrid& flags,
                                   const DomainBoundary& boundary,
                                   const MacVelocity& solidVelocity, float dt, MacVelocity* vel,
                                   Array3f* pressure, const Array3f* targetDivergence,
                                   const Array3f* liquidPhi)
{
    Impl& m = *mImpl;
    const int nx = m.grid.nx, ny = m.grid.ny, nz = m.grid.nz;
    if (!(dt > 0.f) || !std::isfinite(dt))
        throw SimulationError("pressure projection: dt must be a positive number of seconds, got " +
                              std::to_string(dt));
    if (!(settings.tolerance > 0.0) || settings.maxIterations < 0)
        throw SimulationError("pressure projection: the tolerance must be > 0 and maxIterations "
                              ">= 0");
    requireShape("flags", flags.nx(), flags.ny(), flags.nz(), nx, ny, nz);
    if (pressure->size() == 0) pressure->resize(nx, ny, nz, 0.f);
    requireShape("pressure", pressure->nx(), pressure->ny(), pressure->nz(), nx, ny, nz);

    enforceBoundaryVelocity(flags, boundary, solidVelocity, vel);
    m.updateTopology(flags, boundary);
    if (liquidPhi) {
        requireShape("liquid level set", liquidPhi->nx(), liquidPhi->ny(), liquidPhi->nz(), nx, ny, nz);
        m.phi = liquidPhi;
        m.computeGhostDiagonal();
        m.fine.extraDiagonal = m.extraDiagonal.data();
        // The preconditioners' factors read the diagonal (MIC(0); the exact solve of a grid too
        // small to coarsen): rebuilt every solve, so that a resumed run computes what a straight one
        // does.
        m.multigridReady = false;
        m.mic0Ready = false;
    }
    if (settings.solver == PressureSolverType::Mgpcg && !m.multigridReady) {
        m.multigrid.build(m.fine);
        m.multigridReady = true;
    }
    if (settings.solver == PressureSolverType::Pcg && !m.mic0Ready) {
        m.mic0.build(m.fine);
        m.mic0Ready = true;
    }

    // Warm start from the previous pressure, rescaled for this step's dt.
    const double toX = double(dt) / double(m.grid.dx);
    const float* p = pressure->data();
    const size_t nxy = m.fine.sliceSize();
    parallelFor(nz, [&](int k) {
        for (size_t n = size_t(k) * nxy, e = n + nxy; n < e; ++n)
            m.x[n] = (m.fine.type[n] & kUnknownBit) ? double(p[n]) * toX : 0.0;
    });

    if (targetDivergence) requireShape("targetDivergence", targetDivergence->nx(), targetDivergence->ny(),
                                       targetDivergence->nz(), nx, ny, nz);
    m.target = targetDivergence;
    m.targetToFlux = double(m.grid.dx);
    const SolveStats stats = m.solve(settings, *vel);
    m.target = nullptr;
    m.subtractGradient(boundary, vel);
    if (liquidPhi) {
        m.addGhostFluidGradient(vel);
        m.fine.extraDiagonal = nullptr;
        m.phi = nullptr;
    }
    const double toP = 1.0 / toX;
    float* out = pressure->data();
    parallelFor(nz, [&](int k) {
        for (size_t n = size_t(k) * nxy, e = n + nxy; n < e; ++n) out[n] = float(m.x[n] * toP);
    });
    return stats;
}

}  // namespace stoke
