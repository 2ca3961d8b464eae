// `stoke render`, `stoke compare`, `stoke run` and `stoke render-bench` as a user runs them: the
// output layout and the EXR's channels and header, bad input (a cache frame missing, truncated, or
// without a grid the render block asks for: a clear error naming the file and the grid, and the
// other frames still render), an empty cache giving the background exactly, another tool's VDB
// file through --vdb, and the render block's validation.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "render/synthetic_volume.h"
#include "solver/io/vdb_cache.h"
#include "test_render_support.h"
#include "tests/vdb_test_bytes.h"

namespace stoke {
namespace {

using stoke_test::CommandResult;
using stoke_test::runStoke;
using stoke_test::scenePath;
using stoke_test::ScratchTest;
namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct ExrFile {
    int width = 0, height = 0;
    std::vector<std::string> channels;
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
};

ExrFile readImage(const std::string& path)
{
    ExrFile out;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        ADD_FAILURE() << "cannot open " << path << ": " << OIIO::geterror();
        return out;
    }
    out.spec = in->spec();
    out.width = out.spec.width;
    out.height = out.spec.height;
    out.channels = out.spec.channelnames;
    out.pixels.resize(size_t(out.width) * size_t(out.height) * size_t(out.spec.nchannels));
    in->read_image(0, 0, 0, out.spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data());
    return out;
}

// A smoke scene "cli" over the unit cube whose cache the tests write themselves.
const char* kScene = R"({
  "name": "cli",
  "domain": {"min": [0, 0, 0], "max": [1, 1, 1], "voxel_size": 0.0625},
  "time": {"fps": 24, "start_frame": 1, "end_frame": 3},
  "sources": [{"shape": {"type": "sphere", "center": [0.5, 0.3, 0.5], "radius": 0.15}, "density": 1}],
  "render": {"camera": {"resolution": [32, 24]}, "samples": 1 RENDER_EXTRA}
})";

class RenderCliTest : public ScratchTest {
protected:
    // The scene with `extra` appended to its render block, written to a file of its own.
    std::string scene(const std::string& extra = "")
    {
        std::string text = kScene;
        text.replace(text.find("RENDER_EXTRA"), 12, extra);
        return write("cli" + std::to_string(mScenes++) + ".json", text);
    }
    int mScenes = 0;
    void writeFrames(int first, int last)
    {
        fs::create_directories(mDir / "cache");
        for (int f = first; f <= last; ++f) writeSyntheticSmokeFrame(cacheFramePath(mDir.string(), "cli", f), 16, f);
    }
    std::string frame(int f) const { return cacheFramePath(mDir.string(), "cli", f); }
    std::string exr(int f) const { return path("render/cli.000" + std::to_string(f) + ".exr"); }
    CommandResult render(const std::string& scenePath, const std::string& extra = "")
    {
        return runStoke("render '" + scenePath + "' --cache '" + mDir.string() + "' " + extra);
    }
};

TEST_F(RenderCliTest, HelpListsEveryFlag)
{
    const CommandResult r = runStoke("render --help");
    EXPECT_EQ(0, r.status);
    for (const char* flag : {"--cache", "--out", "--frames", "--vdb", "--spp", "--resolution", "--threads", "--quiet"})
        EXPECT_TRUE(contains(r.output, flag)) << flag;
    const CommandResult c = runStoke("compare --help");
    for (const char* flag : {"--fail", "--warn", "--failpercent", "--diff"})
        EXPECT_TRUE(contains(c.output, flag)) << flag;
    const CommandResult run = runStoke("run --help");
    for (const char* flag : {"--out", "--frames", "--backend", "--device", "--spp", "--resolution", "--threads",
                             "--resume"})
        EXPECT_TRUE(contains(run.output, flag)) << flag;
    const CommandResult b = runStoke("render-bench --help");
    for (const char* flag : {"--vdb", "--size", "--resolution", "--step", "--repeats", "--images"})
        EXPECT_TRUE(contains(b.output, flag)) << flag;
}

