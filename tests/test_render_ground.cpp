// The ground plane (render/ground_surface.h) against closed forms, through renderVdbFile as
// `stoke render` builds a frame (one pixel, a field of view of 0.001 degrees: one ray): under one
// directional light and a constant sky it is Lambertian, albedo (E cos(theta) / pi + L_sky); a smoke
// slab above it shades it by exp(-sigma d); a collider sphere's shadow leaves it only the sky; as a
// shadow catcher it passes the shadowed over the unshadowed light and draws nothing; its checker
// alternates, and is box filtered over a ray's footprint; seen through a water slab it is dimmed by
// (1 - F)^2 exp(-sigma_a d); frames without a ground render as before; its keys are validated.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "render/camera.h"
#include "render/ground_surface.h"
#include "render/lighting.h"
#include "render/volume_grid.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "solver/core/errors.h"
#include "render_test_grids.h"
#include "render_test_calls.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

constexpr float kPi = 3.14159265358979f;
constexpr float kHeight = 0.05f;      // the ground, m along +y
const Vec3 kUp(0.f, 1.f, 0.f);
// Relative radiance: the hit is exact (a plane), the smoke's march of one-voxel midpoint steps
// through a slab with trilinear edges integrates its optical depth within it.
constexpr double kTolerance = 0.005;

RenderSettings oneLight(const Vec3& toLight, float irradiance, const Vec3& sky)
{
    RenderSettings s;
    DirectionalLight l;
    l.direction = -normalize(toLight);
    l.intensity = irradiance;
    s.lights.directional = {l};
    s.lights.environment.zenith = s.lights.environment.horizon = sky;
    s.volume.albedo = Vec3(0.f, 0.f, 0.f);  // the smoke only absorbs
    s.ground.enabled = true;
    s.ground.height = kHeight;
    s.ground.albedo = Vec3(0.6f, 0.5f, 0.4f);
    s.samples = 1;
    return s;
}

void expectRadiance(const Vec3& expected, const Vec3& got, const std::string& what)
{
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(double(got[c]) / double(expected[c]), 1.0, kTolerance)
            << what << ", channel " << c << ": " << got[c] << " vs " << expected[c];
}

class GroundRenderTest : public ScratchTest {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    std::string frame(const std::string& name, const openvdb::GridPtrVec& grids)
    {
        const std::string p = path(name);
        stoke_test::writeGrids(p, grids);
        return p;
    }

    static PixelValue look(const std::string& file, const RenderSettings& s, const Vec3& eye, const Vec3& at)
    {
        return stoke_test::lookOnePixel(file, s, eye, at);
    }
};

TEST_F(GroundRenderTest, UnderADirectionalLightAndAConstantSkyItIsLambertian)
{
    const std::string file = frame("open.vdb", {stoke_test::densityBoxes({})});
    const Vec3 sky(0.2f, 0.25f, 0.3f);
    const Vec3 at(0.3f, kHeight, 0.2f);
    for (const float deg : {0.f, 40.f, 75.f}) {
        const float a = deg * kPi / 180.f;
        const RenderSettings s = oneLight(Vec3(std::sin(a), std::cos(a), 0.f), 3.f, sky);
        const PixelValue px = look(file, s, Vec3(0.3f, 1.f, 1.2f), at);
        Vec3 expected;
        for (int c = 0; c < 3; ++c) expected[c] = s.ground.albedo[c] * (3.f * std::cos(a) / kPi + sky[c]);
        expectRadiance(expected, px.scatter, "light at " + std::to_string(int(deg)) + " degrees");
        EXPECT_EQ(1.f, px.alpha);  // opaque
        const float depth = length(Vec3(0.f, 1.f - kHeight, 1.f));  // the camera looks straight at it
        EXPECT_NEAR(depth, px.depth, 1e-4f);
    }
    // A light below the horizon lights nothing: the sky alone.
    const RenderSettings below = oneLight(Vec3(0.f, -1.f, 0.f), 3.f, sky);
    expectRadiance(Vec3(0.6f * 0.2f, 0.5f * 0.25f, 0.4f * 0.3f), look(file, below, Vec3(0.3f, 1.f, 1.2f), at).scatter,
                   "light from below");
}

