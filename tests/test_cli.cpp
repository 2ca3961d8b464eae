// The stoke command as a user runs it: flags documented in --help, exit codes, one clear message
// per error, a small scene simulated end to end.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Result {
    int status = -1;
    std::string output;  // stdout and stderr together
};

Result run(const std::string& args)
{
    Result r;
    const std::string cmd = std::string(STOKE_BINARY) + " " + args + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::array<char, 4096> buf;
    size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    const int st = pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

class CliTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() /
               ("stoke_cli_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string write(const std::string& name, const std::string& text)
    {
        const std::string path = (mDir / name).string();
        std::ofstream(path) << text;
        return path;
    }
    // Starts `stoke sim` on the tiny scene made 400 frames long into `out`, in the background with
    // its stderr in `log`, and waits for its first frame. Returns its pid and, in *scenePath, the
    // scene file.
    pid_t startLongRun(const std::string& out, const std::string& log, std::string* scenePath);
    fs::path mDir;
};

const char* kTinyScene = R"({
  "domain": {"min": [0, 0, 0], "max": [0.5, 0.75, 0.5], "voxel_size": 0.0625,
             "boundary": {"y+": {"type": "open"}}},
  "time": {"fps": 24, "start_frame": 1, "end_frame": 3},
  "sources": [{"shape": {"type": "sphere", "center": [0.25, 0.15, 0.25], "radius": 0.1},
               "density": 2, "temperature": 600}]
})";

pid_t CliTest::startLongRun(const std::string& out, const std::string& log, std::string* scenePath)
{
    std::string scene = kTinyScene;
    const std::string endFrame = "\"end_frame\": 3";
    scene.replace(scene.find(endFrame), endFrame.size(), "\"end_frame\": 400");
    *scenePath = write("tiny.json", scene);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* f = freopen(log.c_str(), "w", stderr);
        (void)f;
        execl(STOKE_BINARY, STOKE_BINARY, "sim", scenePath->c_str(), "--out", out.c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
    }
    const std::string first = out + "/cache/tiny.0001.vdb";
    for (int n = 0; n < 600 && pid > 0 && !fs::exists(first); ++n) usleep(50000);
    EXPECT_TRUE(fs::exists(first)) << "the first frame should appear within 30 s";
    return fs::exists(first) ? pid : -1;
}

TEST_F(CliTest, VersionAndHelpListEveryFlag)
{
    EXPECT_EQ("stoke 0.1.0\n", run("--version").output);
    const Result sim = run("sim --help");
    EXPECT_EQ(0, sim.status);
    for (const char* flag : {"--out", "--frames", "--backend", "--device", "--threads", "--resume", "--quiet"})
        EXPECT_NE(std::string::npos, sim.output.find(flag)) << flag;
    const Result bench = run("bench --help");
    for (const char* flag :
         {"--res", "--backend", "--device", "--steps", "--warmup", "--kind", "--particles", "--scene", "--json",
          "--sparse", "--sparse-fraction", "--sparse-frames", "--upres", "--upres-factor", "--upres-frames"})
        EXPECT_NE(std::string::npos, bench.output.find(flag)) << flag;
    EXPECT_EQ(0, run("info --help").status);
    EXPECT_NE(0, run("").status) << "a subcommand is required";
}

TEST_F(CliTest, InfoPrintsThePlans)
{
    const Result info = run("info " + std::string(STOKE_SOURCE_DIR) + "/scenes/plume.json");
    ASSERT_EQ(0, info.status) << info.output;
    for (const char* word : {"cells", "mm", "at peak", "fps", "substeps", "stats.jsonl", ".vdb"})
        EXPECT_NE(std::string::npos, info.output.find(word)) << word << "\n" << info.output;
}

