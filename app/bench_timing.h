// What the bench cases that time one state share (bench_sparse.cpp, bench_upres.cpp): growing a
// state with the frame loop's substeps, then timing steps of one dt stage by stage.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/sim/gas_solver.h"
#include "solver/sim/stage.h"

namespace stoke {

struct Scene;

// Where a growth ended: the next frame to step, the time reached (s), frames and substeps taken.
struct Growth {
    int frame = 0;
    double t = 0.0;
    int frames = 0, substeps = 0;
    double seconds = 0.0;  // wall time
};

// Steps `solver` frame by frame from the scene's start with the frame loop's substep planner
// (simulation.h) until `done()` holds after a frame or `maxFrames` frames have run; `progress`
// (may be empty) is called after each frame.
Growth growState(GasSolver* solver, const Scene& scene, int maxFrames, const std::function<bool()>& done,
                 const std::function<void(const Growth&)>& progress);

// The planner's first substep of the frame after a growth: the dt every timed step takes.
float plannedDt(const GasSolver& solver, const Scene& scene, const Growth& g);

// `steps` steps of dt (s) after `warmup` untimed ones, from time t during `frame`: the step's
// wall time, each stage's, the CG iterations and, for a sparse solver, its active cells and tiles
// after each step (the tiles a step ran over are those its sources stage switched on).
struct TimedSteps {
    std::vector<double> stepMs, iterations, activeCells, activeTiles;
    std::vector<std::vector<double>> stageMs = std::vector<std::vector<double>>(kStageIdCount);
};
TimedSteps timeSteps(GasSolver* solver, const std::vector<StageId>& stages, float dt, double t, int frame, int warmup,
                     int steps, const std::string& what, bool quiet);

// Each stage's median milliseconds, by stage name.
nlohmann::ordered_json stageMedians(const TimedSteps& r, const std::vector<StageId>& stages);

}  // namespace stoke
