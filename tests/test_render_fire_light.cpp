// The fire's light (render/fire_light.h) against closed forms: an emitting cube of known emission
// coefficient j and volume V is one light of intensity I = j V at its centroid; the ground 0.3 m
// below it receives I / h^2 (its radiance albedo I / (pi h^2) within 1%), and nothing where a
// collider ball stands between; a thin smoke slab above
// it in-scatters albedo sigma I / (4 pi) times the integral of 1 / r^2 along a camera ray through
// it (within 3%); the synthetic fire's smoke above the flame is brighter in the scatter layer with
// the fire's light than without, and the same bytes come out of 1 and 2 threads; the block's keys
// are validated.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <string>

#include "render/camera.h"
#include "render/fire_light.h"
#include "render/lighting.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "render/synthetic_volume.h"
#include "render/volume_grid.h"
#include "solver/core/errors.h"
#include "render_test_grids.h"
#include "render_test_calls.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

constexpr float kPi = 3.14159265358979f;
constexpr float kH = stoke_test::kGridVoxel;
const Vec3 kUp(0.f, 1.f, 0.f);

// The emitter: flame 1 in voxels 26..29 on each axis, inside one 8^3 block (trilinear: it
// integrates to 4^3 voxels), centred at 0.275 m (voxel centres at i h, as the test grids place them).
const openvdb::CoordBBox kEmitter(openvdb::Coord(26, 26, 26), openvdb::Coord(29, 29, 29));
const Vec3 kEmitterCentre(0.275f, 0.275f, 0.275f);
constexpr float kEmitterVolume = 64.f * kH * kH * kH;  // m^3

class FireLightTest : public ScratchTest {
protected:
    static void SetUpTestSuite() { openvdb::initialize(); }

    // A frame with the flame cube and density 1 in the boxes.
    std::string frame(const std::string& name, const std::vector<openvdb::CoordBBox>& smoke)
    {
        openvdb::FloatGrid::Ptr flame = stoke_test::densityBoxes({kEmitter});
        flame->setName("flame");
        const std::string p = path(name);
        stoke_test::writeGrids(p, {stoke_test::densityBoxes(smoke), flame});
        return p;
    }

    // Emission j = intensity x colour where the flame is 1; no other light.
    static RenderSettings fireOnly(float intensity)
    {
        RenderSettings s;
        s.lights = LightSettings{};
        s.volume.emission.enabled = true;
        s.volume.emission.field = EmissionField::Flame;
        s.volume.emission.blackbody = false;
        s.volume.emission.color = Vec3(1.f, 0.5f, 0.25f);
        s.volume.emission.intensity = intensity;
        s.samples = 1;
        return s;
    }

    static PixelValue look(const std::string& file, const RenderSettings& s, const Vec3& eye, const Vec3& at)
    {
        return stoke_test::lookOnePixel(file, s, eye, at);
    }
};

TEST_F(FireLightTest, AnEmittingCubeIsOneLightOfIntensityJTimesItsVolume)
{
    const std::string file = frame("cube.vdb", {});
    RenderSettings s = fireOnly(10.f);
    const VolumeGrid grid(file, VolumeGrid::Request{s.grids, false, true, false});
    const ShadingVolume sv = buildShadingVolume(grid, s, kUp);
    ASSERT_EQ(1u, sv.fire.lights.size());
    const FireLight& l = sv.fire.lights[0];
    EXPECT_NEAR(0.f, length(l.positionWorld - kEmitterCentre), 1e-4f);
    const Vec3 expected = s.volume.emission.color * (10.f * kEmitterVolume);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(1.0, double(l.intensity[c]) / double(expected[c]), 1e-4) << c;
    // More clusters than allowed merge: max_lights 1 on a cube split over 8 blocks still gives one.
    const std::string split = path("split.vdb");
    openvdb::FloatGrid::Ptr flame =
        stoke_test::densityBoxes({openvdb::CoordBBox(openvdb::Coord(6), openvdb::Coord(9))});
    flame->setName("flame");
    stoke_test::writeGrids(split, {stoke_test::densityBoxes({}), flame});
    s.fireLight.maxLights = 1;
    const VolumeGrid g2(split, VolumeGrid::Request{s.grids, false, true, false});
    EXPECT_EQ(1u, buildShadingVolume(g2, s, kUp).fire.lights.size());
}