// `stoke info` says which pressure solve runs, for liquids as for gases, and that the OpenCL
// backend runs MGPCG whatever pressure.solver says.
TEST_F(CliTest, InfoPrintsThePressureSolveThatRuns)
{
    const Result dam = run("info " + std::string(STOKE_SOURCE_DIR) + "/scenes/dam_break.json");
    ASSERT_EQ(0, dam.status) << dam.output;
    EXPECT_NE(std::string::npos,
              dam.output.find("pressure  mgpcg (CG preconditioned by multigrid) with the ghost-fluid free surface"))
        << dam.output;
    const std::string pcg = write("pcg.json", R"({"domain": {"min": [0, 0, 0], "max": [1, 1, 1],
                                                             "resolution": [8, 8, 8]},
                                                  "pressure": {"solver": "pcg"}})");
    const Result info = run("info " + pcg);
    ASSERT_EQ(0, info.status) << info.output;
    EXPECT_NE(std::string::npos, info.output.find("pressure  pcg (CG preconditioned by MIC(0)) to relative residual"))
        << info.output;
    EXPECT_NE(std::string::npos, info.output.find("; --backend opencl runs mgpcg")) << info.output;
}

TEST_F(CliTest, BadSceneIsOneClearMessage)
{
    const std::string path = write("bad.json", R"({"domain": {"min": [0,0,0], "max": [1,1,1], "voxel_size": -0.1}})");
    const Result r = run("sim " + path + " --quiet");
    EXPECT_EQ(1, r.status);
    EXPECT_EQ("stoke: error: " + path + ": /domain/voxel_size: expected a positive number of meters, got -0.1\n",
              r.output);
}

TEST_F(CliTest, SceneTooBigForTheMachineIsRefusedWithTheEstimate)
{
    const std::string path =
        write("huge.json", R"({"domain": {"min": [0,0,0], "max": [1,1,1], "resolution": [1000, 1000, 1000]}})");
    const Result r = run("info " + path);
    EXPECT_EQ(1, r.status);
    EXPECT_NE(std::string::npos, r.output.find("stoke: error: " + path + ": the grid of 1000000000 cells needs about"))
        << r.output;
    EXPECT_NE(std::string::npos, r.output.find("more than this machine's")) << r.output;
}

// A 1 m box of 64^3 cells on tiles of 8 (512 tiles), a sphere of 0.1 m at (0.5, 0.2, 0.5): its cells
// and one more each way (sparse_activity.cpp) lie in tiles 3-4 x 0-2 x 3-4, the padding makes them
// 2-5 x 0-3 x 2-5, 64 tiles.
const char* kSparseScene = R"({
  "domain": {"min": [0, 0, 0], "max": [1, 1, 1], "voxel_size": 0.015625,
             "boundary": {"y+": {"type": "open"}}, "sparse": true},
  "time": {"fps": 24, "start_frame": 1, "end_frame": 2},
  "sources": [{"shape": {"type": "sphere", "center": [0.5, 0.2, 0.5], "radius": 0.1},
               "density": 2, "temperature": 600, "velocity": [0, 1, 0]}]
})";

TEST_F(CliTest, InfoPrintsTheDenseAndTheSparseEstimatesOfASparseScene)
{
    const Result info = run("info " + write("sparse.json", kSparseScene));
    ASSERT_EQ(0, info.status) << info.output;
    for (const char* words :
         {"at peak on the dense grid", "at the first frame on the sparse domain (tiles of 8 cells, padding 1)",
          "64 of 512 tiles active (12.5%, 32768 cells), projection box 32 x 32 x 32 cells",
          "memory grows with the smoke"})
        EXPECT_NE(std::string::npos, info.output.find(words)) << words << "\n" << info.output;
    // The shipped 1024^3 box: its dense grid (about 113 GB) need not fit, its first frame's tiles do.
    const Result tall = run("info " + std::string(STOKE_SOURCE_DIR) + "/scenes/tall_plume.json");
    ASSERT_EQ(0, tall.status) << tall.output;
    EXPECT_NE(std::string::npos, tall.output.find("1024 x 1024 x 1024 = 1073741824 cells")) << tall.output;
    EXPECT_NE(std::string::npos, tall.output.find("of 2097152 tiles active")) << tall.output;
    // A plain scene has the one estimate.
    const Result dense = run("info " + write("tiny.json", kTinyScene));
    EXPECT_EQ(std::string::npos, dense.output.find("sparse")) << dense.output;
}

