// `stoke bench --sparse` (issue 15): the sparse domain against the dense grid on one state. A
// sparse scene (the standard tall plume, or --scene's file) is advanced on the sparse solver frame
// by frame, with the CFL planner's substeps, until a given fraction of the box's tiles is active;
// from that state both solvers are timed in the same run, the sparse one first, so that each
// peak memory is its own.
#pragma once

#include "app/bench.h"

namespace stoke {

// Runs the sparse case at each resolution on each backend (the sparse domain is CPU-only so far:
// another backend is reported as skipped with its reason), prints the tables and writes the JSON
// if asked. Returns 0.
int runSparseBench(const BenchOptions& options);

}  // namespace stoke
