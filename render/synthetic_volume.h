// Synthetic cache frames for the render benchmark and the renderer's regression tests: analytic
// fields written through stoke's own cache writer (solver/io/vdb_cache.h), so that the images they
// give depend on the renderer alone, not on the solver (which changes as it is tuned). Both are
// deterministic functions of (n, frame) and cover a 1 m cube with y up, origin at (0, 0, 0).
#pragma once

#include <string>

namespace stoke {

// An n^3 fire-like frame: a flickering flame cone (`flame`, 0..1), `temperature` in kelvin
// (ambient 293.15 K, about 1850 K in the core) and soot `density` rising above it.
// zUp: written Z-up (output.up_axis "z"). motion: also the rising `vel` (m/s) and 400 `embers`
// (points with `v` and `temperature`), for the renderer's motion blur and points.
void writeSyntheticFireFrame(const std::string& path, int n, int frame = 1, bool zUp = false, bool motion = false);

// An n^3 smoke frame: a puff that rises and spreads with the frame number, its surface broken by
// travelling waves (`density`, 0..1), and `temperature` 293.15 K plus up to 150 K inside it.
// zUp: written Z-up (output.up_axis "z"), the same puff in Blender's axes.
void writeSyntheticSmokeFrame(const std::string& path, int n, int frame = 1, bool zUp = false);

}  // namespace stoke