TEST_F(FireLightTest, TheGroundBelowReceivesIntensityOverDistanceSquared)
{
    const std::string file = frame("ground.vdb", {});
    RenderSettings s = fireOnly(10.f);
    s.ground.enabled = true;
    s.ground.height = kEmitterCentre.y - 0.3f;
    s.ground.albedo = Vec3(0.5f, 0.5f, 0.5f);
    const Vec3 below(kEmitterCentre.x, s.ground.height, kEmitterCentre.z);
    // Seen from the side, under the emitter's height, so the camera ray does not cross it.
    const PixelValue px = look(file, s, below + Vec3(0.f, 0.1f, 0.5f), below);
    for (int c = 0; c < 3; ++c) {
        const float expected = 0.5f * s.volume.emission.color[c] * 10.f * kEmitterVolume / (kPi * 0.3f * 0.3f);
        EXPECT_NEAR(1.0, double(px.scatter[c]) / double(expected), 0.01) << "channel " << c;
    }
    // fire_light off: the ground is black.
    s.fireLight.enabled = false;
    EXPECT_EQ(0.f, look(file, s, below + Vec3(0.f, 0.1f, 0.5f), below).scatter.x);
    // A collider ball between the emitter and that point hides the light from it, not from a point
    // 0.25 m aside (which sees the emitter past the ball).
    s.fireLight.enabled = true;
    openvdb::FloatGrid::Ptr flame = stoke_test::densityBoxes({kEmitter});
    flame->setName("flame");
    const std::string shaded = path("shaded.vdb");
    stoke_test::writeGrids(shaded, {stoke_test::densityBoxes({}), flame,
                                    stoke_test::sphereLevelSet(kEmitterCentre - Vec3(0.f, 0.15f, 0.f), 0.06f,
                                                               "collider")});
    EXPECT_EQ(0.f, look(shaded, s, below + Vec3(0.f, 0.1f, 0.5f), below).scatter.x);
    const Vec3 aside = below + Vec3(0.25f, 0.f, 0.f);
    EXPECT_NEAR(1.0, double(look(shaded, s, aside + Vec3(0.f, 0.1f, 0.5f), aside).scatter.x) /
                         double(look(file, s, aside + Vec3(0.f, 0.1f, 0.5f), aside).scatter.x), 1e-4);
}

TEST_F(FireLightTest, AThinSmokeSlabAboveInScattersTheLightAlongTheRay)
{
    // Density 1 in voxels y 46..48 (0.46..0.48 m: 0.195 m above the emitter's centre), x 2..61,
    // z 18..37; the camera ray runs along +x through y = 0.47 (voxel centres) and the emitter's z.
    const openvdb::CoordBBox slab(openvdb::Coord(2, 46, 18), openvdb::Coord(61, 48, 37));
    const std::string file = frame("slab.vdb", {slab});
    RenderSettings s = fireOnly(40.f);
    const float sigma = 0.5f;
    s.volume.densityScale = sigma;
    s.volume.albedo = Vec3(0.8f, 0.8f, 0.8f);
    const float y = 0.47f, z = kEmitterCentre.z;
    const PixelValue px = look(file, s, Vec3(-0.5f, y, z), Vec3(1.f, y, z));
    // The ray sees density 1 over x in [0.02, 0.61] (trilinear ramps of one voxel at each end).
    const double hgt = double(y - kEmitterCentre.y);
    double integral = 0.0;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
        const double x = 0.01 + 0.61 * (k + 0.5) / n;
        const double ramp = std::min(1.0, std::min((x - 0.01) / 0.01, (0.62 - x) / 0.01));
        const double dx = x - double(kEmitterCentre.x);
        integral += std::max(0.0, ramp) * std::exp(-sigma * (x - 0.01)) / (hgt * hgt + dx * dx) * (0.61 / n);
    }
    for (int c = 0; c < 3; ++c) {
        const double intensity = double(s.volume.emission.color[c]) * 40.0 * double(kEmitterVolume);
        const double expected = 0.8 * sigma * intensity / (4.0 * kPi) * integral;
        EXPECT_NEAR(1.0, double(px.scatter[c]) / expected, 0.03) << "channel " << c;
    }
}

TEST_F(FireLightTest, TheSyntheticFiresSmokeAboveTheFlameIsLitFromBelow)
{
    const std::string file = path("fire.0001.vdb");
    writeSyntheticFireFrame(file, 48, 1);
    RenderSettings s = defaultRenderSettings();  // the key light and sky, and the fire scenes' emission
    s.volume.emission.enabled = true;
    s.volume.emission.intensity = 4.f;
    s.samples = 2;
    const Camera camera(Vec3(0.5f, 0.5f, 2.6f), Vec3(0.5f, 0.5f, 0.5f), kUp, 30.f, 48, 48);
    const Film lit = renderVdbFile(file, s, camera, 1);
    s.fireLight.enabled = false;
    const Film dark = renderVdbFile(file, s, camera, 1);
    // The upper half of the image: the smoke above the flame.
    double a = 0.0, b = 0.0;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 48; ++x) {
            a += lit.at(x, y).scatter.x;
            b += dark.at(x, y).scatter.x;
        }
    EXPECT_GT(b, 0.0);
    EXPECT_GT(a, 1.1 * b) << "the fire's light adds at least 10% to the smoke's red above the flame";
    // The same bytes from one thread and two.
    s.fireLight.enabled = true;
    auto render = [&](int threads) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        return renderVdbFile(file, s, camera, 1);
    };
    const Film one = render(1), two = render(2);
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) ASSERT_EQ(one.at(x, y).scatter.x, two.at(x, y).scatter.x) << x << ", " << y;
}

TEST_F(FireLightTest, FireLightKeysAreValidated)
{
    const auto error = stoke_test::renderBlockError;
    EXPECT_EQ("s.json: /render/fire_light/max_lights: expected an integer in [1, 4096], got 0",
              error("{\"fire_light\": {\"max_lights\": 0}}"));
    EXPECT_EQ("s.json: /render/fire_light/scale: expected a number >= 0, got -1",
              error("{\"fire_light\": {\"scale\": -1}}"));
    EXPECT_FALSE(parseRenderSettings("{\"fire_light\": null}", "s.json").fireLight.enabled);
    EXPECT_TRUE(parseRenderSettings("{}", "s.json").fireLight.enabled);
}

}  // namespace
}  // namespace stoke
