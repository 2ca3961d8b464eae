// Whole runs: the same scene gives the same bytes, an interrupted and resumed run equals the
// straight one, stats.jsonl has its keys, and a changed scene is not resumed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "solver/core/errors.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/simulation.h"
#include "tests/run_test_support.h"
#include "tests/sim_test_scenes.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

using test::readBytes;
using test::readStats;

using SimulationTest = test::RunDirTest;

TEST_F(SimulationTest, SameSceneGivesSameBytes)
{
    Scene sc = test::smallPlume(12);
    RunOptions o;
    o.lastFrame = 3;
    o.outDir = dir("a");
    runSimulation(sc, o);
    o.outDir = dir("b");
    runSimulation(sc, o);
    for (int f = 1; f <= 3; ++f) {
        const std::string a = readBytes(cacheFramePath(dir("a"), sc.name, f));
        ASSERT_FALSE(a.empty());
        EXPECT_EQ(a, readBytes(cacheFramePath(dir("b"), sc.name, f))) << "frame " << f;
    }
    EXPECT_EQ(readBytes(checkpointPath(dir("a"), sc.name)), readBytes(checkpointPath(dir("b"), sc.name)));
}

TEST_F(SimulationTest, InterruptedAndResumedRunEqualsStraightRun)
{
    Scene sc = test::smallPlume(12);
    sc.time.cfl = 0.25f;  // several substeps a frame, so that the cut falls inside frame 4
    RunOptions straight;
    straight.outDir = dir("straight");
    straight.lastFrame = 5;
    runSimulation(sc, straight);

    // Stop in the middle of frame 4, as Ctrl-C would.
    std::atomic<bool> cancel{false};
    RunOptions cut = test::stoppingDuringFrame(straight, 4, &cancel);
    cut.outDir = dir("resumed");
    const RunResult first = runSimulation(sc, cut);
    EXPECT_TRUE(first.cancelled);
    EXPECT_EQ(3, first.lastCompleteFrame);
    EXPECT_FALSE(fs::exists(cacheFramePath(dir("resumed"), sc.name, 4)));

    RunOptions resume;
    resume.outDir = dir("resumed");
    resume.lastFrame = 5;
    resume.resume = true;
    const RunResult second = runSimulation(sc, resume);
    EXPECT_EQ(4, second.firstFrame);
    EXPECT_EQ(5, second.lastCompleteFrame);
    for (int f = 1; f <= 5; ++f)
        EXPECT_EQ(readBytes(cacheFramePath(dir("straight"), sc.name, f)),
                  readBytes(cacheFramePath(dir("resumed"), sc.name, f)))
            << "frame " << f;

    // The stats hold each frame once, with the same physics as the straight run.
    const auto a = readStats(dir("straight")), b = readStats(dir("resumed"));
    ASSERT_EQ(5u, a.size());
    ASSERT_EQ(5u, b.size());
    for (size_t n = 0; n < a.size(); ++n) {
        EXPECT_EQ(int(n) + 1, b[n]["frame"].get<int>());
        for (const char* key : {"substeps", "pressure_iterations", "divergence_max", "total_density"})
            EXPECT_EQ(a[n][key], b[n][key]) << key << " of frame " << n + 1;
    }
}

TEST_F(SimulationTest, StatsLinesHaveEveryKey)
{
    Scene sc = test::smallPlume(12);
    RunOptions o;
    o.outDir = dir("s");
    o.lastFrame = 2;
    runSimulation(sc, o);
    const auto lines = readStats(dir("s"));
    ASSERT_EQ(2u, lines.size());
    for (const auto& j : lines) {
        for (const char* key : {"frame", "time_s", "substeps", "dt_s", "max_speed_m_s", "cfl", "pressure_iterations",
                                "pressure_residual", "divergence_max", "total_density", "stage_ms", "active_tiles",
                                "active_fraction", "peak_rss_mb"})
            EXPECT_TRUE(j.contains(key)) << key;
        for (const char* stage : {"sources", "advection", "combustion", "forces", "viscosity", "pressure",
                                  "particles"})
            EXPECT_TRUE(j["stage_ms"].contains(stage)) << stage;
        // Frame f's cache holds the state at t = f / fps (Blender's convention).
        EXPECT_DOUBLE_EQ(j["frame"].get<int>() / double(sc.time.fps), j["time_s"].get<double>());
        EXPECT_LE(j["cfl"].get<double>(), sc.time.cfl * (1 + 1e-6) + 0.0);
        EXPECT_LE(j["substeps"].get<int>(), sc.time.maxSubsteps);
    }
    EXPECT_GT(lines[1]["total_density"].get<double>(), lines[0]["total_density"].get<double>());
    EXPECT_GT(lines[1]["peak_rss_mb"].get<double>(), 1.0);
}

