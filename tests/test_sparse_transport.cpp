// The sparse domain's storage and stages against the dense ones (issue 15): the tile pool keeps
// what both sets share when the active set changes; advection, buoyancy and confinement run the
// dense stages over bricks of tiles and give their bits (to rounding of the departure points for
// advection across several bricks); where a backtrace leaves the active region it reads ambient air.
// The viscous solve is the dense one on the tiles' box: with every tile active it gives its bits,
// and the box's cut through the air is open.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <algorithm>
#include <array>
#include <random>

#include "solver/step/advection.h"
#include "solver/step/forces.h"
#include "solver/step/pressure.h"
#include "solver/step/sparse_advection.h"
#include "solver/step/sparse_forces.h"
#include "solver/step/pressure.h"
#include "solver/step/sparse_grid.h"
#include "solver/step/sparse_projection.h"
#include "solver/step/tiled_poisson.h"
#include "solver/step/sparse_viscosity.h"
#include "solver/step/viscosity.h"

using namespace stoke;

namespace {

GridSpec grid(int nx, int ny, int nz, float dx = 0.1f)
{
    GridSpec g;
    g.nx = nx;
    g.ny = ny;
    g.nz = nz;
    g.dx = dx;
    return g;
}

TileMask allTiles(const GridSpec& g, int tile)
{
    TileMask m(g, tile);
    for (int k = 0; k < m.count(2); ++k)
        for (int j = 0; j < m.count(1); ++j)
            for (int i = 0; i < m.count(0); ++i) m.setActive(i, j, k);
    return m;
}

void randomFill(Array3f* a, std::mt19937* rng, float lo, float hi)
{
    std::uniform_real_distribution<float> d(lo, hi);
    for (size_t n = 0; n < a->size(); ++n) (*a)[n] = d(*rng);
}

// A random velocity of up to 1.5 cells per 0.1 s substep, and the same in tiles.
struct Fields {
    SparseGrid sg;
    MacVelocity vel;
    TiledMac tiled;
    Fields(const GridSpec& g, int tile, std::mt19937* rng) : sg(g, tile), vel(g)
    {
        for (int a = 0; a < 3; ++a) tiled.component(a).reset(&sg.faces(a), 0.f);
        sg.activate(allTiles(g, tile), {}, &tiled);
        for (int a = 0; a < 3; ++a) {
            randomFill(&vel.component(a), rng, -1.5f, 1.5f);
            tiled.component(a).fromDense(vel.component(a));
        }
    }
};

bool sameBits(const Array3f& a, const Array3f& b)
{
    return a.sameShape(b) && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(TiledArray, RemapKeepsSharedTilesAndStartsNewOnesFromTheBackground)
{
    const GridSpec g = grid(20, 12, 9);  // partial tiles on every axis
    SparseGrid sg(g, 8);
    TiledField f(&sg.cells(), 293.15f);
    TileMask first(g, 8);
    first.setActive(0, 0, 0);
    first.setActive(2, 1, 0);
    sg.activate(first, {&f}, nullptr);
    ASSERT_EQ(2u, f.tileCount());
    *f.find(17, 9, 3) = 400.f;
    *f.find(1, 2, 3) = 350.f;
    EXPECT_EQ(nullptr, f.find(9, 0, 0));
    EXPECT_FLOAT_EQ(293.15f, f.at(9, 0, 0));

    TileMask second(g, 8);
    second.setActive(2, 1, 0);
    second.setActive(1, 0, 1);
    sg.activate(second, {&f}, nullptr);
    ASSERT_EQ(2u, f.tileCount());
    EXPECT_FLOAT_EQ(400.f, f.at(17, 9, 3));    // kept
    EXPECT_FLOAT_EQ(293.15f, f.at(1, 2, 3));   // dropped: background again
    EXPECT_FLOAT_EQ(293.15f, f.at(12, 3, 8));  // new: background
    EXPECT_NE(nullptr, f.find(12, 3, 8));
    // The dense copy reads the same everywhere.
    const Array3f d = f.toDense();
    EXPECT_FLOAT_EQ(400.f, d(17, 9, 3));
    EXPECT_FLOAT_EQ(293.15f, d(0, 0, 0));
}

TEST(SparseGrid, StoresEveryFaceOfAnActiveCell)
{
    const GridSpec g = grid(16, 16, 16);
    SparseGrid sg(g, 8);
    TileMask m(g, 8);
    m.setActive(0, 1, 0);
    sg.activate(m, {}, nullptr);
    // Cell tile (0, 1, 0) holds cells x 0..7, y 8..15, z 0..7; their upper x faces reach x = 8,
    // which lives in face tile 1 along x.
    EXPECT_GE(sg.faces(0).slotOfSample(8, 8, 0), 0);
    EXPECT_GE(sg.faces(1).slotOfSample(0, 16, 7), 0);
    EXPECT_GE(sg.faces(2).slotOfSample(7, 15, 8), 0);
    EXPECT_LT(sg.faces(0).slotOfSample(8, 7, 0), 0);
    EXPECT_EQ(size_t(8 * 8 * 8), sg.activeCells());
}

class TiledAdvection : public ::testing::TestWithParam<AdvectionScheme> {};

// One dense advection of a scalar and the velocity, and the same through the tiles.
struct AdvectionPair {
    Array3f dense, tiled;
    MacVelocity denseVel;
    std::array<Array3f, 3> tiledVel;
};

AdvectionPair advectBoth(AdvectionScheme scheme, const GridSpec& g, Fields* f, const Array3f& scalar, float dt)
{
    AdvectionPair r;
    Advector adv(g);
    r.dense.resize(g.nx, g.ny, g.nz);
    adv.advectScalar(scheme, f->vel, dt, scalar, &r.dense);
    r.denseVel.resize(g);
    adv.advectVelocity(scheme, f->vel, dt, &r.denseVel);
    TiledField tiledScalar(&f->sg.cells(), 0.f);
    tiledScalar.fromDense(scalar);
    TiledMac tiledVel;
    for (int a = 0; a < 3; ++a) tiledVel.component(a).reset(&f->sg.faces(a), 0.f);
    advectTiled(scheme, g, f->sg.cells(), f->tiled, dt, {&tiledScalar}, &tiledVel);
    r.tiled = tiledScalar.toDense();
    for (int a = 0; a < 3; ++a) r.tiledVel[size_t(a)] = tiledVel.component(a).toDense();
    return r;
}

// A grid smaller than a brick is one box, laid out as the grid itself: the dense bits.
TEST_P(TiledAdvection, OneBrickGivesTheDenseBits)
{
    std::mt19937 rng(5);
    const GridSpec g = grid(19, 17, 12);
    Fields f(g, 8, &rng);
    Array3f scalar(g.nx, g.ny, g.nz);
    randomFill(&scalar, &rng, 0.f, 3.f);
    const AdvectionPair r = advectBoth(GetParam(), g, &f, scalar, 0.1f);
    EXPECT_TRUE(sameBits(r.dense, r.tiled));
    for (int a = 0; a < 3; ++a)
        EXPECT_TRUE(sameBits(r.denseVel.component(a), r.tiledVel[size_t(a)])) << "component " << a;
}

// Many bricks: each is advected in its own index space, so a departure point is rounded at another
// magnitude: the float spacing of coordinates up to 128 is 2^-17 cells, and these random fields
// change by up to their whole range (3) from one cell to the next, so samples may differ by about
// 3 x 2^-17 = 2.3e-5; the tolerance is four times that, everywhere, the bricks' seams included.
TEST_P(TiledAdvection, ManyBricksAgreeWithTheDenseGridToRounding)
{
    std::mt19937 rng(6);
    const GridSpec g = grid(75, 40, 36);
    Fields f(g, 8, &rng);
    Array3f scalar(g.nx, g.ny, g.nz);
    randomFill(&scalar, &rng, 0.f, 3.f);
    const AdvectionPair r = advectBoth(GetParam(), g, &f, scalar, 0.1f);
    double worst = 0.0;
    for (size_t n = 0; n < r.dense.size(); ++n) worst = std::max(worst, std::fabs(double(r.dense[n]) - r.tiled[n]));
    const double tol = 4.0 * 3.0 * std::ldexp(1.0, -17);
    EXPECT_LT(worst, tol) << "scalar (range 0..3)";
    for (int a = 0; a < 3; ++a) {
        double w = 0.0;
        const Array3f& d = r.denseVel.component(a);
        for (size_t n = 0; n < d.size(); ++n) w = std::max(w, std::fabs(double(d[n]) - r.tiledVel[size_t(a)][n]));
        EXPECT_LT(w, tol) << "component " << a << " (range -1.5..1.5)";
    }
}

INSTANTIATE_TEST_SUITE_P(Schemes, TiledAdvection,
                         ::testing::Values(AdvectionScheme::SemiLagrangian, AdvectionScheme::MacCormack));

// A backtrace into inactive space reads ambient air: a uniform wind carrying a field whose upwind
// tiles are inactive brings in the background (here 0) and nothing else.
TEST(TiledAdvection, BacktracesLeavingTheActiveRegionReadAmbient)
{
    const GridSpec g = grid(32, 8, 8);
    SparseGrid sg(g, 8);
    TiledMac vel, out;
    for (int a = 0; a < 3; ++a) {
        vel.component(a).reset(&sg.faces(a), 0.f);
        out.component(a).reset(&sg.faces(a), 0.f);
    }
    TiledField d(&sg.cells(), 0.f);
    TileMask m(g, 8);
    m.setActive(2, 0, 0);
    sg.activate(m, {&d}, &vel);
    for (float& u : vel.component(0).values()) u = 1.f;  // 1 m/s along +x: 1 cell per 0.1 s
    std::fill(d.values().begin(), d.values().end(), 2.f);
    advectTiled(AdvectionScheme::SemiLagrangian, g, sg.cells(), vel, 0.2f, {&d}, &out);
    // Two cells of the tile's upwind side now hold air from the inactive tile; the rest is kept.
    EXPECT_FLOAT_EQ(0.f, d.at(16, 3, 3));
    EXPECT_FLOAT_EQ(0.f, d.at(17, 3, 3));
    EXPECT_FLOAT_EQ(2.f, d.at(18, 3, 3));
    EXPECT_FLOAT_EQ(2.f, d.at(23, 3, 3));
}

// The forces read no coordinates: through bricks (several here, along x) every face gets the dense
// stage's bits, solid cells included.
TEST(TiledForces, ManyBricksGiveTheDenseBits)
{
    std::mt19937 rng(9);
    const GridSpec g = grid(75, 40, 36);
    Fields f(g, 8, &rng);
    Array3f density(g.nx, g.ny, g.nz), temperature(g.nx, g.ny, g.nz), flame(g.nx, g.ny, g.nz);
    randomFill(&density, &rng, 0.f, 2.f);
    randomFill(&temperature, &rng, 280.f, 900.f);
    randomFill(&flame, &rng, 0.f, 1.f);
    TiledField td(&f.sg.cells(), 0.f), tt(&f.sg.cells(), 293.15f), tf(&f.sg.cells(), 0.f);
    td.fromDense(density);
    tt.fromDense(temperature);
    tf.fromDense(flame);
    // A solid block across a tile border and the bricks' seam at x = 64.
    FlagGrid flags(g.nx, g.ny, g.nz, uint8_t(kCellFluid));
    for (int k = 3; k < 6; ++k)
        for (int j = 6; j < 10; ++j)
            for (int i = 60; i < 68; ++i) flags(i, j, k) = kCellSolid;
    TiledArray<uint8_t> tflags(&f.sg.cells(), kCellFluid);
    tflags.fromDense(flags);
    const Vec3 up(0.f, 1.f, 0.f);
    addBuoyancy(g, flags, density, temperature, 293.15f, 0.05f, 0.03f, up, 0.04f, &f.vel);
    VorticityConfinement(g).apply(flags, 0.3f, 0.04f, &f.vel, &flame, 1.f);
    TiledForceInputs in;
    in.flags = &tflags;
    in.density = &td;
    in.temperatureK = &tt;
    in.boostField = &tf;
    in.ambientK = 293.15f;
    in.alpha = 0.05f;
    in.beta = 0.03f;
    in.up = up;
    in.epsilon = 0.3f;
    in.boost = 1.f;
    TiledMac out;
    for (int a = 0; a < 3; ++a) out.component(a).reset(&f.sg.faces(a), 0.f);
    addTiledForces(g, f.sg.cells(), in, 0.04f, f.tiled, &out);
    for (int a = 0; a < 3; ++a)
        EXPECT_TRUE(sameBits(f.vel.component(a), out.component(a).toDense())) << "component " << a;
}

// Every tile active: the box is the domain, so the tiled solve is the dense one on the same numbers,
// solids, moving walls and inflows included, and gives its bits; a second solve on the same box
// (the cached solver) too.
TEST(TiledViscosity, AllTilesActiveGivesTheDenseBits)
{
    std::mt19937 rng(21);
    const GridSpec g = grid(19, 17, 12);
    Fields f(g, 8, &rng);
    FlagGrid flags(g.nx, g.ny, g.nz, uint8_t(kCellFluid));
    for (int k = 3; k < 6; ++k)
        for (int j = 6; j < 10; ++j)
            for (int i = 5; i < 11; ++i) flags(i, j, k) = kCellSolid;
    MacVelocity solid(g);
    for (int a = 0; a < 3; ++a) randomFill(&solid.component(a), &rng, -0.5f, 0.5f);
    TiledArray<uint8_t> tflags(&f.sg.cells(), kCellFluid);
    tflags.fromDense(flags);
    TiledMac tsolid;
    for (int a = 0; a < 3; ++a) {
        tsolid.component(a).reset(&f.sg.faces(a), 0.f);
        tsolid.component(a).fromDense(solid.component(a));
    }
    DomainBoundary b;
    b.faces[kXMinus] = FaceBoundary{BoundaryType::Inflow, false, Vec3(0.4f, 0.1f, 0.f)};
    b.faces[kXPlus] = FaceBoundary{BoundaryType::Open, false, Vec3()};
    b.faces[kYMinus] = FaceBoundary{BoundaryType::Wall, true, Vec3(0.2f, 0.f, -0.1f)};
    b.faces[kZPlus] = FaceBoundary{BoundaryType::Wall, true, Vec3()};
    // nu dt / dx^2 = 0.5: the solve takes tens of iterations.
    const float nu = 0.01f, dt = 0.5f;
    ViscositySolver dense(g);
    TiledViscosity tiled;
    for (int pass = 0; pass < 2; ++pass) {
        enforceBoundaryVelocity(flags, b, solid, &f.vel);
        const SolveStats a = dense.diffuse(flags, b, nu, dt, kViscosityTolerance, kViscosityMaxIterations, &f.vel);
        const SolveStats t = tiled.diffuse(g, b, f.sg.cells(), &tflags, &tsolid, nu, dt, kViscosityTolerance,
                                           kViscosityMaxIterations, &f.tiled);
        EXPECT_GT(a.iterations, 5) << "pass " << pass;
        EXPECT_EQ(a.iterations, t.iterations) << "pass " << pass;
        EXPECT_EQ(a.relativeResidual, t.relativeResidual) << "pass " << pass;
        for (int c = 0; c < 3; ++c)
            EXPECT_TRUE(sameBits(f.vel.component(c), f.tiled.component(c).toDense()))
                << "component " << c << ", pass " << pass;
    }
    EXPECT_EQ(g.cellCount(), tiled.boxCells());
}

// Part of the domain active: a slab of whole tiles, so that its box holds no inactive cell, between
// free-slip walls in y and cut by the active region's border in x and z. The cut is open (zero
// normal gradient, as an open domain face): a uniform flow feels no viscous stress there and is
// kept. A wall at rest there instead would slow the faces beside it. The stored faces beside no
// active cell (the face tiles just beyond the slab) are air at rest afterwards.
TEST(TiledViscosity, ActiveRegionsBorderIsOpenAndAirBeyondItAtRest)
{
    const GridSpec g = grid(32, 16, 32);
    SparseGrid sg(g, 8);
    TileMask m(g, 8);
    for (int k = 1; k < 3; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 1; i < 3; ++i) m.setActive(i, j, k);
    TiledMac vel;
    for (int a = 0; a < 3; ++a) vel.component(a).reset(&sg.faces(a), 0.f);
    sg.activate(m, {}, &vel);
    // A uniform flow along x and z on every stored face, those beyond the slab included.
    for (int a : {0, 2}) std::fill(vel.component(a).values().begin(), vel.component(a).values().end(), 0.5f);
    TiledViscosity visc;
    const SolveStats st = visc.diffuse(g, DomainBoundary(), sg.cells(), nullptr, nullptr, 0.01f, 0.5f,
                                       kViscosityTolerance, kViscosityMaxIterations, &vel);
    EXPECT_TRUE(st.converged);
    EXPECT_EQ(size_t(16 * 16 * 16), visc.boxCells());
    auto activeCell = [&](int i, int j, int k) {
        return sg.cells().inside(i, j, k) && sg.cells().slotOfSample(i, j, k) >= 0;
    };
    size_t beside = 0, beyond = 0;
    for (int a = 0; a < 3; ++a) {
        const Array3f c = vel.component(a).toDense();
        const float want = a == 1 ? 0.f : 0.5f;
        for (int k = 0; k < c.nz(); ++k)
            for (int j = 0; j < c.ny(); ++j)
                for (int i = 0; i < c.nx(); ++i) {
                    int n[3] = {i, j, k};
                    n[a] -= 1;
                    if (activeCell(i, j, k) || activeCell(n[0], n[1], n[2])) {
                        ASSERT_NEAR(want, c(i, j, k), 1e-6f)
                            << "component " << a << " face " << i << " " << j << " " << k;
                        ++beside;
                    } else {
                        ASSERT_EQ(0.f, c(i, j, k)) << "component " << a << " face " << i << " " << j << " " << k;
                        beyond += vel.component(a).index().slotOfSample(i, j, k) >= 0;
                    }
                }
    }
    EXPECT_GT(beside, 0u);
    EXPECT_GT(beyond, 0u) << "stored faces beside no active cell";
}

// The projection over the active tiles solves the system the dense solver solves with the inactive
// cells empty: on an L of tiles (a third of the box) with a solid block and an open face, both to
// a 1e-7 relative residual, the projected faces agree to 1e-5 m/s and the active cells are
// divergence-free.
TEST(TiledPoisson, MatchesTheDenseSolveWithInactiveCellsEmpty)
{
    std::mt19937 rng(11);
    const GridSpec g = grid(48, 32, 24);
    SparseGrid sg(g, 8);
    TiledMac vel;
    for (int a = 0; a < 3; ++a) vel.component(a).reset(&sg.faces(a), 0.f);
    TileMask m(g, 8);
    for (int ti = 0; ti < 6; ++ti) m.setActive(ti, 0, 1);
    for (int tj = 1; tj < 4; ++tj) m.setActive(0, tj, 1), m.setActive(1, tj, 1), m.setActive(0, tj, 2);
    sg.activate(m, {}, &vel);
    TiledArray<uint8_t> tflags(&sg.cells(), kCellFluid);
    FlagGrid flags(g.nx, g.ny, g.nz, 0);  // dense: inactive cells empty
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                if (sg.cells().slotOfSample(i, j, k) >= 0) flags(i, j, k) = kCellFluid;
    for (int k = 10; k < 13; ++k)
        for (int j = 2; j < 5; ++j)
            for (int i = 20; i < 26; ++i) flags(i, j, k) = kCellSolid, *tflags.find(i, j, k) = kCellSolid;
    for (int a = 0; a < 3; ++a) {
        std::uniform_real_distribution<float> d(-1.f, 1.f);
        for (float& u : vel.component(a).values()) u = d(rng);
    }
    // Faces beside no active cell are air at rest in both.
    MacVelocity dense(g);
    for (int a = 0; a < 3; ++a) dense.component(a) = vel.component(a).toDense();
    DomainBoundary boundary;
    boundary.faces[kXPlus].type = BoundaryType::Open;
    PressureSettings settings;
    settings.tolerance = 1e-7;
    settings.maxIterations = 400;
    PressureSolver solver(g);
    Array3f p(g.nx, g.ny, g.nz, 0.f);
    MacVelocity solid(g);
    solid.fill(0.f);
    const SolveStats ds = solver.project(settings, flags, boundary, solid, 0.05f, &dense, &p);
    ASSERT_TRUE(ds.converged);
    TiledField tp(&sg.cells(), 0.f);
    TiledMac tsolid;
    for (int a = 0; a < 3; ++a) tsolid.component(a).reset(&sg.faces(a), 0.f);
    TiledPoisson poisson;
    ASSERT_TRUE(TiledPoisson::solvable(g, boundary, sg.cells()));
    const SolveStats ts =
        poisson.project(settings, g, boundary, sg.cells(), &tflags, &tsolid, 0.05f, &vel, &tp, nullptr);
    ASSERT_TRUE(ts.converged);
    EXPECT_LE(ts.iterations, 30) << "the tile multigrid keeps CG's iterations low";
    for (int a = 0; a < 3; ++a) {
        const Array3f t = vel.component(a).toDense();
        double worst = 0.0;
        for (int k = 0; k < t.nz(); ++k)
            for (int j = 0; j < t.ny(); ++j)
                for (int i = 0; i < t.nx(); ++i) {
                    int lo[3] = {i, j, k};
                    lo[a] -= 1;
                    auto active = [&](int x, int y, int z) {
                        return x >= 0 && y >= 0 && z >= 0 && x < g.nx && y < g.ny && z < g.nz &&
                               sg.cells().slotOfSample(x, y, z) >= 0;
                    };
                    if (!active(i, j, k) && !active(lo[0], lo[1], lo[2])) continue;
                    worst = std::max(worst, std::fabs(double(t(i, j, k)) - dense.component(a)(i, j, k)));
                }
        EXPECT_LT(worst, 1e-5) << "component " << a;
    }
    EXPECT_LT(maxTiledDivergence(g, sg.cells(), &tflags, vel, nullptr), 1e-4);
}
