// `stoke bench`. Bandwidth is quoted against a STREAM triad (McCalpin) measured in the same process,
// so that figures from different machines compare as fractions of what the memory can do. Each
// stage's effective GB/s divides the bytes the stage must move at least (its inputs read once, its
// outputs written once, per pass: the model sits in each stage list, solver/sim/gas_stages.cpp) by its median time.
#include "app/bench.h"

#include "app/backend.h"
#include "app/bench_collider.h"
#include "app/bench_sparse.h"
#include "app/bench_upres.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/resource.h>

#include <nlohmann/json.hpp>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/core/parallel.h"
#include "solver/core/process_memory.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/bench_scenes.h"
#include "solver/sim/embers.h"
#include "solver/sim/smoke_solver.h"
#include "solver/sim/step_lists.h"
#include "solver/step/sparse_grid.h"

namespace stoke {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

// Ember advance: `count` particles spread over a 128^3 swirl, one RK3 substep each, median of 5
// (the particles stay alive: the figure is the integrator's cost, not the compaction of the dead).
Json particleRun(size_t count)
{
    const int n = 128;
    GridSpec g{n, n, n, 1.f / float(n), Vec3(0.f, 0.f, 0.f)};
    MacVelocity vel(g);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i <= n; ++i) vel.u(i, j, k) = -0.2f * (float(j) / n - 0.5f);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i < n; ++i) vel.v(i, j, k) = 0.2f * (float(i) / n - 0.5f);
    EmberSettings s;
    s.enabled = true;
    s.lifetime = 1e9f;
    s.deathTemperatureK = 1.f;
    s.maxParticles = count;
    EmberSystem embers(g, s);
    ParticleSoA& p = embers.particles();
    p.resize(count);
    const size_t cells = g.cellCount();
    for (size_t m = 0; m < count; ++m) {
        const size_t cell = m * (cells / count);
        const Vec3 x = g.cellCentreWorld(int(cell % n), int(cell / n % n), int(cell / (size_t(n) * n)));
        p.px[m] = x.x;
        p.py[m] = x.y;
        p.pz[m] = x.z;
        p.vx[m] = p.vy[m] = p.vz[m] = 0.f;
        p.temperatureK[m] = 1200.f;
        p.age[m] = 0.f;
        p.lifetime[m] = 1e9f;
        p.id[m] = uint32_t(m);
    }
    const float dt = 1e-3f;
    embers.advance(vel, 293.f, Vec3(0.f, 1.f, 0.f), dt);  // warm-up
    std::vector<double> ms;
    for (int r = 0; r < 5; ++r) {
        const auto t0 = Clock::now();
        embers.advance(vel, 293.f, Vec3(0.f, 1.f, 0.f), dt);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    const double med = median(ms);
    return {{"backend", "cpu"},         {"particles", embers.particles().size()}, {"grid", {n, n, n}},
            {"integrator", "rk3"},      {"advance_ms_median", med},
            {"particles_per_second", double(count) / (med * 1e-3)}};
}

// A timed step's dt: half a frame, or for a liquid the CFL limit of its state before the step (a
// liquid step past it moves particles further than the transfers assume), taken again each step.
float benchDt(const Scene& scene, const GasSolver& solver, int frame)
{
    const double half = scene.frameSeconds() / 2.0;
    if (!scene.liquid.enabled) return float(half);
    const double speed = std::max(double(solver.speedBound(frame)), 1e-3);
    return float(std::min(half, double(scene.time.cfl) * scene.grid.dx / speed));
}

// What case `what` of a run times at `res`: the --scene file resampled, or a standard step.
Scene benchScene(const BenchOptions& o, const std::string& what, int res)
{
    if (!o.scenePath.empty()) return resampledScene(what, res);
    if (what == "liquid") return standardLiquidScene(res);
    return what == "fire" ? standardFireScene(res) : standardSmokeScene(res);
}

// The median over `steps` pairs of (a step on `backend`) / (a step on the CPU), the two solvers
// stepping in turn through the same scene after their warm-up: both see the machine in the same
// state, where separate runs a minute apart on a shared VM drift by tens of percent. Null where the
// backend cannot run the scene.
Json pairedRatio(const std::string& backend, int device, const Scene& scene, const BenchOptions& o)
{
    std::unique_ptr<GasSolver> cpu, other;
    try {
        cpu = gasSolverFactory("cpu", device)(scene);
        other = gasSolverFactory(backend, device)(scene);
    } catch (const SimulationError&) {
        return nullptr;
    }
    const int frame = scene.time.startFrame;
    double tc = 0.0, to = 0.0;
    for (int s = 0; s < o.warmupSteps; ++s) {
        const float dt = benchDt(scene, *cpu, frame);
        cpu->step(dt, tc += dt, frame);
        other->step(dt, to += dt, frame);
    }
    std::vector<double> q;
    for (int s = 0; s < o.steps; ++s) {
        const float dt = benchDt(scene, *cpu, frame);
        auto t0 = Clock::now();
        cpu->step(dt, tc += dt, frame);
        const double c = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        t0 = Clock::now();
        other->step(dt, to += dt, frame);
        q.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / c);
        if (!o.quiet)
            std::fprintf(stderr, "\rbench %s against cpu, %d^3 paired: step %d/%d", backend.c_str(), scene.grid.nx,
                         s + 1, o.steps);
    }
    if (!o.quiet) std::fprintf(stderr, "\n");
    return median(q);
}

}  // namespace

