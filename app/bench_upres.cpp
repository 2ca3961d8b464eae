// `stoke bench --upres` (bench_upres.h).
#include "app/bench_upres.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/backend.h"
#include "app/bench_timing.h"
#include "solver/io/atomic_file.h"
#include "solver/core/process_memory.h"
#include "solver/sim/bench_scenes.h"
#include "solver/sim/gas_upres.h"
#include "solver/sim/smoke_solver.h"
#include "solver/sim/step_lists.h"

namespace stoke {
namespace {

using Json = nlohmann::ordered_json;

Json upresRun(const std::string& backend, int res, const BenchOptions& o, double baselineRss)
{
    const auto make = gasSolverFactory(backend, o.device);
    Scene scene = standardSmokeScene(res);
    scene.gas.upres.enabled = true;
    scene.gas.upres.factor = o.upresFactor;
    const GridSpec fine = upresGrid(scene.grid, o.upresFactor);
    char label[96];
    std::snprintf(label, sizeof label, "%s %d^3 up-res x%d", backend.c_str(), res, o.upresFactor);

    resetPeakRss();
    std::unique_ptr<GasSolver> solver = make(scene);
    const Growth grown = growState(solver.get(), scene, o.upresFrames, nullptr, [&](const Growth& g) {
        if (!o.quiet) std::fprintf(stderr, "\rbench %s: growing, frame %d/%d", label, g.frames, o.upresFrames);
    });
    if (!o.quiet) std::fprintf(stderr, "\n");
    const float dt = plannedDt(*solver, scene, grown);
    const std::vector<StageId> stages = sceneStages(scene);
    const TimedSteps ts = timeSteps(solver.get(), stages, dt, grown.t, grown.frame, o.warmupSteps, o.steps, label,
                                    o.quiet);
    // The ratio step by step (the stage and its coarse step share the machine's state), then the
    // median: steadier on a shared machine than a ratio of medians.
    std::vector<double> coarseMs, ratio;
    for (size_t s = 0; s < ts.stepMs.size(); ++s) {
        const double up = ts.stageMs[size_t(StageId::Upres)][s];
        coarseMs.push_back(ts.stepMs[s] - up);
        ratio.push_back(up / coarseMs.back());
    }
    const double upresMs = median(ts.stageMs[size_t(StageId::Upres)]), coarse = median(coarseMs);
    const double swept = solver->upres()->fields().sweptFraction();
    const size_t held = solver->upres()->heldBytes();
    const double rss = peakRssMb();
    const double bytes = sceneStageBytesPerCell(scene, StageId::Upres, 0) * double(scene.grid.cellCount());
    solver.reset();

    // Simulating the fine grid outright: the standard smoke step at the fine resolution, from its
    // start as `stoke bench` times it.
    const Scene denseScene = standardSmokeScene(fine.nx);
    char denseLabel[96];
    std::snprintf(denseLabel, sizeof denseLabel, "%s %d^3 dense", backend.c_str(), fine.nx);
    resetPeakRss();
    double denseMs = 0.0, denseRss = 0.0;
    {
        std::unique_ptr<GasSolver> dense = make(denseScene);
        const TimedSteps dn =
            timeSteps(dense.get(), sceneStages(denseScene), float(denseScene.frameSeconds() / 2.0), 0.0,
                      denseScene.time.startFrame, o.warmupSteps, o.steps, denseLabel, o.quiet);
        denseMs = median(dn.stepMs);
        denseRss = peakRssMb();
    }
    const size_t upresBytes = estimateUpresBytes(scene);
    return {{"backend", backend},
            {"device", backendDeviceName(backend, o.device)},
            {"resolution", {scene.grid.nx, scene.grid.ny, scene.grid.nz}},
            {"factor", o.upresFactor},
            {"fine_resolution", {fine.nx, fine.ny, fine.nz}},
            {"growth", {{"frames", grown.frames}, {"substeps", grown.substeps}, {"seconds", grown.seconds}}},
            {"steps", o.steps},
            {"dt_s", dt},
            {"step_ms_median", median(ts.stepMs)},
            {"coarse_step_ms_median", coarse},
            {"upres_ms_median", upresMs},
            {"upres_gb_s", upresMs > 0.0 ? Json(bytes / (upresMs * 1e-3) / 1e9) : Json(nullptr)},
            {"swept_fraction", swept},
            {"stages", stageMedians(ts, stages)},
            {"dense_fine_step_ms_median", denseMs},
            {"upres_over_coarse_step", median(ratio)},
            {"upres_over_dense_fine_step", upresMs / denseMs},
            {"upres_bytes_estimate", upresBytes},
            {"upres_fine_fields", double(upresBytes) / (4.0 * double(fine.cellCount()))},
            {"upres_bytes_held", held},
            {"upres_fine_fields_held", double(held) / (4.0 * double(fine.cellCount()))},
            {"peak_rss_mb", rss},
            {"dense_fine_peak_rss_mb", denseRss},
            {"baseline_rss_mb", baselineRss}};
}

void printUpresRun(const Json& r, double triad)
{
    std::printf("up-res case: standard smoke step %d^3 at factor %d (fine %d^3), %s, grown %d frames (%d substeps, "
                "%.1f s); %d steps of %.3g ms timed\n",
                r["resolution"][0].get<int>(), r["factor"].get<int>(), r["fine_resolution"][0].get<int>(),
                r["backend"].get<std::string>().c_str(), r["growth"]["frames"].get<int>(),
                r["growth"]["substeps"].get<int>(), r["growth"]["seconds"].get<double>(), r["steps"].get<int>(),
                1000.0 * r["dt_s"].get<double>());
    std::printf("  step %.1f ms = coarse %.1f ms + up-res %.1f ms; up-res / coarse step %.2f (median of the steps' "
                "ratios), up-res / dense %d^3 step (%.1f ms) %.3f\n",
                r["step_ms_median"].get<double>(), r["coarse_step_ms_median"].get<double>(),
                r["upres_ms_median"].get<double>(), r["upres_over_coarse_step"].get<double>(),
                r["fine_resolution"][0].get<int>(), r["dense_fine_step_ms_median"].get<double>(),
                r["upres_over_dense_fine_step"].get<double>());
    if (!r["upres_gb_s"].is_null())
        std::printf("  up-res %.1f GB/s (%.0f%% of triad), %.0f%% of the fine cells swept\n",
                    r["upres_gb_s"].get<double>(), 100.0 * r["upres_gb_s"].get<double>() / triad,
                    100.0 * r["swept_fraction"].get<double>());
    std::printf("  up-res memory %.0f MB held at the end (%.2f fine fields of 4 bytes, noise tile included; estimate "
                "%.2f); peak RSS %.0f MB (dense %d^3: %.0f MB), above a %.0f MB baseline\n",
                r["upres_bytes_held"].get<double>() / 1048576.0, r["upres_fine_fields_held"].get<double>(),
                r["upres_fine_fields"].get<double>(),
                r["peak_rss_mb"].get<double>(), r["fine_resolution"][0].get<int>(),
                r["dense_fine_peak_rss_mb"].get<double>(), r["baseline_rss_mb"].get<double>());
    for (const auto& [name, ms] : r["stages"].items())
        if (ms.get<double>() > 0.0) std::printf("  %-16s %8.2f ms\n", name.c_str(), ms.get<double>());
}

}  // namespace

int runUpresBench(const BenchOptions& o)
{
    const double baselineRss = peakRssMb();
    Json runs = Json::array(), triads = Json::object();
    for (const std::string& backend : o.backends) {
        for (int res : o.resolutions) runs.push_back(upresRun(backend, res, o, baselineRss));
        triads[backend] = backendTriadGBs(backend, o.device);  // after the runs: not in their peaks
    }
    for (const auto& [backend, gbs] : triads.items())
        std::printf("STREAM triad (%s): %.1f GB/s\n", backend.c_str(), gbs.get<double>());
    for (const Json& r : runs) printUpresRun(r, triads[r["backend"].get<std::string>()].get<double>());
    if (!o.jsonPath.empty()) {
        const Json doc = {{"stoke_version", STOKE_VERSION}, {"triads_gb_s", triads}, {"upres", runs}};
        writeTextFileAtomically(o.jsonPath, doc.dump(2) + "\n");
    }
    return 0;
}

}  // namespace stoke
