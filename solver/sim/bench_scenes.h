// The benchmark's standard steps, built in code so that `stoke bench` and the OpenCL profiler
// (solver/cl/cl_profile_main.cpp) time the same scenes on any machine.
#pragma once

#include "solver/sim/scene.h"

namespace stoke {

// A unit cube of res^3 cells, open top, free-slip walls elsewhere, a hot buoyant sphere source
// near the floor, MacCormack advection, vorticity confinement, MGPCG to 1e-5.
Scene standardSmokeScene(int res);

// The smoke step's sphere burning fuel instead (ignites at 550 K, expands), with flame
// confinement and embers, so that every fire stage is in the timing.
Scene standardFireScene(int res);

// The liquid's standard step: a dam break, a column of water 0.5 m x 0.6 m x 1 m against the
// x- wall of a 2 m x 1 m x 1 m tank of res x res/2 x res/2 cells, free-slip walls, FLIP at 8
// particles a cell (about 15% of the cells hold water), MGPCG to 1e-5.
Scene standardLiquidScene(int res);

// The sparse domain's standard case (`stoke bench --sparse`): a tall plume, width x 4 width x
// width cells over a 1 m x 4 m x 1 m box (dx = 1 / width m), open top, free-slip walls elsewhere,
// a small hot sphere source with noise near the floor's centre, MacCormack advection, vorticity
// confinement, MGPCG to 1e-5, on tiles of 8 cells with one tile of padding. Tall, so that the
// column fills a small part of the box's tiles for many frames, the case a sparse domain is for.
Scene tallPlumeScene(int width);

}  // namespace stoke
