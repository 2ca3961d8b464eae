// The sparse domain's activity model (solver/step/tile_activity.h): which tiles the fields switch
// on, the padding around them, and the padding's cover of a CFL-limited substep.
#include <gtest/gtest.h>

#include "solver/step/tile_activity.h"

namespace stoke {
namespace {

struct Fields {
    GridSpec g{20, 16, 12, 0.1f, Vec3(0.f, 0.f, 0.f)};
    Array3f density, temperature;
    MacVelocity vel{g};
    Fields()
    {
        density.resize(g.nx, g.ny, g.nz, 0.f);
        temperature.resize(g.nx, g.ny, g.nz, 300.f);
    }
    TileMask mark(const SparseSettings& s, int padding = 0)
    {
        TileMask m(g, s.tile);
        markFieldActivity(s, 300.f, density, temperature, nullptr, nullptr, vel, &m);
        m.dilate(padding);
        return m;
    }
};

TEST(TileMask, PartialTilesCoverTheWholeGrid)
{
    const GridSpec g{20, 16, 12, 0.1f, Vec3(0.f, 0.f, 0.f)};
    const TileMask m(g, 8);
    EXPECT_EQ(3, m.count(0)) << "20 cells: two whole tiles and a partial one";
    EXPECT_EQ(2, m.count(1));
    EXPECT_EQ(2, m.count(2));
    EXPECT_EQ(0u, m.activeCount());
}

TEST(TileActivity, EachRuleSwitchesOnTheTileItActsIn)
{
    SparseSettings s;
    Fields f;
    f.density(17, 3, 2) = 2e-4f;  // above the 1e-4 threshold: tile (2, 0, 0)
    f.temperature(3, 12, 2) = 301.5f;  // 1.5 K from ambient: tile (0, 1, 0)
    f.vel.w(9, 2, 11) = 0.02f;  // above 0.01 m/s: tile (1, 0, 1)
    f.density(1, 1, 1) = 5e-5f;  // below the threshold: nothing
    const TileMask m = f.mark(s);
    EXPECT_EQ(3u, m.activeCount());
    EXPECT_TRUE(m.active(2, 0, 0));
    EXPECT_TRUE(m.active(0, 1, 0));
    EXPECT_TRUE(m.active(1, 0, 1));
    EXPECT_FALSE(m.active(0, 0, 0)) << "5e-5 is below the threshold";
}

TEST(TileActivity, PaddingSwitchesOnTheNeighbourhoodClippedToTheGrid)
{
    SparseSettings s;
    Fields f;
    f.density(0, 0, 0) = 1.f;  // the corner tile
    const TileMask one = f.mark(s, 1);
    EXPECT_EQ(8u, one.activeCount()) << "a corner tile and its 7 neighbours inside the grid";
    Fields g2;
    g2.g = GridSpec{40, 40, 40, 0.1f, Vec3(0.f, 0.f, 0.f)};
    g2.vel = MacVelocity(g2.g);
    g2.density.resize(40, 40, 40, 0.f);
    g2.temperature.resize(40, 40, 40, 300.f);
    g2.density(20, 20, 20) = 1.f;  // tile (2, 2, 2) of 5^3
    EXPECT_EQ(27u, g2.mark(s, 1).activeCount()) << "3^3 around an interior tile";
    EXPECT_EQ(125u, g2.mark(s, 2).activeCount()) << "5^3 around it: the whole grid";
    EXPECT_DOUBLE_EQ(27.0 / 125.0, g2.mark(s, 1).activeFraction());
}

TEST(TileActivity, TileSixteenGroupsMoreCells)
{
    SparseSettings s;
    s.tile = 16;
    Fields f;
    f.density(17, 3, 2) = 1.f;
    const TileMask m = f.mark(s);
    EXPECT_EQ(2, m.count(0));
    EXPECT_TRUE(m.active(1, 0, 0));
    EXPECT_EQ(1u, m.activeCount());
}

TEST(TileActivity, PaddingMustCoverACflLimitedSubstep)
{
    EXPECT_TRUE(sparsePaddingCovers(8, 1, 2.f)) << "8 cells hold 2 of motion and the stencils' 2";
    EXPECT_TRUE(sparsePaddingCovers(8, 1, 6.f));
    EXPECT_FALSE(sparsePaddingCovers(8, 1, 6.5f)) << "ceil(6.5) + 2 = 9 > 8";
    EXPECT_TRUE(sparsePaddingCovers(8, 2, 6.5f));
    EXPECT_FALSE(sparsePaddingCovers(8, 0, 1.f));
}

}  // namespace
}  // namespace stoke