// The tiles a sparse run would keep active: at frame 1 the plume is the source and the smoke just
// above it (8^3 tiles with one tile of padding), a fraction of the 40 x 60 x 40 box.
TEST_F(SimulationTest, StatsCountTheActiveTilesOfASmallSource)
{
    Scene sc = test::smallPlume(40);
    sc.sources[0].shape.radius = 0.05f;  // 2 cells
    RunOptions o;
    o.outDir = dir("tiles");
    o.lastFrame = 1;
    runSimulation(sc, o);
    const auto lines = readStats(dir("tiles"));
    ASSERT_EQ(1u, lines.size());
    const size_t tiles = lines[0]["active_tiles"].get<size_t>();
    const double fraction = lines[0]["active_fraction"].get<double>();
    EXPECT_DOUBLE_EQ(double(tiles) / (5.0 * 8.0 * 5.0), fraction);
    // The source's tile and its 26 neighbours at least, and far from the whole box.
    EXPECT_GE(tiles, 27u);
    EXPECT_LT(fraction, 0.5);
}

TEST_F(SimulationTest, ResumeRefusesAChangedScene)
{
    Scene sc = test::smallPlume(12);
    RunOptions o;
    o.outDir = dir("c");
    o.lastFrame = 1;
    runSimulation(sc, o);
    sc.gas.vorticity = 0.9f;
    o.lastFrame = 2;
    o.resume = true;
    try {
        runSimulation(sc, o);
        FAIL() << "expected an IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(checkpointPath(dir("c"), sc.name) +
                      ": the checkpoint was written with different physical settings than test.json has now; "
                      "run without --resume to start over",
                  std::string(e.what()));
    }
}

TEST_F(SimulationTest, ResumeWithoutCheckpointIsAClearError)
{
    Scene sc = test::smallPlume(12);
    RunOptions o;
    o.outDir = dir("none");
    o.resume = true;
    try {
        runSimulation(sc, o);
        FAIL() << "expected an IoError";
    } catch (const IoError& e) {
        EXPECT_EQ(checkpointPath(dir("none"), sc.name) + ": no checkpoint to resume from", std::string(e.what()));
    }
}

constexpr const char* kChecksumMismatch = ": the checkpoint is damaged (its checksum does not match its content)";

// The small plume's first `frames` frames into `out`; returns the newest and previous checkpoints.
struct Generations {
    std::string newest, previous;
};
Generations runWithGenerations(const Scene& sc, const std::string& out, int frames)
{
    RunOptions o;
    o.outDir = out;
    o.lastFrame = frames;
    runSimulation(sc, o);
    const std::string newest = checkpointPath(out, sc.name);
    return {newest, previousCheckpointPath(newest)};
}

