// What the pressure solve (pressure.h) is told by the scene's pressure block: the solver, its
// tolerance and its iteration limit.
#pragma once

namespace stoke {

enum class PressureSolverType { Mgpcg, Pcg };

struct PressureSettings {
    PressureSolverType solver = PressureSolverType::Mgpcg;
    double tolerance = 1e-5;              // relative residual |r| / |b|
    int maxIterations = 200;
};

}  // namespace stoke
