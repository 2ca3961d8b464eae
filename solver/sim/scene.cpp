// The names of the grids a smoke, fire or liquid run caches.
#include "solver/sim/scene.h"

namespace stoke {

const std::vector<std::string>& smokeFieldNames()
{
    static const std::vector<std::string> names = {"density", "temperature", "vel"};
    return names;
}

const std::vector<std::string>& fireFieldNames()
{
    static const std::vector<std::string> names = {"fuel", "flame"};
    return names;
}

std::vector<std::string> sceneFieldNames(const Scene& scene)
{
    if (scene.liquid.enabled && scene.liquid.whitewater.enabled) return {"surface", "vel", "liquid", "whitewater"};
    if (scene.liquid.enabled) return {"surface", "vel", "liquid"};
    std::vector<std::string> names = smokeFieldNames();
    if (scene.fire.enabled) names.insert(names.end(), fireFieldNames().begin(), fireFieldNames().end());
    if (scene.fire.enabled && scene.fire.embers.enabled) names.push_back("embers");  // a points grid
    return names;
}

std::vector<std::string> sceneOptionalFieldNames(const Scene& scene)
{
    if (scene.colliders.empty()) return {};
    return {"collider"};
}

}  // namespace stoke