TEST_F(GroundRenderTest, ASmokeSlabAboveItShadesItByExpOfMinusSigmaD)
{
    // Density 1 in voxels y 70..85 (the trilinear profile integrates to d = 0.16 m) over x, z 0..60;
    // the light comes straight down and the sky's light straight along up through it, and the
    // camera at y = 0.5 m sees the ground under it without crossing it.
    const openvdb::CoordBBox slab(openvdb::Coord(0, 70, 0), openvdb::Coord(60, 85, 60));
    const std::string file = frame("slab.vdb", {stoke_test::densityBoxes({slab})});
    const Vec3 sky(0.1f, 0.1f, 0.1f);
    RenderSettings s = oneLight(kUp, 4.f, sky);
    const float sigma = 5.f, d = 16 * stoke_test::kGridVoxel;
    s.volume.densityScale = sigma;
    const Vec3 eye(0.3f, 0.5f, 0.5f), at(0.3f, kHeight, 0.3f);
    const PixelValue px = look(file, s, eye, at);
    Vec3 open;
    for (int c = 0; c < 3; ++c) open[c] = s.ground.albedo[c] * (4.f / kPi + sky[c]);
    expectRadiance(open * std::exp(-sigma * d), px.scatter, "under the slab");
    // Beside the slab (x = 0.8 m) the light is whole.
    expectRadiance(open, look(file, s, Vec3(0.8f, 0.5f, 0.5f), Vec3(0.8f, kHeight, 0.3f)).scatter, "beside it");
}

TEST_F(GroundRenderTest, AColliderSphereShadowsItAndAShadowCatcherPassesTheShadowedFraction)
{
    const Vec3 centre(0.4f, 0.35f, 0.3f);
    const std::string file =
        frame("ball.vdb", {stoke_test::densityBoxes({}), stoke_test::sphereLevelSet(centre, 0.15f, "collider")});
    const Vec3 sky(0.05f, 0.05f, 0.05f);
    RenderSettings s = oneLight(kUp, 2.f, sky);
    const Vec3 under(centre.x, kHeight, centre.z), beside(centre.x + 0.3f, kHeight, centre.z);
    const Vec3 eyeUnder = under + Vec3(0.f, 0.1f, 0.6f), eyeBeside = beside + Vec3(0.f, 0.1f, 0.6f);
    Vec3 skyOnly, lit;
    for (int c = 0; c < 3; ++c) {
        skyOnly[c] = s.ground.albedo[c] * sky[c];
        lit[c] = s.ground.albedo[c] * (2.f / kPi + sky[c]);
    }
    expectRadiance(skyOnly, look(file, s, eyeUnder, under).scatter, "in the ball's shadow");
    expectRadiance(lit, look(file, s, eyeBeside, beside).scatter, "beside it");

    // The shadow catcher draws nothing and keeps pi L / (E + pi L) of the plate in the shadow.
    s.ground.shadowCatcher = true;
    const PixelValue shaded = look(file, s, eyeUnder, under), open = look(file, s, eyeBeside, beside);
    EXPECT_EQ(0.f, shaded.scatter.x + shaded.scatter.y + shaded.scatter.z);
    const float kept = kPi * 0.05f / (2.f + kPi * 0.05f);
    EXPECT_NEAR(1.f - kept, shaded.alpha, 1e-4f);
    EXPECT_EQ(0.f, open.alpha);  // unshadowed: the plate shows whole
}

TEST_F(GroundRenderTest, TheCheckerAlternatesAlongTheWorldAxes)
{
    const std::string file = frame("open.vdb", {stoke_test::densityBoxes({})});
    RenderSettings s = oneLight(kUp, 1.f, Vec3());
    s.ground.checkerSize = 0.1f;
    s.ground.albedo2 = Vec3(0.1f, 0.1f, 0.1f);
    // Squares' centres 0.1 m apart along x and along z alternate; diagonal neighbours match.
    auto at = [&](float x, float z) {
        return look(file, s, Vec3(x, 0.6f, z + 0.4f), Vec3(x, kHeight, z)).scatter.x;
    };
    const float a = at(0.05f, 0.05f), b = at(0.15f, 0.05f), c = at(0.05f, 0.15f), d = at(0.15f, 0.15f);
    const float e = at(-0.05f, 0.05f);  // across the origin the parity still alternates
    EXPECT_NEAR(0.6f / kPi, a, 1e-5f);
    EXPECT_NEAR(0.1f / kPi, b, 1e-5f);
    EXPECT_NEAR(0.1f / kPi, c, 1e-5f);
    EXPECT_NEAR(0.6f / kPi, d, 1e-5f);
    EXPECT_NEAR(0.1f / kPi, e, 1e-5f);
}

TEST_F(GroundRenderTest, TheCheckerIsBoxFilteredOverTheRaysFootprint)
{
    const std::string file = frame("open.vdb", {stoke_test::densityBoxes({})});
    RenderSettings s = oneLight(kUp, 1.f, Vec3());
    s.ground.checkerSize = 0.1f;
    s.ground.albedo2 = Vec3(0.1f, 0.1f, 0.1f);
    const VolumeGrid grid(file, VolumeGrid::Request{s.grids, false, false, false});
    const ShadingVolume sv = buildShadingVolume(grid, s, kUp);
    const GroundSurface g(s.ground, s.lights, kUp, grid, sv, nullptr);
    const Vec3 centre(0.05f, kHeight, 0.05f);  // the middle of an albedo square
    EXPECT_FLOAT_EQ(0.6f, g.albedoAt(centre).x);
    // A footprint inside the square changes nothing; one of two squares a side is exactly the mean,
    // and a wide one is the mean within 1%.
    EXPECT_NEAR(0.6f, g.albedoAt(centre, 0.05f, 0.05f).x, 1e-6f);
    EXPECT_NEAR(0.35f, g.albedoAt(centre, 0.2f, 0.2f).x, 1e-6f);
    EXPECT_NEAR(0.35f, g.albedoAt(centre + Vec3(0.013f, 0.f, 0.037f), 1.37f, 2.9f).x, 0.0035f);
    // Over two squares along one axis alone it is the mean too: s(u) averages to 0 there.
    EXPECT_NEAR(0.35f, g.albedoAt(centre, 0.2f, 0.f).x, 1e-6f);
}