TEST_F(RenderCliTest, WritesTheDocumentedLayoutChannelsAndHeader)
{
    writeFrames(1, 2);
    const CommandResult r = render(scene(), "--spp 2 --resolution 40x30");
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_TRUE(contains(r.output, "frame 2 (2/2) rendered")) << r.output;
    for (int f : {1, 2}) {
        EXPECT_TRUE(fs::exists(exr(f)));
        EXPECT_TRUE(fs::exists(path("preview/cli.000" + std::to_string(f) + ".png")));
    }
    const ExrFile e = readImage(exr(2));
    EXPECT_EQ(40, e.width);
    EXPECT_EQ(30, e.height);
    const std::vector<std::string> expected = {"R", "G", "B", "A", "Z", "emission.R", "emission.G", "emission.B",
                                               "scatter.R", "scatter.G", "scatter.B"};
    EXPECT_EQ(expected, e.channels);
    EXPECT_EQ(OIIO::TypeDesc::HALF, e.spec.format.basetype);
    EXPECT_EQ("zip", e.spec.get_string_attribute("compression"));
    EXPECT_EQ(2, e.spec.get_int_attribute("stoke:samples"));
    EXPECT_EQ(2, e.spec.get_int_attribute("stoke:frame"));
    EXPECT_EQ("cli", e.spec.get_string_attribute("stoke:scene"));
    EXPECT_EQ("0.1.0", e.spec.get_string_attribute("stoke:version"));
    EXPECT_GT(e.spec.get_float_attribute("stoke:render_time_s", -1.f), 0.f);
    EXPECT_NEAR(40.f, e.spec.get_float_attribute("stoke:fov_deg"), 1e-4f);
    EXPECT_NE(nullptr, e.spec.find_attribute("worldToCamera"));
    EXPECT_NE(nullptr, e.spec.find_attribute("worldToNDC"));
    // The puff seen through the middle of the image is neither empty nor fully transparent.
    const size_t nc = e.channels.size(), centre = (size_t(15) * 40 + 20) * nc;
    EXPECT_GT(e.pixels[centre + 3], 0.2f);
    EXPECT_LT(e.pixels[centre + 4], 10.f) << "Z: the depth of the first significant density, m";
    EXPECT_TRUE(std::isinf(e.pixels[4])) << "Z is +inf where a pixel sees no density (the corner)";
    // RGB = emission + scatter.
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(e.pixels[centre + size_t(c)], e.pixels[centre + 5 + size_t(c)] + e.pixels[centre + 8 + size_t(c)],
                    2e-3f);
}

TEST_F(RenderCliTest, MissingTruncatedAndGridlessFramesAreNamedAndTheOthersStillRender)
{
    writeFrames(1, 4);
    fs::remove(frame(2));
    const auto size = fs::file_size(frame(3));
    fs::resize_file(frame(3), size / 2);
    // Frame 4 lacks the grid the render block maps temperature to.
    const CommandResult r =
        render(scene(R"(, "grids": {"temperature": "heat"}, "volume": {"emission": {"field": "temperature"}})"),
               "--frames 1-4 -q");
    EXPECT_EQ(1, r.status) << r.output;
    EXPECT_TRUE(contains(r.output, "4 frames could not be rendered")) << r.output;
    EXPECT_TRUE(contains(r.output, frame(2) + ": missing cache frame 2")) << r.output;
    EXPECT_TRUE(contains(r.output, frame(3) + ": truncated VDB file: " + std::to_string(size / 2) + " bytes"))
        << r.output;
    EXPECT_TRUE(contains(r.output, frame(1) + ": no grid named 'heat' for the temperature role (render block "
                                              "grids.temperature); the file has: density, temperature"))
        << r.output;

    // Without the emission the good frames render, the bad ones are reported by name.
    const CommandResult ok = render(scene(), "--frames 1-4");
    EXPECT_EQ(1, ok.status) << ok.output;
    EXPECT_TRUE(contains(ok.output, "2 frames could not be rendered")) << ok.output;
    EXPECT_TRUE(contains(ok.output, "frame 2: " + frame(2) + ": missing cache frame 2")) << ok.output;
    EXPECT_TRUE(contains(ok.output, "frame 3: " + frame(3) + ": truncated VDB file")) << ok.output;
    EXPECT_TRUE(fs::exists(exr(1)));
    EXPECT_FALSE(fs::exists(exr(2)));
    EXPECT_FALSE(fs::exists(exr(3)));
    EXPECT_TRUE(fs::exists(exr(4)));

    // A file that is not a VDB at all, and a cache with no frame in the range.
    std::ofstream(frame(3)) << "not a vdb";
    const CommandResult junk = render(scene(), "--frames 3 -q");
    EXPECT_EQ(1, junk.status);
    EXPECT_TRUE(contains(junk.output, frame(3) + ": truncated or damaged VDB file")) << junk.output;
    const CommandResult none = render(scene(), "--frames 7-9 -q");
    EXPECT_EQ(1, none.status);
    EXPECT_TRUE(contains(none.output, "no cache frames of scene 'cli' in " + mDir.string() + "/cache")) << none.output;
}

