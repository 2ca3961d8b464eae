// stoke_cl_profile [RES] [STEPS] [smoke|fire|SCENE.json] [nocpu]: times the standard step
// (app/bench.cpp's scene), or the given scene's at its own resolution (RES is then ignored), on
// the CPU and the OpenCL backend, prints per-stage medians and, on the device, per-kernel totals
// from OpenCL profiling events, plus the device triad. A tuning tool, not part of the test suite.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "solver/cl/cl_bench.h"
#include "solver/cl/cl_backend.h"
#include "solver/cl/cl_liquid_solver.h"
#include "solver/cl/cl_smoke_solver.h"
#include "solver/sim/scene_loader.h"
#include "solver/sim/simulation.h"
#include "solver/sim/bench_scenes.h"
#include "solver/sim/smoke_solver.h"
#include "solver/sim/step_lists.h"

using namespace stoke;

namespace {

Scene standardScene(int res, bool fire) { return fire ? standardFireScene(res) : standardSmokeScene(res); }

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

void run(GasSolver& solver, const Scene& scene, int steps, ClRuntime* rt)
{
    const float dt = float(scene.frameSeconds() / 2.0);
    double t = 0.0;
    const int frame = scene.time.startFrame;  // as stoke bench: the sources are on
    for (int s = 0; s < 2; ++s) solver.step(dt, t += dt, frame);
    if (rt) rt->takeKernelTimes();
    const std::vector<StageId> ids = sceneStages(scene);
    std::vector<std::vector<double>> ms(kStageIdCount);
    std::vector<double> total;
    for (int s = 0; s < steps; ++s) {
        const SubstepReport r = solver.step(dt, t += dt, frame);
        const double sum = r.ms.total();
        for (StageId id : ids) ms[size_t(id)].push_back(r.ms[id]);
        total.push_back(sum);
        std::printf("  step %d: %.1f ms, %d pressure iterations\n", s, sum, r.pressure.iterations);
    }
    std::printf("%s: step median %.1f ms\n", solver.backend(), median(total));
    for (StageId id : ids) std::printf("  %-16s %8.1f ms\n", stageName(id), median(ms[size_t(id)]));
    if (!rt) return;
    auto times = rt->takeKernelTimes();
    std::vector<std::pair<std::string, ClRuntime::KernelTime>> sorted(times.begin(), times.end());
    std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.second.ms > b.second.ms; });
    std::printf("  kernels over %d steps (ms per step, launches per step):\n", steps);
    for (auto& [name, t] : sorted)
        std::printf("    %-24s %8.2f ms  %6.1f\n", name.c_str(), t.ms / steps, double(t.launches) / steps);
}

}  // namespace

int main(int argc, char** argv)
{
    const int res = argc > 1 ? std::atoi(argv[1]) : 128;
    const int steps = argc > 2 ? std::atoi(argv[2]) : 5;
    const std::string kind = argc > 3 ? argv[3] : "smoke";
    const bool fromFile = kind.size() > 5 && kind.compare(kind.size() - 5, 5, ".json") == 0;
    const bool cpu = !(argc > 4 && std::strcmp(argv[4], "nocpu") == 0);
    const Scene scene = fromFile ? loadScene(kind) : standardScene(res, kind == "fire");
    if (cpu) run(*makeCpuSolver(scene), scene, steps, nullptr);
    // One runtime for the solver and the triad: a second one per device would profile nothing.
    std::unique_ptr<GasSolver> c = makeClGasSolver(scene, 0);
    ClRuntime* rt = nullptr;
    if (auto* gas = dynamic_cast<ClSmokeSolver*>(c.get())) rt = &gas->runtime();
    if (auto* liquid = dynamic_cast<ClLiquidSolver*>(c.get())) rt = &liquid->runtime();
    run(*c, scene, steps, rt);
    const ClTriadResult tr = measureOpenClTriad(*rt, size_t(1) << 25, 5);
    std::printf("device triad: %.1f GB/s (%.2f ms for %zu floats)\n", tr.gbPerSecond, tr.msMedian, tr.elements);
    return 0;
}
