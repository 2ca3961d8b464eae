// `stoke bench --upres` (issue 18): the up-res stage on the standard smoke step. The step with
// gas.upres at --upres-factor is grown for --upres-frames frames (the stage's cost follows the
// fine cells the smoke can reach, so a state from the first steps would flatter it), then timed
// stage by stage; in the same run the dense smoke step at the fine resolution is timed from its
// own start, so the stage compares with the coarse step it rides on and with simulating the fine
// grid outright.
#pragma once

#include "app/bench.h"

namespace stoke {

// Runs the up-res case at each resolution on each backend, prints it and writes the JSON if
// asked. Returns 0.
int runUpresBench(const BenchOptions& options);

}  // namespace stoke
