// The bench cases' shared growth and timing (bench_timing.h).
#include "app/bench_timing.h"

#include <cstdio>

#include "app/bench.h"
#include "solver/sim/simulation.h"
#include "solver/step/sparse_grid.h"

namespace stoke {

using Clock = std::chrono::steady_clock;

Growth growState(GasSolver* solver, const Scene& scene, int maxFrames, const std::function<bool()>& done,
                 const std::function<void(const Growth&)>& progress)
{
    const double fps = scene.time.fps;
    Growth g;
    g.frame = scene.time.startFrame;
    g.t = double(g.frame - 1) / fps;
    const auto t0 = Clock::now();
    while (g.frames < maxFrames) {
        const double tEnd = double(g.frame) / fps;
        for (int n = 0; g.t < tEnd; ++n, ++g.substeps) {
            const double tNext =
                nextSubstepEnd(scene, g.t, tEnd, solver->speedBound(g.frame), scene.time.maxSubsteps - n);
            solver->step(float(tNext - g.t), tNext, g.frame);
            g.t = tNext;
        }
        ++g.frames;
        ++g.frame;
        g.seconds = msSince(t0) / 1000.0;
        if (progress) progress(g);
        if (done && done()) break;
    }
    return g;
}

float plannedDt(const GasSolver& solver, const Scene& scene, const Growth& g)
{
    const double fps = scene.time.fps;
    return float(nextSubstepEnd(scene, g.t, g.t + 1.0 / fps, solver.speedBound(g.frame), scene.time.maxSubsteps) -
                 g.t);
}

TimedSteps timeSteps(GasSolver* solver, const std::vector<StageId>& stages, float dt, double t, int frame, int warmup,
                     int steps, const std::string& what, bool quiet)
{
    for (int s = 0; s < warmup; ++s) solver->step(dt, t += dt, frame);
    TimedSteps r;
    for (int s = 0; s < steps; ++s) {
        const auto t0 = Clock::now();
        const SubstepReport rep = solver->step(dt, t += dt, frame);
        r.stepMs.push_back(msSince(t0));
        for (StageId id : stages) r.stageMs[size_t(id)].push_back(rep.ms[id]);
        r.iterations.push_back(rep.pressure.iterations);
        if (const SparseFields* sp = solver->sparse()) {
            r.activeCells.push_back(double(sp->grid->activeCells()));
            r.activeTiles.push_back(double(sp->grid->cells().slotCount()));
        }
        if (!quiet) std::fprintf(stderr, "\rbench %s: step %d/%d", what.c_str(), s + 1, steps);
    }
    if (!quiet) std::fprintf(stderr, "\n");
    return r;
}

nlohmann::ordered_json stageMedians(const TimedSteps& r, const std::vector<StageId>& stages)
{
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (StageId id : stages) out[stageName(id)] = median(r.stageMs[size_t(id)]);
    return out;
}

}  // namespace stoke