// One flipped bit in the newest checkpoint: it is refused, the resume falls back to the previous
// generation and says so, and the frames it then redoes equal the straight run's.
TEST_F(SimulationTest, DamagedCheckpointFallsBackToThePreviousGeneration)
{
    const Scene sc = test::smallPlume(12);
    runWithGenerations(sc, dir("straight"), 5);
    const Generations g = runWithGenerations(sc, dir("damaged"), 4);
    const std::string &newest = g.newest, &previous = g.previous;
    EXPECT_EQ(dir("damaged") + "/checkpoint/" + sc.name + ".prev.ckpt", previous);
    EXPECT_EQ(4, readCheckpointHeader(newest).frame);
    EXPECT_EQ(3, readCheckpointHeader(previous).frame);
    test::flipByte(newest, std::streamoff(fs::file_size(newest) / 2));
    EXPECT_EQ(newest + kChecksumMismatch, test::errorMessage([&] { readCheckpointHeader(newest); }));

    std::vector<std::string> warnings;
    RunOptions resume;
    resume.outDir = dir("damaged");
    resume.lastFrame = 5;
    resume.resume = true;
    resume.onWarning = [&](const std::string& w) { warnings.push_back(w); };
    const RunResult r = runSimulation(sc, resume);
    EXPECT_EQ(4, r.firstFrame);
    ASSERT_EQ(1u, warnings.size());
    EXPECT_EQ(newest + kChecksumMismatch + "; resuming from the previous checkpoint, " + previous + " (frame 3)",
              warnings[0]);
    for (int f = 1; f <= 5; ++f)
        EXPECT_EQ(readBytes(cacheFramePath(dir("straight"), sc.name, f)),
                  readBytes(cacheFramePath(dir("damaged"), sc.name, f)))
            << "frame " << f;
    EXPECT_EQ(5u, readStats(dir("damaged")).size());
    EXPECT_EQ(readBytes(checkpointPath(dir("straight"), sc.name)), readBytes(newest));
}

TEST_F(SimulationTest, ResumeRefusesWhenBothGenerationsAreDamaged)
{
    const Scene sc = test::smallPlume(12);
    const Generations g = runWithGenerations(sc, dir("both"), 2);
    const std::string &newest = g.newest, &previous = g.previous;
    test::flipByte(newest, 100);
    test::flipByte(previous, std::streamoff(fs::file_size(previous)) - 3);
    RunOptions o;
    o.outDir = dir("both");
    o.resume = true;
    o.lastFrame = 3;
    EXPECT_EQ(newest + kChecksumMismatch + "; the previous generation cannot be used either (" + previous +
                  kChecksumMismatch + "); run without --resume to start over",
              test::errorMessage([&] { runSimulation(sc, o); }));
    EXPECT_FALSE(fs::exists(cacheFramePath(dir("both"), sc.name, 3)));
}

// A kill between the two renames leaves no newest file; a truncated or foreign one is refused.
TEST_F(SimulationTest, MissingTruncatedOrForeignCheckpoints)
{
    const Scene sc = test::smallPlume(12);
    const Generations g = runWithGenerations(sc, dir("gone"), 3);
    const std::string &newest = g.newest, &previous = g.previous;
    const std::string bytes = readBytes(newest);

    fs::remove(newest);
    std::vector<std::string> warnings;
    RunOptions resume;
    resume.outDir = dir("gone");
    resume.lastFrame = 3;
    resume.resume = true;
    resume.onWarning = [&](const std::string& w) { warnings.push_back(w); };
    EXPECT_EQ(3, runSimulation(sc, resume).firstFrame);
    ASSERT_EQ(1u, warnings.size());
    EXPECT_EQ(newest + ": the checkpoint is missing (the run was stopped while replacing it); resuming from the "
                       "previous checkpoint, " + previous + " (frame 2)",
              warnings[0]);
    EXPECT_EQ(bytes, readBytes(newest)) << "frame 3 redone, to the same state";

    std::ofstream(newest, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size() - 9));
    EXPECT_EQ(newest + kChecksumMismatch, test::errorMessage([&] { readCheckpointHeader(newest); }));
    std::ofstream(newest, std::ios::binary | std::ios::trunc).write(bytes.data(), 12);
    EXPECT_EQ(newest + ": checkpoint is truncated", test::errorMessage([&] { readCheckpointHeader(newest); }));
    std::string older = bytes;
    older[7] = '3';
    std::ofstream(newest, std::ios::binary | std::ios::trunc).write(older.data(), std::streamsize(older.size()));
    EXPECT_EQ(newest + ": the checkpoint was written by another version of stoke (format 3, this one reads 4); "
                       "run without --resume to start over",
              test::errorMessage([&] { readCheckpointHeader(newest); }));
}

}  // namespace
}  // namespace stoke