Scene resampledScene(const std::string& path, int res)
{
    Scene s = loadScene(path);
    const Vec3 size = s.grid.maxCorner() - s.grid.origin;
    const float longest = std::max(size.x, std::max(size.y, size.z));
    const float dx = longest / float(res);
    s.grid.dx = dx;
    s.grid.nx = std::max(4, int(size.x / dx + 0.5f));
    s.grid.ny = std::max(4, int(size.y / dx + 0.5f));
    s.grid.nz = std::max(4, int(size.z / dx + 0.5f));
    return s;
}

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int runBench(const BenchOptions& o)
{
    if (o.sparse) return runSparseBench(o);
    if (o.upres) return runUpresBench(o);
    Json runs = Json::array();
    Json triads = Json::object();
    Json skipped = Json::array();
    // What the process holds before any solver exists (the shared libraries: OpenVDB, OpenImageIO
    // and theirs, over 100 MB of mapped pages), so that bytes per cell count the solver alone.
    const double baselineRss = peakRssMb();
    std::vector<std::pair<std::string, std::string>> cases;  // kind (or scene path), label
    if (!o.scenePath.empty())
        cases.emplace_back(o.scenePath, o.scenePath);
    else
        for (const std::string& k : o.kinds) cases.emplace_back(k, "standard " + k + " step");
    for (const std::string& backend : o.backends) {
        const auto makeSolver = gasSolverFactory(backend, o.device);
        const std::string deviceName = backendDeviceName(backend, o.device);
        for (int res : o.resolutions) {
            for (const auto& [what, label] : cases) {
                const Scene scene = benchScene(o, what, res);
                resetPeakRss();
                std::unique_ptr<GasSolver> solver;
                std::string cannot;  // why a backend cannot run this scene yet
                try {
                    solver = makeSolver(scene);
                } catch (const SimulationError& e) {
                    cannot = e.what();
                } catch (const std::invalid_argument& e) {  // e.g. a sparse scene on opencl
                    cannot = e.what();
                }
                if (!cannot.empty()) {
                    std::printf("%s %d^3 (%s): skipped: %s\n", backend.c_str(), res, label.c_str(), cannot.c_str());
                    skipped.push_back(
                        {{"backend", backend}, {"resolution", res}, {"scene", label}, {"reason", cannot}});
                    continue;
                }
                const int frame = scene.time.startFrame;
                double t = 0.0;
                for (int s = 0; s < o.warmupSteps; ++s) {
                    const float dt = benchDt(scene, *solver, frame);
                    solver->step(dt, t += dt, frame);
                }
                std::vector<double> stepMs, iters, activeCells, activeTiles, particleCounts;
                const std::vector<StageId> stageIds = sceneStages(scene);
                std::vector<std::vector<double>> stageMs(kStageIdCount);
                for (int s = 0; s < o.steps; ++s) {
                    // The step's wall time: its stages and what runs between them (the NaN scans).
                    const float dt = benchDt(scene, *solver, frame);
                    const auto t0 = std::chrono::steady_clock::now();
                    const SubstepReport r = solver->step(dt, t += dt, frame);
                    stepMs.push_back(
                        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
                    for (StageId id : stageIds) stageMs[size_t(id)].push_back(r.ms[id]);
                    iters.push_back(r.pressure.iterations);
                    particleCounts.push_back(double(r.particles));
                    if (const SparseFields* sp = solver->sparse()) {  // a sparse scene: its active cells count
                        activeCells.push_back(double(sp->grid->activeCells()));
                        activeTiles.push_back(double(sp->grid->cells().slotCount()) /
                                              double(sp->grid->cells().latticeSize()));
                    }
                    if (!o.quiet)
                        std::fprintf(stderr, "\rbench %s %d^3 %s: step %d/%d", backend.c_str(), res, label.c_str(),
                                     s + 1, o.steps);
                }
                if (!o.quiet) std::fprintf(stderr, "\n");
                const double cells = activeCells.empty() ? double(scene.grid.cellCount()) : median(activeCells);
                const int medIters = int(median(iters) + 0.5);
                // The liquid's particles (the embers of a gas step are timed by particleRun instead).
                const double particleCount = scene.liquid.enabled ? median(particleCounts) : 0.0;
                Json stages = Json::object();
                for (StageId id : stageIds) {
                    const double ms = median(stageMs[size_t(id)]);
                    // The stage list's bytes model (solver/sim/gas_stages.cpp); none: no GB/s.
                    const double bytes = sceneStageBytesPerCell(scene, id, medIters) * cells +
                                         sceneStageBytesPerParticle(scene, id) * particleCount;
                    Json entry = {{"ms_median", ms}};
                    entry["gb_s"] = bytes > 0.0 && ms > 0.0 ? Json(bytes / (ms * 1e-3) / 1e9) : Json(nullptr);
                    stages[stageName(id)] = entry;
                }
                const double stepMedian = median(stepMs);
                const double rss = peakRssMb();
                runs.push_back({{"backend", backend},
                                {"device", deviceName},
                                {"resolution", {scene.grid.nx, scene.grid.ny, scene.grid.nz}},
                                {"scene", label},
                                {"steps", o.steps},
                                {"step_ms_median", stepMedian},
                                {"cells_per_second", cells / (stepMedian * 1e-3)},
                                {"pressure_iterations", medIters},
                                {"peak_rss_mb", rss},
                                {"baseline_rss_mb", baselineRss},
                                {"bytes_per_cell_at_peak", (rss - baselineRss) * 1048576.0 / cells},
                                {"stages", stages}});
                if (!activeTiles.empty()) runs.back()["active_fraction"] = median(activeTiles);
                if (const size_t device = solver->peakDeviceBytes()) {
                    runs.back()["device_buffers_mb"] = double(device) / 1048576.0;
                    runs.back()["device_bytes_per_cell"] = double(device) / cells;
                    if (const size_t capacity = solver->deviceParticleCapacity()) {
                        // The particles' arrays per particle of room, the rest per cell.
                        const double particleBytes = double(solver->deviceParticleBytes());
                        runs.back()["device_bytes_per_particle"] = particleBytes / double(capacity);
                        runs.back()["device_grid_bytes_per_cell"] = (double(device) - particleBytes) / cells;
                    }
                }
                if (scene.liquid.enabled) {
                    runs.back()["particles"] = particleCount;
                    runs.back()["particles_per_second"] = particleCount / (stepMedian * 1e-3);
                }
            }
        }
        // Each backend's triad runs after its solver runs, so that its 384 MB do not count in
        // their peak memory.
        triads[backend] = backendTriadGBs(backend, o.device);
    }
    Json particles = nullptr;
    if (o.particles > 0) particles = particleRun(o.particles);
    // The skinned character's per-substep cost at each resolution, against the CPU smoke step's.
    Json colliders = Json::array();
    if (!o.colliderMesh.empty()) {
        for (int res : o.resolutions) {
            // The default asset relative to the working folder, else to the source tree it came from.
            std::string mesh = o.colliderMesh;
            std::ifstream probe(mesh);
            if (!probe && mesh.front() != '/') mesh = std::string(STOKE_SOURCE_DIR) + "/" + mesh;
            try {
                colliders.push_back(colliderRun(mesh, o.colliderClip, res, o.steps));
            } catch (const SceneError& e) {
                std::printf("collider run skipped: %s\n", e.what());
                break;
            }
        }
    }
    const double triad = triads.contains("cpu") ? triads["cpu"].get<double>() : backendTriadGBs("cpu", 0);

    for (const auto& [backend, gbs] : triads.items())
        std::printf("STREAM triad (%s): %.1f GB/s\n", backend.c_str(), gbs.get<double>());
    for (Json& r : runs) {
        const double own = triads[r["backend"].get<std::string>()].get<double>();
        r["triad_gb_s"] = own;
        std::printf("%s %dx%dx%d (%s): step %.1f ms median, %.3g cells/s, %d CG iterations, peak RSS %.0f MB "
                    "(%.0f B/cell above the %.0f MB baseline)\n",
                    r["backend"].get<std::string>().c_str(), r["resolution"][0].get<int>(),
                    r["resolution"][1].get<int>(), r["resolution"][2].get<int>(), r["scene"].get<std::string>().c_str(),
                    r["step_ms_median"].get<double>(), r["cells_per_second"].get<double>(),
                    r["pressure_iterations"].get<int>(), r["peak_rss_mb"].get<double>(),
                    r["bytes_per_cell_at_peak"].get<double>(), r["baseline_rss_mb"].get<double>());
        if (r.contains("device_buffers_mb"))
            std::printf("  (device buffers at most %.0f MB at once, %.0f B/cell: what the device must hold)\n",
                        r["device_buffers_mb"].get<double>(), r["device_bytes_per_cell"].get<double>());
        if (r.contains("device_bytes_per_particle"))
            std::printf("  (of which the particles' arrays %.0f B per particle of room, the grid's %.0f B/cell)\n",
                        r["device_bytes_per_particle"].get<double>(), r["device_grid_bytes_per_cell"].get<double>());
        if (r.contains("particles"))
            std::printf("  (%.0f liquid particles, %.3g particles/s; GB/s count particles and cells)\n",
                        r["particles"].get<double>(), r["particles_per_second"].get<double>());
        if (r.contains("active_fraction"))
            std::printf("  (sparse domain: %.1f%% of the tiles active; cells/s, GB/s and B/cell count active cells)\n",
                        100.0 * r["active_fraction"].get<double>());
        for (const auto& [name, st] : r["stages"].items()) {
            if (st["gb_s"].is_null())
                std::printf("  %-16s %8.2f ms\n", name.c_str(), st["ms_median"].get<double>());
            else
                std::printf("  %-16s %8.2f ms  %6.1f GB/s  (%.0f%% of triad)\n", name.c_str(),
                            st["ms_median"].get<double>(), st["gb_s"].get<double>(),
                            100.0 * st["gb_s"].get<double>() / own);
        }
    }
    // Ratios measured in this run: fire against smoke on each backend, and each backend against cpu.
    Json ratios = Json::object();
    auto find = [&](const std::string& backend, int res, const std::string& scene) -> const Json* {
        for (const Json& r : runs)
            if (r["backend"] == backend && r["resolution"][0] == res && r["scene"] == scene) return &r;
        return nullptr;
    };
    for (const std::string& backend : o.backends)
        for (int res : o.resolutions) {
            const Json* smoke = find(backend, res, "standard smoke step");
            const Json* fire = find(backend, res, "standard fire step");
            if (smoke && fire) {
                const double q = (*fire)["step_ms_median"].get<double>() / (*smoke)["step_ms_median"].get<double>();
                ratios["fire_over_smoke_" + backend + "_" + std::to_string(res)] = q;
                std::printf("fire / smoke step, %s %d^3: %.2f\n", backend.c_str(), res, q);
            }
            if (backend == "cpu") continue;
            for (const auto& [what, label] : cases) {
                const Json* cpu = find("cpu", res, label);
                const Json* other = find(backend, res, label);
                if (!cpu || !other) continue;
                const double separate =
                    (*other)["step_ms_median"].get<double>() / (*cpu)["step_ms_median"].get<double>();
                const std::string key = backend + "_over_cpu_" + what + "_" + std::to_string(res);
                const Scene scene = benchScene(o, what, res);
                const Json paired = pairedRatio(backend, o.device, scene, o);
                ratios[key] = paired.is_null() ? Json(separate) : paired;
                ratios[key + "_separate_runs"] = separate;
                if (paired.is_null())
                    std::printf("%s / cpu step, %s %d^3: %.2f\n", backend.c_str(), label.c_str(), res, separate);
                else
                    std::printf("%s / cpu step, %s %d^3: %.2f (median of %d paired steps; %.2f from the runs above)\n",
                                backend.c_str(), label.c_str(), res, paired.get<double>(), o.steps, separate);
            }
        }
    for (Json& c : colliders) {
        const int res = c["resolution"][0].get<int>();
        const Json* smoke = find("cpu", res, "standard smoke step");
        std::printf(
            "collider: %s (%zu triangles) at %d^3: %.1f ms a substep (pose and distance field %.1f, voxelise %.1f)",
            c["mesh"].get<std::string>().c_str(), c["triangles"].get<size_t>(), res,
            c["substep_ms_median"].get<double>(), c["pose_and_sdf_ms_median"].get<double>(),
            c["voxelize_ms_median"].get<double>());
        if (smoke) {
            const double q = c["substep_ms_median"].get<double>() / (*smoke)["step_ms_median"].get<double>();
            c["fraction_of_smoke_step"] = q;
            std::printf(", %.0f%% of the cpu smoke step", 100.0 * q);
        }
        std::printf("\n");
    }
    if (!particles.is_null())
        std::printf("embers: %zu particles advanced (RK3, 128^3) in %.1f ms median, %.3g particles/s\n",
                    particles["particles"].get<size_t>(), particles["advance_ms_median"].get<double>(),
                    particles["particles_per_second"].get<double>());
    if (!o.jsonPath.empty()) {
        const Json doc = {{"stoke_version", STOKE_VERSION}, {"triad_gb_s", triad}, {"triads_gb_s", triads},
                          {"runs", runs},   {"skipped", skipped}, {"ratios", ratios},   {"particles", particles},
                          {"colliders", colliders}};
        writeTextFileAtomically(o.jsonPath, doc.dump(2) + "\n");
    }
    return 0;
}

}  // namespace stoke