// A compressed block whose stored size is impossibly large (found by tests/fuzz/fuzz_cache:
// OpenVDB allocates it before reading) is a damaged file named with its grid, not an escaping
// std::bad_alloc; the other frames render.
// A fuzzed frame's block size of 4.3e17 bytes, which OpenVDB would allocate before reading it.
TEST_F(RenderCliTest, ABlockLargerThanTheFileIsADamagedFrame)
{
    writeFrames(1, 2);
    std::string bytes;
    {
        std::ifstream in(frame(2), std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::vector<size_t> blocks = test::bloscBlockOffsets(bytes);
    ASSERT_FALSE(blocks.empty()) << "a blosc block in the cache frame";
    const size_t at = blocks.front();
    const int64_t huge = 0x05f7000100050100;
    std::memcpy(bytes.data() + at, &huge, 8);
    std::ofstream(frame(2), std::ios::binary | std::ios::trunc) << bytes;
    const CommandResult r = render(scene(), "--frames 1-2 -q");
    EXPECT_EQ(1, r.status) << r.output;
    EXPECT_TRUE(contains(r.output, frame(2) +
                                       ": damaged VDB file: grid 'density': a blosc block of leaf 0's values is " +
                                       std::to_string(huge) + " bytes long at byte " + std::to_string(at + 8) +
                                       ", past the file's end at byte " + std::to_string(bytes.size())))
        << r.output;
    EXPECT_TRUE(fs::exists(exr(1)));
}

// output.up_axis "z" writes the cache turned for Blender; the renderer turns it back from its
// "up_axis" metadata, so the same render block gives the same image from either cache. The quarter
// turn and its inverse multiply by 0 and +-1 only, so the pixels are the same bits.
TEST_F(RenderCliTest, AZUpCacheRendersAsItsYUpTwin)
{
    // Frame 1 both times (a frame's number seeds its samples), the Z-up one in a cache of its own.
    fs::create_directories(mDir / "cache");
    writeSyntheticSmokeFrame(frame(1), 16, 1, /*zUp=*/false);
    const fs::path zUp = mDir / "zup";
    fs::create_directories(zUp / "cache");
    writeSyntheticSmokeFrame(cacheFramePath(zUp.string(), "cli", 1), 16, 1, /*zUp=*/true);
    const std::string s = scene();
    CommandResult r = render(s, "--frames 1 -q");
    ASSERT_EQ(0, r.status) << r.output;
    r = runStoke("render '" + s + "' --cache '" + zUp.string() + "' --out '" + zUp.string() + "' --frames 1 -q");
    ASSERT_EQ(0, r.status) << r.output;
    const ExrFile y = readImage(exr(1)), z = readImage((zUp / "render/cli.0001.exr").string());
    ASSERT_EQ(y.pixels.size(), z.pixels.size());
    const size_t channels = y.channels.size();
    double sum = 0.0;
    for (size_t n = 0; n < y.pixels.size(); ++n) {
        if (y.channels[n % channels] == "R") sum += y.pixels[n];
        // Bits equal (the depth of a pixel that sees nothing is infinite in both).
        EXPECT_EQ(y.pixels[n], z.pixels[n]) << "channel " << y.channels[n % channels] << " of pixel "
                                            << n / channels;
        if (y.pixels[n] != z.pixels[n]) break;
    }
    EXPECT_GT(sum, 0.0) << "the puff is in view";
}

TEST_F(RenderCliTest, AnEmptyCacheRendersExactlyTheBackground)
{
    fs::create_directories(mDir / "cache");
    GridSpec g{16, 16, 16, 0.0625f, Vec3(0.f, 0.f, 0.f)};
    Array3f density(16, 16, 16, 0.f);
    FrameFields f;
    f.grid = g;
    f.scalars = {{"density", &density, 0.f, 0.f}};
    writeFrameVdb(frame(1), f, false, Compression::Blosc);
    const CommandResult r = render(scene(R"(, "lights": {"environment": {"color": [0.25, 0.5, 0.125]}})"),
                                   "--frames 1 -q");
    ASSERT_EQ(0, r.status) << r.output;
    const ExrFile e = readImage(exr(1));
    const ExrFile png = readImage(path("preview/cli.0001.png"));
    ASSERT_EQ(3u, png.channels.size());
    const double linear[3] = {0.25, 0.5, 0.125};
    long expected[3];
    for (int c = 0; c < 3; ++c)  // IEC 61966-2-1
        expected[c] = std::lround(255.0 * (1.055 * std::pow(linear[c], 1.0 / 2.4) - 0.055));
    for (int p = 0; p < e.width * e.height; ++p) {
        for (int c = 0; c < 11; ++c)
            if (c != 4) {
                ASSERT_EQ(0.f, e.pixels[size_t(p) * 11 + size_t(c)]) << "pixel " << p << " channel " << c;
            }
        ASSERT_TRUE(std::isinf(e.pixels[size_t(p) * 11 + 4]));
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(expected[c], std::lround(255.f * png.pixels[size_t(p) * 3 + size_t(c)])) << "pixel " << p;
    }
}

TEST_F(RenderCliTest, RendersBlendersFireFrameThroughVdb)
{
    const std::string vdb = stoke_test::blenderFirePath();
    ASSERT_TRUE(fs::exists(vdb)) << vdb << " (Blender 3.4's fire bake, committed test data)";
    const CommandResult r = runStoke("render '" + scenePath("render_blender.json") + "' --vdb '" + vdb +
                                     "' --out '" + mDir.string() + "' --resolution 64x48");
    ASSERT_EQ(0, r.status) << r.output;
    const ExrFile e = readImage(path("render/blender_fire.0024.exr"));
    ASSERT_EQ(64, e.width);
    EXPECT_EQ(24, e.spec.get_int_attribute("stoke:frame")) << "the frame number comes from the file name";
    // The flame glows: the brightest emission is orange-yellow blackbody light (R > G > B), and the
    // soot above it scatters the key light.
    float best = 0.f, scatter = 0.f;
    size_t at = 0;
    for (size_t p = 0; p < size_t(e.width * e.height); ++p) {
        if (e.pixels[p * 11 + 5] > best) {
            best = e.pixels[p * 11 + 5];
            at = p;
        }
        scatter = std::max(scatter, e.pixels[p * 11 + 8]);
    }
    EXPECT_GT(best, 0.3f);
    EXPECT_GT(e.pixels[at * 11 + 5], e.pixels[at * 11 + 6]);
    EXPECT_GT(e.pixels[at * 11 + 6], e.pixels[at * 11 + 7]);
    EXPECT_GT(scatter, 0.05f);

    // A role mapped to a grid the file lacks names the file, the grid and what the file has.
    write("wrong.json", R"({"domain": {"min": [0, 0, 0], "max": [2, 2, 2], "voxel_size": 0.125},
      "time": {"fps": 24, "start_frame": 1, "end_frame": 1},
      "sources": [{"shape": {"type": "sphere", "center": [1, 1, 1], "radius": 0.2}, "density": 1}],
      "render": {"grids": {"density": "smoke"}}})");
    const CommandResult bad = runStoke("render '" + path("wrong.json") + "' --vdb '" + vdb + "' --out '" +
                                       mDir.string() + "' -q");
    EXPECT_EQ(1, bad.status);
    EXPECT_TRUE(contains(bad.output, vdb +
                                         ": no grid named 'smoke' for the density role (render block "
                                         "grids.density); the file has: density, flame, shadow, temperature, velocity"))
        << bad.output;
}

TEST_F(RenderCliTest, CompareReportsErrorsAndDifferences)
{
    writeFrames(1, 2);
    ASSERT_EQ(0, render(scene(), "-q").status);
    const CommandResult same = runStoke("compare '" + exr(1) + "' '" + exr(1) + "'");
    EXPECT_EQ(0, same.status) << same.output;
    EXPECT_TRUE(contains(same.output, "PSNR inf dB")) << same.output;
    const CommandResult differ = runStoke("compare '" + exr(1) + "' '" + exr(2) + "' --fail 0.001 --diff '" +
                                          path("diff.exr") + "'");
    EXPECT_EQ(2, differ.status) << differ.output;
    EXPECT_TRUE(contains(differ.output, "FAILURE"));
    EXPECT_TRUE(fs::exists(path("diff.exr")));
    const CommandResult loose = runStoke("compare '" + exr(1) + "' '" + exr(2) + "' --fail 1e9");
    EXPECT_EQ(0, loose.status) << loose.output;
    const CommandResult missing = runStoke("compare '" + exr(1) + "' '" + path("nope.exr") + "'");
    EXPECT_EQ(1, missing.status);
    EXPECT_TRUE(contains(missing.output, "stoke: error: " + path("nope.exr") + ": no such image file"))
        << missing.output;
    std::ofstream(path("junk.exr")) << "junk";
    const CommandResult junk = runStoke("compare '" + path("junk.exr") + "' '" + exr(1) + "'");
    EXPECT_EQ(1, junk.status);
    EXPECT_TRUE(contains(junk.output, path("junk.exr") + ": cannot read the image")) << junk.output;
    const CommandResult size = runStoke("compare '" + exr(1) + "' '" + path("preview/cli.0001.png") + "'");
    EXPECT_EQ(1, size.status);
    EXPECT_TRUE(contains(size.output, "cannot be compared")) << size.output;
}

TEST_F(RenderCliTest, RenderBlockErrorsNameTheKey)
{
    writeFrames(1, 1);
    const std::string file = scene(R"(, "volume": {"densty_scale": 3})");
    const CommandResult r = render(file, "-q");
    EXPECT_EQ(1, r.status);
    EXPECT_TRUE(contains(r.output, "stoke: error: " + file + ": /render/volume/densty_scale: unknown key (expected "
                                                            "one of: albedo, anisotropy, density_scale, emission)"))
        << r.output;
    const std::string g = scene(R"(, "volume": {"anisotropy": 1.5})");
    const CommandResult aniso = render(g, "-q");
    EXPECT_TRUE(contains(aniso.output, g + ": /render/volume/anisotropy: expected a number in (-1, 1) "
                                           "(Henyey-Greenstein g), got 1.5"))
        << aniso.output;
    const CommandResult res = render(scene(), "--resolution 12by4 -q");
    EXPECT_EQ(1, res.status);
    EXPECT_TRUE(contains(res.output, "--resolution: expected WxH")) << res.output;
    // `stoke run` checks the render block before it simulates.
    const CommandResult run = runStoke("run '" + file + "' --out '" + path("run") + "' -q");
    EXPECT_EQ(1, run.status);
    EXPECT_TRUE(contains(run.output, "/render/volume/densty_scale: unknown key")) << run.output;
    EXPECT_FALSE(fs::exists(path("run/cache"))) << "nothing was simulated";
}

TEST_F(RenderCliTest, RunSimulatesThenRendersEveryFrame)
{
    const CommandResult r = runStoke("run '" + scenePath("render_run.json") + "' --out '" + mDir.string() + "' -q");
    ASSERT_EQ(0, r.status) << r.output;
    for (int f : {1, 2}) {
        EXPECT_TRUE(fs::exists(cacheFramePath(mDir.string(), "render_run", f)));
        EXPECT_TRUE(fs::exists(path("render/render_run.000" + std::to_string(f) + ".exr")));
        EXPECT_TRUE(fs::exists(path("preview/render_run.000" + std::to_string(f) + ".png")));
    }
    const ExrFile e = readImage(path("render/render_run.0002.exr"));
    EXPECT_EQ(48, e.width);
    EXPECT_EQ(36, e.height);
    float alpha = 0.f;
    for (size_t p = 0; p < size_t(e.width * e.height); ++p) alpha = std::max(alpha, e.pixels[p * 11 + 3]);
    EXPECT_GT(alpha, 0.05f) << "the emitted smoke shows";
}

TEST_F(RenderCliTest, RenderBenchReportsStokesTimeAndVdbRendersOrWhyNot)
{
    const CommandResult r = runStoke("render-bench --size 16 --resolution 32x18 --repeats 1 -q");
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_TRUE(contains(r.output, "render benchmark: synthetic fire, 16^3, 32x18, 1 spp")) << r.output;
    EXPECT_TRUE(contains(r.output, "  stoke ")) << r.output;
    EXPECT_TRUE(contains(r.output, "  vdb_render ")) << r.output;
}

TEST_F(RenderCliTest, RenderBenchOfASceneReportsEachFeaturesCost)
{
    fs::create_directories(mDir / "cache");
    writeSyntheticFireFrame(cacheFramePath(mDir.string(), "render_features", 1), 24, 1, false, /*motion=*/true);
    const CommandResult r = runStoke("render-bench --scene '" + scenePath("render_features.json") + "' --cache '" +
                                     mDir.string() + "' --resolution 32x18 --spp 1 --repeats 1 -q");
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_TRUE(contains(r.output, "frame 1 (" + cacheFramePath(mDir.string(), "render_features", 1) +
                                       "), 32x18, 1 spp"))
        << r.output;
    for (const char* feature : {"every feature", "points", "motion blur", "ground", "fire light"})
        EXPECT_TRUE(contains(r.output, std::string("  ") + feature + " ")) << feature << "\n" << r.output;
    EXPECT_FALSE(contains(r.output, "colliders")) << "the frame has none: " << r.output;
    const CommandResult missing = runStoke("render-bench --scene '" + scenePath("render_features.json") +
                                           "' --cache '" + path("nowhere") + "' -q");
    EXPECT_EQ(1, missing.status);
    EXPECT_TRUE(contains(missing.output, "no cache frames of scene 'render_features' in " + path("nowhere") +
                                             "/cache; run `stoke sim` first or pass --cache"))
        << missing.output;
}

}  // namespace
}  // namespace stoke
