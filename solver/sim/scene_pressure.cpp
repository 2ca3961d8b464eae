// The scene's "pressure" block (docs/scenes.md, "Pressure"): the projection's solver and its
// stopping rule, for gas and liquid scenes alike.
#include "solver/sim/scene_blocks.h"

#include <limits>

namespace stoke {
namespace scene_blocks {

void readPressure(const JsonReader& r, const JsonObject& root, PressureSettings* ps)
{
    const json* pv = root.find("pressure");
    if (!pv) {
        return;
    }
    const JsonObject o(r, *pv, root.child("pressure"), {"solver", "tolerance", "max_iterations"});
    readOptional(o, "solver", &ps->solver, [&](const json& v, const std::string& p) {
        return r.choice(v, p, {"mgpcg", "pcg"}) == 0 ? PressureSolverType::Mgpcg
                                                     : PressureSolverType::Pcg;
    });
    readOptional(o, "tolerance", &ps->tolerance, [&](const json& v, const std::string& p) {
        return r.number(v, p, "a relative residual tolerance in (0, 1)",
                        [](double x) { return x > 0 && x < 1; });
    });
    readOptional(o, "max_iterations", &ps->maxIterations, [&](const json& v, const std::string& p) {
        return r.integer(v, p, "an integer >= 1 (iterations)", 1,
                         std::numeric_limits<int>::max());
    });
}

}  // namespace scene_blocks
}  // namespace stoke
