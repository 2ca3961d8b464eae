// `stoke bench --sparse` (bench_sparse.h). The dense solver starts from the sparse solver's state
// at the end of the growth (denseState(), inactive space as ambient air at rest), which a
// checkpoint in the temporary folder carries past the sparse timing: holding it as dense arrays
// meanwhile would count the dense grid's memory in the sparse peak.
#include "app/bench_sparse.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/backend.h"
#include "app/bench.h"
#include "app/bench_timing.h"
#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/core/process_memory.h"
#include "solver/sim/bench_scenes.h"
#include "solver/sim/checkpoint.h"
#include "solver/sim/simulation.h"
#include "solver/sim/smoke_solver.h"
#include "solver/sim/sparse_activity.h"
#include "solver/sim/sparse_smoke_solver.h"
#include "solver/sim/step_lists.h"

namespace stoke {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

double activeFraction(const SparseSmokeSolver& s)
{
    const TileIndex& cells = s.sparseGrid().cells();
    return double(cells.slotCount()) / double(cells.latticeSize());
}

// The case at `res`: the standard tall plume (res x 4 res x res), or the --scene file resampled so
// that its longest axis has res cells, on the sparse domain (its own settings, else the defaults).
Scene sparseCaseScene(const BenchOptions& o, int res)
{
    if (o.scenePath.empty()) return tallPlumeScene(res);
    Scene s = resampledScene(o.scenePath, res);
    s.sparse.enabled = true;
    return s;
}

// The sparse case on the CPU: growth, the sparse timing, the dense timing from the growth's end.
Json sparseRun(const Scene& scene, const std::string& label, const BenchOptions& o, double baselineRss)
{
    const GridSpec& g = scene.grid;
    char dims[64];
    std::snprintf(dims, sizeof dims, "%dx%dx%d", g.nx, g.ny, g.nz);
    const std::string what = "sparse " + label + " " + dims;

    // Growth: frame by frame with the frame loop's substeps, until enough tiles are active.
    auto sparse = std::make_unique<SparseSmokeSolver>(scene);
    double fraction = 0.0;
    const Growth grown = growState(
        sparse.get(), scene, o.sparseMaxFrames,
        [&] {
            fraction = activeFraction(*sparse);
            return fraction >= o.sparseFraction;
        },
        [&](const Growth& gr) {
            if (!o.quiet)
                std::fprintf(stderr, "\rbench %s: growing, frame %d, %.1f%% of the tiles active", what.c_str(),
                             gr.frame - 1, 100.0 * activeFraction(*sparse));
        });
    const int frames = grown.frames, substeps = grown.substeps, frame = grown.frame;
    const double t = grown.t, growthSeconds = grown.seconds;
    if (!o.quiet) std::fprintf(stderr, "\n");
    // The timed steps all take the planner's first substep of the next frame, the same for both.
    const float dt = plannedDt(*sparse, scene, grown);

    const std::string ckpt =
        (std::filesystem::temp_directory_path() / ("stoke_bench_sparse_" + std::to_string(::getpid()) + ".ckpt"))
            .string();
    struct RemoveAtExit {
        std::string path;
        ~RemoveAtExit()
        {
            std::error_code ec;
            std::filesystem::remove(path, ec);
            std::filesystem::remove(previousCheckpointPath(path), ec);
        }
    } removeCheckpoint{ckpt};
    writeCheckpoint(ckpt, CheckpointHeader{frame - 1, t, 0}, *sparse);

    const std::vector<StageId> stages = sceneStages(scene);
    resetPeakRss();
    const TimedSteps sp = timeSteps(sparse.get(), stages, dt, t, frame, o.warmupSteps, o.steps, what, o.quiet);
    const double sparseRss = peakRssMb();
    const std::array<int, 3> box = activeTileBox(sparse->sparseGrid().mask(), g);
    const size_t boxCells = size_t(box[0]) * size_t(box[1]) * size_t(box[2]);
    const size_t activeCellsNow = sparse->sparseGrid().activeCells();
    const size_t tiles = sparse->sparseGrid().cells().latticeSize();
    sparse.reset();

    // The dense solver from the growth's end: the checkpoint into a fresh sparse solver, its dense
    // state into the dense solver; the state's arrays are freed before the peak is reset.
    Scene denseScene = scene;
    denseScene.sparse.enabled = false;
    auto dense = std::make_unique<SmokeSolver>(denseScene);
    {
        SolverState state;
        {
            SparseSmokeSolver fresh(scene);
            readCheckpoint(ckpt, &fresh);
            state = fresh.denseState();
        }
        dense->restore(state, nullptr);
    }
    resetPeakRss();
    const TimedSteps dn = timeSteps(dense.get(), sceneStages(denseScene), dt, t, frame, o.warmupSteps, o.steps,
                                    "dense " + label + " " + dims, o.quiet);
    const double denseRss = peakRssMb();
    dense.reset();

    const double cells = double(g.cellCount());
    const double activeCells = median(sp.activeCells), sparseMs = median(sp.stepMs), denseMs = median(dn.stepMs);
    const double sparseBytes = (sparseRss - baselineRss) * 1048576.0, denseBytes = (denseRss - baselineRss) * 1048576.0;
    const double sparsePerM = sparseMs / (activeCells / 1e6), densePerM = denseMs / (cells / 1e6);
    const double sparseBytesPerActive = sparseBytes / activeCells, denseBytesPerCell = denseBytes / cells;
    Json growth = {{"frames", frames},
                   {"substeps", substeps},
                   {"seconds", growthSeconds},
                   {"target_active_fraction", o.sparseFraction},
                   {"max_frames", o.sparseMaxFrames},
                   {"active_fraction", fraction},
                   {"reached", fraction >= o.sparseFraction}};
    Json sparseJson = {{"active_fraction", median(sp.activeTiles) / double(tiles)},
                       {"active_tiles", median(sp.activeTiles)},
                       {"active_cells", activeCells},
                       {"projection_box", box},
                       {"step_ms_median", sparseMs},
                       {"ms_per_million_active_cells", sparsePerM},
                       {"pressure_iterations", int(median(sp.iterations) + 0.5)},
                       {"peak_rss_mb", sparseRss},
                       {"bytes_above_baseline", sparseBytes},
                       {"bytes_per_active_cell_at_peak", sparseBytesPerActive},
                       {"estimate_bytes", estimateSparseSolverBytes(scene, activeCellsNow, boxCells)},
                       {"stages", stageMedians(sp, stages)}};
    Json denseJson = {{"active_fraction", 1.0},
                      {"cells", g.cellCount()},
                      {"step_ms_median", denseMs},
                      {"ms_per_million_cells", densePerM},
                      {"pressure_iterations", int(median(dn.iterations) + 0.5)},
                      {"peak_rss_mb", denseRss},
                      {"bytes_above_baseline", denseBytes},
                      {"bytes_per_cell_at_peak", denseBytesPerCell},
                      {"estimate_bytes", estimateSmokeSolverBytes(denseScene)},
                      {"stages", stageMedians(dn, sceneStages(denseScene))}};
    Json ratios = {{"sparse_over_dense_step", sparseMs / denseMs},
                   {"sparse_over_dense_ms_per_million_cells", sparsePerM / densePerM},
                   {"sparse_peak_bytes_per_active_cell", sparseBytesPerActive},
                   {"sparse_peak_over_active_cells_at_dense_bytes", sparseBytes / (activeCells * denseBytesPerCell)}};
    return {{"backend", "cpu"},
            {"device", backendDeviceName("cpu", 0)},
            {"scene", label},
            {"resolution", {g.nx, g.ny, g.nz}},
            {"tile", scene.sparse.tile},
            {"padding", scene.sparse.padding},
            {"tiles", tiles},
            {"steps", o.steps},
            {"warmup_steps", o.warmupSteps},
            {"dt_s", dt},
            {"baseline_rss_mb", baselineRss},
            {"growth", growth},
            {"sparse", sparseJson},
            {"dense", denseJson},
            {"ratios", ratios}};
}

void printSparseRun(const Json& r)
{
    const Json& gr = r["growth"];
    const Json &sp = r["sparse"], &dn = r["dense"];
    const int frames = gr["frames"].get<int>();
    std::printf(
        "sparse case: %s %dx%dx%d (tiles of %d cells, padding %d), grown %d frame%s (%d substeps, %.1f s) to "
        "%.1f%% of the box's %zu tiles%s; %d steps of %.3g ms timed on each solver from there\n",
        r["scene"].get<std::string>().c_str(), r["resolution"][0].get<int>(), r["resolution"][1].get<int>(),
        r["resolution"][2].get<int>(), r["tile"].get<int>(), r["padding"].get<int>(), frames, frames == 1 ? "" : "s",
        gr["substeps"].get<int>(), gr["seconds"].get<double>(), 100.0 * gr["active_fraction"].get<double>(),
        r["tiles"].get<size_t>(), gr["reached"].get<bool>() ? "" : " (the frame cap came first)", r["steps"].get<int>(),
        1000.0 * r["dt_s"].get<double>());
    std::printf("  %-8s %8s %10s %12s %6s %9s %9s\n", "solver", "active", "step ms", "ms/M cells", "CG it", "peak MB",
                "B/cell");
    auto row = [](const char* name, const Json& j, double perM, double perCell) {
        std::printf("  %-8s %7.1f%% %10.1f %12.2f %6d %9.0f %9.0f\n", name, 100.0 * j["active_fraction"].get<double>(),
                    j["step_ms_median"].get<double>(), perM, j["pressure_iterations"].get<int>(),
                    j["bytes_above_baseline"].get<double>() / 1048576.0, perCell);
    };
    row("sparse", sp, sp["ms_per_million_active_cells"].get<double>(),
        sp["bytes_per_active_cell_at_peak"].get<double>());
    row("dense", dn, dn["ms_per_million_cells"].get<double>(), dn["bytes_per_cell_at_peak"].get<double>());
    std::printf(
        "  (ms/M cells and B/cell: per million active cells and per active cell for sparse; peak MB above the "
        "%.0f MB baseline; projection box %dx%dx%d cells)\n",
        r["baseline_rss_mb"].get<double>(), sp["projection_box"][0].get<int>(), sp["projection_box"][1].get<int>(),
        sp["projection_box"][2].get<int>());
    std::printf("  %-16s %10s %10s\n", "stage", "sparse ms", "dense ms");
    for (const auto& [name, ms] : sp["stages"].items())
        std::printf("  %-16s %10.2f %10.2f\n", name.c_str(), ms.get<double>(),
                    dn["stages"].contains(name) ? dn["stages"][name].get<double>() : 0.0);
    const Json& q = r["ratios"];
    std::printf(
        "  sparse / dense step %.3f; sparse ms per M active cells / dense ms per M cells %.2f; sparse peak %.0f "
        "B per active cell (%.2fx the dense bytes per cell; estimate %.0f MB)\n",
        q["sparse_over_dense_step"].get<double>(), q["sparse_over_dense_ms_per_million_cells"].get<double>(),
        q["sparse_peak_bytes_per_active_cell"].get<double>(),
        q["sparse_peak_over_active_cells_at_dense_bytes"].get<double>(),
        sp["estimate_bytes"].get<double>() / 1048576.0);
}

}  // namespace