TEST_F(CliTest, SparseSceneWhoseFirstFrameDoesNotFitIsRefusedWithBothEstimates)
{
    // A source filling the box switches every tile on at once.
    const std::string path = write("full.json", R"({
      "domain": {"min": [0,0,0], "max": [1,1,1], "resolution": [1000, 1000, 1000], "sparse": true,
                 "boundary": {"y+": {"type": "open"}}},
      "sources": [{"shape": {"type": "box", "min": [0, 0, 0], "max": [1, 1, 1]}, "density": 1}]})");
    const Result r = run("info " + path);
    EXPECT_EQ(1, r.status);
    EXPECT_NE(std::string::npos, r.output.find("stoke: error: " + path + ": the sparse domain needs about "))
        << r.output;
    EXPECT_NE(std::string::npos, r.output.find(" at its first frame (1953125 of 1953125 tiles active), more than this "
                                               "machine's "))
        << r.output;
    EXPECT_NE(std::string::npos, r.output.find("(the dense grid of 1000000000 cells would need about ")) << r.output;
}

// `stoke bench --kind liquid`: the standard dam break at res x res/2 x res/2, its particles and
// particles per second, and GB/s for every liquid stage but the sources (no bytes model).
TEST_F(CliTest, BenchTimesTheStandardLiquidStepWithItsBytesModels)
{
    const std::string json = (mDir / "liquid.json").string();
    const Result r = run("bench --kind liquid --res 32 --steps 1 --warmup 0 --particles 0 --collider-mesh \"\" "
                         "--quiet --json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_NE(std::string::npos, r.output.find("cpu 32x16x16 (standard liquid step)")) << r.output;
    const nlohmann::json doc = nlohmann::json::parse(std::ifstream(json));
    ASSERT_EQ(1u, doc["runs"].size());
    const nlohmann::json& run0 = doc["runs"][0];
    // 15% of the 8192 cells at 8 particles a cell (the column 0.5 x 0.6 x 1 m of the 2 x 1 x 1 m tank).
    EXPECT_NEAR(0.15 * 8192 * 8, run0["particles"].get<double>(), 0.15 * 8192 * 8 * 0.05);
    EXPECT_GT(run0["particles_per_second"].get<double>(), 0.0);
    for (const char* stage : {"p2g", "classify", "extrapolate", "gravity", "surface", "project", "g2p",
                              "advect_particles", "reseed"})
        EXPECT_GT(run0["stages"][stage]["gb_s"].get<double>(), 0.0) << stage;
    EXPECT_TRUE(run0["stages"]["sources"]["gb_s"].is_null());
}

// An OpenCL run reports the most its device buffers held at once: at least the step's own fields
// (the velocity, density, temperature and pressure at 4 bytes a sample, 24 B/cell) and, with the
// stages' scratch shared, under the issue's 120 B/cell; the CPU run has no device figure.
TEST_F(CliTest, BenchReportsTheDeviceBuffersOfAnOpenClRun)
{
    const std::string json = (mDir / "device.json").string();
    const Result r = run("bench --backend cpu,opencl --kind smoke,liquid --res 32 --steps 1 --warmup 0 "
                         "--particles 0 --collider-mesh \"\" --quiet --json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    const nlohmann::json doc = nlohmann::json::parse(std::ifstream(json));
    int openCl = 0;
    for (const nlohmann::json& run : doc["runs"]) {
        if (run["backend"] == "cpu") {
            EXPECT_FALSE(run.contains("device_bytes_per_cell"));
            continue;
        }
        ++openCl;
        if (run["scene"] == "standard smoke step") {
            EXPECT_GE(run["device_bytes_per_cell"].get<double>(), 24.0) << run.dump();
            EXPECT_LE(run["device_bytes_per_cell"].get<double>(), 120.0) << run.dump();
            continue;
        }
        // A liquid particle keeps its position and velocity twice (the sort's two sets) and an id,
        // key and order of 4 bytes: at least 64 bytes.
        EXPECT_GE(run["device_bytes_per_particle"].get<double>(), 64.0) << run.dump();
        EXPECT_LE(run["device_bytes_per_particle"].get<double>(), 256.0) << run.dump();
        EXPECT_GT(run["device_grid_bytes_per_cell"].get<double>(), 24.0) << run.dump();
    }
    EXPECT_EQ(2, openCl) << r.output;
    EXPECT_NE(std::string::npos, r.output.find("(device buffers at most ")) << r.output;
}

// `stoke bench --sparse` on a small tall plume (16 x 64 x 16): both solvers timed from one state,
// the ratios in the JSON; a sparse --scene on the ordinary bench counts its active cells.
TEST_F(CliTest, BenchTimesTheSparseDomainAgainstTheDenseGrid)
{
    const std::string json = (mDir / "sparse.json").string();
    Result r = run("bench --sparse --res 16 --steps 2 --warmup 1 --quiet --json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_NE(std::string::npos, r.output.find("sparse case: tall plume 16x64x16 (tiles of 8 cells, padding 1)"))
        << r.output;
    nlohmann::json doc = nlohmann::json::parse(std::ifstream(json));
    ASSERT_EQ(1u, doc["sparse"].size());
    const nlohmann::json& c = doc["sparse"][0];
    EXPECT_EQ((std::vector<int>{16, 64, 16}), c["resolution"].get<std::vector<int>>());
    EXPECT_TRUE(c["growth"]["reached"].get<bool>());
    EXPECT_GE(c["growth"]["active_fraction"].get<double>(), 0.1);
    EXPECT_GT(c["sparse"]["active_cells"].get<double>(), 0.0);
    EXPECT_LT(c["sparse"]["active_cells"].get<double>(), 16.0 * 64 * 16);
    EXPECT_EQ(1.0, c["dense"]["active_fraction"].get<double>());
    for (const char* key : {"sparse_over_dense_step", "sparse_over_dense_ms_per_million_cells",
                            "sparse_peak_bytes_per_active_cell", "sparse_peak_over_active_cells_at_dense_bytes"})
        EXPECT_GT(c["ratios"][key].get<double>(), 0.0) << key;
    for (const char* stage : {"sources", "advection", "forces", "pressure"}) {
        EXPECT_TRUE(c["sparse"]["stages"].contains(stage)) << stage;
        EXPECT_TRUE(c["dense"]["stages"].contains(stage)) << stage;
    }

    // A sparse scene file through --sparse, and through the ordinary --scene bench.
    const std::string scene = write("scene.json", kSparseScene);
    r = run("bench --sparse --scene " + scene + " --res 32 --steps 1 --warmup 0 --quiet --json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    doc = nlohmann::json::parse(std::ifstream(json));
    EXPECT_EQ((std::vector<int>{32, 32, 32}), doc["sparse"][0]["resolution"].get<std::vector<int>>());
    r = run("bench --scene " + scene + " --res 32 --steps 1 --warmup 0 --particles 0 --collider-mesh \"\" --quiet "
            "--json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    doc = nlohmann::json::parse(std::ifstream(json));
    const double fraction = doc["runs"][0]["active_fraction"].get<double>();
    EXPECT_GT(fraction, 0.0);
    EXPECT_LE(fraction, 1.0);

    // The sparse domain is CPU-only so far: another backend is skipped with its reason.
    r = run("bench --sparse --res 16 --backend opencl --steps 1 --warmup 0 --quiet --json " + json);
    if (r.output.find("not available in this build") != std::string::npos) return;
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_NE(std::string::npos, r.output.find("opencl 16x64x16 (tall plume, sparse): skipped: ")) << r.output;
    doc = nlohmann::json::parse(std::ifstream(json));
    ASSERT_EQ(1u, doc["skipped"].size());
    EXPECT_NE(std::string::npos, doc["skipped"][0]["reason"].get<std::string>().find("cpu backend only"));
}

// `stoke bench --upres` on a small grid (16^3 coarse, 32^3 fine): the stage against the coarse step
// and the dense fine step of the same run, its share of the fine cells and its memory in the JSON.
TEST_F(CliTest, BenchTimesTheUpresStageAgainstTheCoarseAndTheDenseFineSteps)
{
    const std::string json = (mDir / "upres.json").string();
    Result r = run("bench --upres --res 16 --upres-frames 4 --steps 2 --warmup 0 --quiet --json " + json);
    ASSERT_EQ(0, r.status) << r.output;
    EXPECT_NE(std::string::npos,
              r.output.find("up-res case: standard smoke step 16^3 at factor 2 (fine 32^3), cpu, grown 4 frames"))
        << r.output;
    const nlohmann::json doc = nlohmann::json::parse(std::ifstream(json));
    ASSERT_EQ(1u, doc["upres"].size());
    const nlohmann::json& c = doc["upres"][0];
    EXPECT_EQ((std::vector<int>{32, 32, 32}), c["fine_resolution"].get<std::vector<int>>());
    EXPECT_GT(c["upres_ms_median"].get<double>(), 0.0);
    EXPECT_NEAR(c["step_ms_median"].get<double>(),
                c["coarse_step_ms_median"].get<double>() + c["upres_ms_median"].get<double>(),
                0.5 * c["step_ms_median"].get<double>())
        << "medians of sums against sums of medians";
    EXPECT_GT(c["swept_fraction"].get<double>(), 0.0);
    EXPECT_LE(c["swept_fraction"].get<double>(), 1.0);
    EXPECT_GT(c["dense_fine_step_ms_median"].get<double>(), 0.0);
    EXPECT_GT(c["upres_fine_fields"].get<double>(), 2.0) << "density, temperature and more";
    EXPECT_GT(c["upres_fine_fields_held"].get<double>(), 2.0) << "density, temperature and more";
    r = run("bench --upres --sparse --res 16");
    EXPECT_EQ("stoke: error: --sparse and --upres: one case a run\n", r.output);
}

TEST_F(CliTest, BadFramesAndBackendAreRefused)
{
    const std::string path = write("tiny.json", kTinyScene);
    Result r = run("sim " + path + " --frames 5-2");
    EXPECT_EQ(1, r.status);
    EXPECT_EQ("stoke: error: --frames: expected A-B with 0 <= A <= B (or a single frame), got \"5-2\"\n", r.output);
    r = run("sim " + path + " --backend vulkan");
    EXPECT_EQ(1, r.status);
    // The list names every backend of this build: cpu, then opencl where it was built.
    EXPECT_EQ(0u, r.output.find("stoke: error: --backend: \"vulkan\" is not available in this build (available: cpu"))
        << r.output;
    r = run("bench --backend cpu,metal --res 8");
    EXPECT_EQ(1, r.status);
    EXPECT_EQ(0u, r.output.find("stoke: error: --backend: \"metal\" is not available in this build (available: cpu"))
        << r.output;
    r = run("bench --kind water --res 8");
    EXPECT_EQ("stoke: error: --kind: \"water\" is not available in this build (available: smoke, fire, liquid)\n",
              r.output);
}

// The OpenCL backend end to end from the command line, where this build and machine have it: the
// same frames as the CPU backend, within the parity suite's tolerance on the total density.
TEST_F(CliTest, OpenClBackendWritesTheSameFramesAsTheCpu)
{
    const Result devices = run("devices");
    if (devices.status != 0 || devices.output.find("device 0") == std::string::npos)
        GTEST_SKIP() << "no OpenCL backend or device here: " << devices.output;
    const std::string path = write("tiny.json", kTinyScene);
    const std::string cpu = (mDir / "cpu").string(), cl = (mDir / "cl").string();
    ASSERT_EQ(0, run("sim " + path + " --quiet --out " + cpu).status);
    const Result r = run("sim " + path + " --quiet --backend opencl --device 0 --out " + cl);
    ASSERT_EQ(0, r.status) << r.output;
    std::ifstream a(cpu + "/stats.jsonl"), b(cl + "/stats.jsonl");
    std::string la, lb;
    int frames = 0;
    while (std::getline(a, la) && std::getline(b, lb)) {
        const auto ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
        const double da = ja["total_density"].get<double>(), db = jb["total_density"].get<double>();
        EXPECT_NEAR(da, db, 1e-4 * std::max(da, 1e-12)) << "frame " << ja["frame"];  // relative 1e-4
        ++frames;
    }
    EXPECT_EQ(3, frames);
    EXPECT_TRUE(fs::exists(cl + "/cache/tiny.0003.vdb"));
}

TEST_F(CliTest, SimWritesCachesStatsAndPlainProgressLines)
{
    const std::string path = write("tiny.json", kTinyScene);
    const std::string out = (mDir / "out").string();
    const Result r = run("sim " + path + " --out " + out + " --threads 1");
    ASSERT_EQ(0, r.status) << r.output;
    for (int f = 1; f <= 3; ++f) {
        char name[64];
        std::snprintf(name, sizeof name, "/cache/tiny.%04d.vdb", f);
        EXPECT_TRUE(fs::exists(out + name)) << name;
    }
    EXPECT_TRUE(fs::exists(out + "/stats.jsonl"));
    // Not a terminal: one plain line per frame, no carriage returns.
    EXPECT_NE(std::string::npos, r.output.find("frame 3/3 done")) << r.output;
    EXPECT_EQ(std::string::npos, r.output.find('\r'));
    const Result q = run("sim " + path + " --out " + out + " --quiet --frames 2-3 ");
    EXPECT_EQ(0, q.status);
    EXPECT_EQ("", q.output);
}

TEST_F(CliTest, CtrlCKeepsCompleteFramesAndResumeFinishesTheRun)
{
    // A longer run of the tiny scene; SIGINT after its first frame is reported.
    const std::string out = (mDir / "out").string();
    const std::string log = (mDir / "log.txt").string();
    std::string path;
    const pid_t pid = startLongRun(out, log, &path);
    ASSERT_GT(pid, 0);
    kill(pid, SIGINT);
    int st = 0;
    waitpid(pid, &st, 0);
    ASSERT_TRUE(WIFEXITED(st));
    EXPECT_EQ(130, WEXITSTATUS(st));
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(std::string::npos, text.find("stoke: interrupted; frames 1-")) << text;
    EXPECT_NE(std::string::npos, text.find("continue with --resume")) << text;
    // Nothing half-written: no temporary files, and every cache present reads back.
    for (const auto& e : fs::directory_iterator(out + "/cache"))
        EXPECT_EQ(std::string::npos, e.path().string().find(".tmp.")) << e.path();
    const Result resumed = run("sim " + path + " --out " + out + " --resume --quiet --frames 1-6");
    EXPECT_EQ(0, resumed.status) << resumed.output;
    EXPECT_TRUE(fs::exists(out + "/cache/tiny.0006.vdb"));
}

// One writer per output folder: a second sim or render on a folder a run is writing is refused at
// once, naming the holder; the claim dies with a killed run; shared claims (farm render tasks,
// --share-out) run beside each other but not beside a run that holds the folder alone.
TEST_F(CliTest, SecondRunOnABusyFolderIsRefusedAndAKilledRunsClaimDiesWithIt)
{
    const std::string out = (mDir / "out").string();
    std::string path;
    const pid_t pid = startLongRun(out, "/dev/null", &path);
    ASSERT_GT(pid, 0);

    char host[256] = {};
    gethostname(host, sizeof host - 1);
    const std::string refused = "stoke: error: " + out + ": another stoke run is writing this folder (stoke sim, pid " +
                                std::to_string(long(pid)) + " on host " + host +
                                "); wait for it to end or choose another output folder\n";
    const Result sim = run("sim " + path + " --out " + out + " --quiet");
    EXPECT_EQ(1, sim.status);
    EXPECT_EQ(refused, sim.output);
    const Result render = run("render " + path + " --cache " + out + " --quiet");
    EXPECT_EQ(1, render.status);
    EXPECT_EQ(refused, render.output);
    EXPECT_EQ(refused, run("render " + path + " --cache " + out + " --share-out --quiet").output);
    EXPECT_FALSE(fs::exists(out + "/render")) << "a refused render writes nothing";

    kill(pid, SIGKILL);
    int st = 0;
    waitpid(pid, &st, 0);
    const Result resumed = run("sim " + path + " --out " + out + " --resume --quiet --frames 1-2");
    EXPECT_EQ(0, resumed.status) << resumed.output;

    // A shared holder (as a farm task is) admits another shared one and refuses a sim.
    const std::string lock = out + "/.stoke.lock";
    FILE* holder = popen(("flock -s " + lock + " -c 'echo $$; exec sleep 30' 2>&1").c_str(), "r");
    ASSERT_NE(nullptr, holder);
    char line[32] = {};
    ASSERT_NE(nullptr, fgets(line, sizeof line, holder));
    const pid_t sleeper = pid_t(std::atol(line));
    ASSERT_GT(sleeper, 0) << line;
    const Result shared = run("render " + path + " --cache " + out + " --frames 1-2 --share-out --quiet --no-flipbook");
    EXPECT_EQ(0, shared.status) << shared.output;
    const Result alone = run("sim " + path + " --out " + out + " --quiet --frames 1-2");
    EXPECT_EQ(1, alone.status);
    EXPECT_NE(std::string::npos,
              alone.output.find(out + ": another stoke run is writing this folder (stoke render, pid "))
        << alone.output;
    kill(sleeper, SIGKILL);
    pclose(holder);
}

}  // namespace
