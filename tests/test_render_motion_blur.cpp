// The volume's motion blur (render/raymarcher.h, Eulerian: each camera sample looks the fields up
// displaced back along the cache's velocity by its time in the shutter): a density slab moving
// across the view at a uniform 2 m/s is smeared over its path, the image's integral of alpha along
// the motion is kept (each sample sees a translated copy of the slab) within 1.5%, and the blur
// reaches past the slab's sharp edges by up to the 2.1 cm the shutter moves it; the velocity grid is
// required when blur is on and named in the error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "render/camera.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "solver/core/errors.h"
#include "solver/io/frame_fields.h"
#include "solver/io/vdb_cache.h"
#include "test_render_support.h"

namespace stoke {
namespace {

using stoke_test::ScratchTest;

const Vec3 kUp(0.f, 1.f, 0.f);

class VolumeBlurTest : public ScratchTest {
protected:
    // 1 cm voxels over [0, 0.32] m^3: density 1 in the slab of voxels x 14..17, and (unless
    // `withVelocity` is false) the velocity `v` everywhere.
    std::string frame(const std::string& name, const Vec3& v, bool withVelocity = true)
    {
        GridSpec g;
        g.nx = g.ny = g.nz = 32;
        g.dx = 0.01f;
        Array3f d(32, 32, 32, 0.f);
        Array3<Vec3> vel(32, 32, 32, v);
        for (int k = 0; k < 32; ++k)
            for (int j = 0; j < 32; ++j)
                for (int i = 14; i <= 17; ++i) d(i, j, k) = 1.f;
        FrameFields f;
        f.grid = g;
        f.scalars.push_back({"density", &d});
        if (withVelocity) f.vectors.push_back({"vel", &vel});
        const std::string p = path(name);
        writeFrameVdb(p, f, /*half=*/false, Compression::Blosc);
        return p;
    }

    static RenderSettings settings(float shutter)
    {
        RenderSettings s;
        s.lights = LightSettings{};  // alpha is all that is measured
        s.volume.densityScale = 4.f;
        s.samples = 64;
        s.motionBlur.shutter = shutter;
        s.motionBlur.frameSeconds = 1.0 / 24.0;
        return s;
    }
};

TEST_F(VolumeBlurTest, AMovingSlabIsSmearedOverItsPathAndKeepsItsIntegratedAlpha)
{
    const std::string file = frame("slab.vdb", Vec3(2.f, 0.f, 0.f));
    // Nearly parallel rays along -z: 160 pixels over 0.32 m at the slab's depth (4 rows: 8 mm).
    const float fov = float(2.0 * std::atan(0.004 / 7.84) * 180.0 / 3.14159265358979);
    const Camera camera(Vec3(0.16f, 0.16f, 8.f), Vec3(0.16f, 0.16f, 0.16f), kUp, fov, 160, 4);
    const Film sharp = renderVdbFile(file, settings(0.f), camera, 1);
    const Film blurred = renderVdbFile(file, settings(0.5f), camera, 1);
    double a = 0.0, b = 0.0;
    for (int x = 0; x < 160; ++x) {
        a += sharp.at(x, 2).alpha;
        b += blurred.at(x, 2).alpha;
    }
    EXPECT_GT(a, 10.0);
    EXPECT_NEAR(1.0, b / a, 0.015);
    // Trilinear between voxel centres 0.135 and 0.185 m, the slab's density is 0 outside; the
    // shutter moves it 2.08 cm either way (to 0.114..0.206 m), so at x = 0.195 and 0.125 m the sharp
    // image is empty and the blurred one is not, and at 0.215 m (past the reach) both are.
    auto pixel = [](float x) { return int((x - 0.f) / 0.32f * 160.f); };
    EXPECT_EQ(0.f, sharp.at(pixel(0.195f), 2).alpha);
    EXPECT_GT(blurred.at(pixel(0.195f), 2).alpha, 0.05f);
    EXPECT_EQ(0.f, sharp.at(pixel(0.125f), 2).alpha);
    EXPECT_GT(blurred.at(pixel(0.125f), 2).alpha, 0.05f);
    EXPECT_EQ(0.f, blurred.at(pixel(0.215f), 2).alpha);
    // The peak is lower: the slab's plateau spends part of the shutter away from any one ray.
    float peakSharp = 0.f, peakBlurred = 0.f;
    for (int x = 0; x < 160; ++x) {
        peakSharp = std::max(peakSharp, sharp.at(x, 2).alpha);
        peakBlurred = std::max(peakBlurred, blurred.at(x, 2).alpha);
    }
    EXPECT_LT(peakBlurred, 0.97f * peakSharp);
}

TEST_F(VolumeBlurTest, BlurWithoutAVelocityGridNamesIt)
{
    const std::string file = frame("still.vdb", Vec3(), /*withVelocity=*/false);
    const Camera camera(Vec3(0.16f, 0.16f, 2.f), Vec3(0.16f, 0.16f, 0.16f), kUp, 20.f, 4, 4);
    try {
        renderVdbFile(file, settings(0.5f), camera, 1);
        FAIL() << "rendered";
    } catch (const IoError& e) {
        EXPECT_EQ(file + ": no grid named 'vel' for the velocity role (render block grids.velocity); the file has: "
                         "density",
                  std::string(e.what()));
    }
    EXPECT_NO_THROW(renderVdbFile(file, settings(0.f), camera, 1));
}

}  // namespace
}  // namespace stoke
