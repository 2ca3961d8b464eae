// Which stage list a scene's solver runs (the gas's, gas_stages.h, or the liquid's,
// solver/liquid/liquid_stages.h), for what reports stages by name: stats.jsonl and stoke bench.
#pragma once

#include <vector>

#include "solver/sim/stage.h"

namespace stoke {

// The stages the scene's solver reports, in step order, each once.
std::vector<StageId> sceneStages(const Scene& scene);
// The bytes per cell stage `id` must move in this scene (stage.h), 0 where it has no model.
double sceneStageBytesPerCell(const Scene& scene, StageId id, int pressureIterations);
// The per-particle part of its model (the liquid's particles; 0 for the gas stages).
double sceneStageBytesPerParticle(const Scene& scene, StageId id);

}  // namespace stoke
