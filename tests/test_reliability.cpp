// What a run promises when the machine misbehaves: every writer says the operating system's reason
// when a write fails and keeps the file it would have replaced, a run that cannot write says which
// frames are complete, and the output folder's lock admits one writer (or several sharing ones).
// A full disk is made by linking the writer's temporary (PATH.tmp.<pid>) to /dev/full, where every
// write fails with ENOSPC.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "render/exr_output.h"
#include "solver/core/errors.h"
#include "solver/io/obj_writer.h"
#include "solver/io/output_lock.h"
#include "solver/io/vdb_cache.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#include "tests/run_test_support.h"
#include "tests/sim_test_scenes.h"

namespace fs = std::filesystem;

namespace stoke {
namespace {

using test::readBytes;

class FullDisk : public test::RunDirTest {
protected:
    void SetUp() override
    {
        if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
        test::RunDirTest::SetUp();
    }
    // Makes the next atomic write of `path` in this process fail as on a full disk.
    std::string fillDiskFor(const std::string& path)
    {
        const std::string tmp = path + ".tmp." + std::to_string(long(::getpid()));
        fs::create_symlink("/dev/full", tmp);
        return tmp;
    }
    static std::string noSpace() { return std::strerror(ENOSPC); }
};

TEST_F(FullDisk, CheckpointSaysWhyAndKeepsBothGenerations)
{
    const Scene sc = test::smallPlume(12);
    RunOptions o;
    o.outDir = dir("run");
    o.lastFrame = 2;
    runSimulation(sc, o);
    const std::string newest = checkpointPath(dir("run"), sc.name), previous = previousCheckpointPath(newest);
    const std::string newestBytes = readBytes(newest), previousBytes = readBytes(previous);
    SmokeSolver solver(sc);
    const std::string tmp = fillDiskFor(newest);
    EXPECT_EQ(newest + ": could not write (" + tmp + ": write failed (" + noSpace() + "))",
              test::errorMessage([&] { writeCheckpoint(newest, {3, 0.125, 0}, solver); }));
    EXPECT_EQ(newestBytes, readBytes(newest));
    EXPECT_EQ(previousBytes, readBytes(previous));
    EXPECT_FALSE(fs::exists(fs::symlink_status(tmp)));
}

TEST_F(FullDisk, MeshAndImagesSayWhy)
{
    TriangleMesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh.triangles = {{0u, 1u, 2u}};
    const std::string obj = dir("m.obj");
    std::string tmp = fillDiskFor(obj);
    EXPECT_EQ(obj + ": could not write (" + tmp + ": write failed (" + noSpace() + "))",
              test::errorMessage([&] { writeObjFile(obj, mesh, {}, "a triangle"); }));
    EXPECT_FALSE(fs::exists(obj));

    const Film film(8, 4);
    const std::string png = dir("f.png");
    tmp = fillDiskFor(png);
    EXPECT_EQ(png + ": could not write (" + tmp + ": write failed (" + noSpace() + "))",
              test::errorMessage([&] { writePreviewPng(png, film, 0.f); }));
    const std::string exr = dir("f.exr");
    const Camera camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 40.f, 8, 4);
    tmp = fillDiskFor(exr);
    EXPECT_EQ(exr + ": could not write (" + tmp + ": write failed (" + noSpace() + "))",
              test::errorMessage([&] { writeFrameExr(exr, film, camera, ExrMetadata{}); }));
    // Without the full disk the same calls write images OpenImageIO reads back.
    writeFrameExr(exr, film, camera, ExrMetadata{});
    writePreviewPng(png, film, 0.f);
    EXPECT_GT(fs::file_size(exr), 0u);
    EXPECT_GT(fs::file_size(png), 0u);
}

// A run whose third frame cannot be written: the error gives the reason and the frames that are
// complete, and a --resume once there is room finishes the run.
TEST_F(FullDisk, RunSaysWhichFramesAreKeptAndResumes)
{
    const Scene sc = test::smallPlume(12);
    RunOptions o;
    o.outDir = dir("run");
    o.lastFrame = 4;
    fs::create_directories(dir("run") + "/cache");
    const std::string third = cacheFramePath(dir("run"), sc.name, 3);
    const std::string tmp = fillDiskFor(third);
    EXPECT_EQ(third + ": could not write (" + tmp + ": write failed (" + noSpace() + ")); frames 1-2 are complete in " +
                  dir("run") + " and kept; continue with --resume",
              test::errorMessage([&] { runSimulation(sc, o); }));
    EXPECT_FALSE(fs::exists(third));
    EXPECT_EQ(2, readCheckpointHeader(checkpointPath(dir("run"), sc.name)).frame);
    o.resume = true;
    EXPECT_EQ(4, runSimulation(sc, o).lastCompleteFrame);
    RunOptions straight;
    straight.outDir = dir("straight");
    straight.lastFrame = 4;
    runSimulation(sc, straight);
    for (int f = 1; f <= 4; ++f)
        EXPECT_EQ(readBytes(cacheFramePath(dir("straight"), sc.name, f)),
                  readBytes(cacheFramePath(dir("run"), sc.name, f)))
            << "frame " << f;
}

using OutputLockTest = test::RunDirTest;

// Within one process a folder is claimed again at no cost (stoke run: the sim, then the render),
// and the lock file names the holder for a refused run's message.
TEST_F(OutputLockTest, ReentrantInOneProcessAndRecordsTheHolder)
{
    const std::string out = dir("out");
    {
        const OutputLock a(out, "stoke run");
        const OutputLock b(out, "stoke sim");
        const OutputLock c(out, "stoke render", OutputLock::Mode::Shared);
        const std::string record = readBytes(OutputLock::lockPath(out));
        EXPECT_EQ(0u, record.rfind("stoke run, pid " + std::to_string(long(::getpid())) + " on host ", 0)) << record;
        EXPECT_EQ(256u, record.size());
    }
    EXPECT_TRUE(fs::is_directory(out));
    std::ofstream(dir("file")) << "x";
    const std::string msg = test::errorMessage([&] { const OutputLock d(dir("file"), "stoke sim"); });
    EXPECT_EQ(0u, msg.rfind(dir("file") + ": could not create the folder (", 0)) << msg;
}

}  // namespace
}  // namespace stoke