int runSparseBench(const BenchOptions& o)
{
    // What the process holds before any solver exists, as in the dense bench (bench.cpp).
    const double baselineRss = peakRssMb();
    Json runs = Json::array(), skipped = Json::array(), triads = Json::object();
    const std::string label = o.scenePath.empty() ? "tall plume" : o.scenePath;
    for (const std::string& backend : o.backends) {
        for (int res : o.resolutions) {
            const Scene scene = sparseCaseScene(o, res);
            const GridSpec& g = scene.grid;
            auto skip = [&](const std::string& reason) {
                std::printf("%s %dx%dx%d (%s, sparse): skipped: %s\n", backend.c_str(), g.nx, g.ny, g.nz, label.c_str(),
                            reason.c_str());
                skipped.push_back({{"backend", backend},
                                   {"resolution", {g.nx, g.ny, g.nz}},
                                   {"scene", label + " (sparse)"},
                                   {"reason", reason}});
            };
            if (backend != "cpu") {
                // Whatever the backend says of a sparse scene (OpenCL: cpu only so far).
                std::string reason = "the sparse bench times the cpu backend's sparse solver only";
                try {
                    gasSolverFactory(backend, o.device)(scene);
                } catch (const std::exception& e) {
                    reason = e.what();
                }
                skip(reason);
                continue;
            }
            try {
                runs.push_back(sparseRun(scene, label, o, baselineRss));
            } catch (const std::invalid_argument& e) {  // what the sparse domain does not take yet
                skip(e.what());
            }
        }
    }
    // The triad after the runs, so that its 384 MB do not count in their peaks.
    if (!runs.empty()) triads["cpu"] = backendTriadGBs("cpu", 0);
    for (const auto& [backend, gbs] : triads.items())
        std::printf("STREAM triad (%s): %.1f GB/s\n", backend.c_str(), gbs.get<double>());
    for (const Json& r : runs) printSparseRun(r);
    if (!o.jsonPath.empty()) {
        const Json doc = {{"stoke_version", STOKE_VERSION},
                          {"triad_gb_s", triads.contains("cpu") ? triads["cpu"] : Json(nullptr)},
                          {"triads_gb_s", triads},
                          {"sparse", runs},
                          {"skipped", skipped}};
        writeTextFileAtomically(o.jsonPath, doc.dump(2) + "\n");
    }
    return 0;
}

}  // namespace stoke