TEST_F(GroundRenderTest, SeenThroughAWaterSlabItIsDimmedByFresnelAndBeerLambert)
{
    // A water slab y 0.1..0.3 m (d = 0.2 m) over the ground, seen straight down.
    const Vec3 lo(0.0f, 0.1f, 0.0f), hi(0.6f, 0.3f, 0.6f);
    const std::string wet = frame("wet.vdb", {stoke_test::boxLevelSet(lo, hi, "surface")});
    const std::string dry = frame("dry.vdb", {stoke_test::densityBoxes({})});
    RenderSettings s = oneLight(kUp, 3.f, Vec3());
    s.water.absorption = Vec3(2.f, 5.f, 10.f);
    s.water.ior = 1.33f;
    const Vec3 eye(0.3f, 0.8f, 0.3f), at(0.3f, kHeight, 0.3f);
    const PixelValue through = look(wet, s, eye, at), bare = look(dry, s, eye, at);
    const double f = std::pow((1.33 - 1.0) / (1.33 + 1.0), 2.0);
    for (int c = 0; c < 3; ++c) {
        const double expected =
            double(bare.scatter[c]) * (1.0 - f) * (1.0 - f) * std::exp(-s.water.absorption[c] * 0.2);
        EXPECT_NEAR(double(through.scatter[c]) / expected, 1.0, 0.002) << "channel " << c;
    }
}

TEST_F(GroundRenderTest, WithoutAGroundAFrameRendersAsBefore)
{
    const std::string file = frame("open.vdb", {stoke_test::densityBoxes({})});
    RenderSettings s = oneLight(kUp, 1.f, Vec3(0.2f, 0.2f, 0.2f));
    s.ground.enabled = false;
    const PixelValue px = look(file, s, Vec3(0.3f, 1.f, 1.2f), Vec3(0.3f, kHeight, 0.2f));
    EXPECT_EQ(0.f, px.alpha);
    EXPECT_TRUE(std::isinf(px.depth));
    // A ray from below the plane, or one looking up, passes it.
    s.ground.enabled = true;
    EXPECT_EQ(0.f, look(file, s, Vec3(0.3f, 0.f, 1.2f), Vec3(0.3f, -1.f, 0.2f)).alpha);
    EXPECT_EQ(0.f, look(file, s, Vec3(0.3f, 1.f, 1.2f), Vec3(0.3f, 2.f, 0.2f)).alpha);
}

TEST_F(GroundRenderTest, GroundKeysAreValidated)
{
    auto error = [](const std::string& g) { return stoke_test::renderBlockError("{\"ground\": " + g + "}"); };
    EXPECT_EQ("s.json: /render/ground/hieght: unknown key (expected one of: albedo, checker, height, shadow_catcher)",
              error("{\"hieght\": 1}"));
    EXPECT_EQ("s.json: /render/ground/checker/size_m: expected a positive number (m), got 0",
              error("{\"checker\": {\"size_m\": 0}}"));
    EXPECT_EQ("s.json: /render/ground/albedo: expected an array of 3 numbers in [0, 1] (RGB), got [1,2,0]",
              error("{\"albedo\": [1, 2, 0]}"));
    EXPECT_EQ("s.json: /render/ground/shadow_catcher: expected true or false, got \"yes\"",
              error("{\"shadow_catcher\": \"yes\"}"));
    const RenderSettings s = parseRenderSettings(
        "{\"ground\": {\"height\": -0.5, \"checker\": {\"size_m\": 0.25, \"albedo2\": [0.1, 0.2, 0.3]}}}", "s.json");
    EXPECT_TRUE(s.ground.enabled);
    EXPECT_FLOAT_EQ(-0.5f, s.ground.height);
    EXPECT_FLOAT_EQ(0.25f, s.ground.checkerSize);
    EXPECT_FLOAT_EQ(0.3f, s.ground.albedo2.z);
    EXPECT_FALSE(parseRenderSettings("{\"ground\": null}", "s.json").ground.enabled);
    EXPECT_FALSE(parseRenderSettings("{}", "s.json").ground.enabled);
}

}  // namespace
}  // namespace stoke
