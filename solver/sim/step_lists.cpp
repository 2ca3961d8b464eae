#include "solver/sim/step_lists.h"

#include "solver/liquid/liquid_stages.h"
#include "solver/sim/gas_stages.h"
#include "solver/sim/scene.h"

namespace stoke {

std::vector<StageId> sceneStages(const Scene& scene)
{
    return scene.liquid.enabled ? reportedStages(liquidStages()) : reportedStages(gasStages());
}

double sceneStageBytesPerCell(const Scene& scene, StageId id, int pressureIterations)
{
    return scene.liquid.enabled ? stageBytesPerCell(liquidStages(), id, scene, pressureIterations)
                                : stageBytesPerCell(gasStages(), id, scene, pressureIterations);
}

double sceneStageBytesPerParticle(const Scene& scene, StageId id)
{
    return scene.liquid.enabled ? stageBytesPerParticle(liquidStages(), id, scene)
                                : stageBytesPerParticle(gasStages(), id, scene);
}

}  // namespace stoke
