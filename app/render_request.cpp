// Scene to RenderRequest (see render_request.h).
#include "app/render_request.h"

#include <algorithm>

namespace stoke {

RenderSettings sceneRenderSettings(const Scene& scene)
{
    RenderSettings settings = parseRenderSettings(scene.renderJson, scene.path);
    EmissionSettings& em = settings.volume.emission;
    if (scene.fire.enabled && !em.enabled) {
        em.enabled = true;
        em.field = EmissionField::Temperature;
        em.blackbody = true;
        em.intensity = kFireEmissionIntensity;
    }
    if (scene.liquid.enabled && !settings.lightsGiven) settings.lights.environment = liquidSceneEnvironment();
    // Whitewater is drawn as small white scattering points unless the render block says otherwise.
    const bool listed = std::any_of(settings.points.begin(), settings.points.end(),
                                    [](const PointsSettings& p) { return p.grid == "whitewater"; });
    if (scene.liquid.whitewater.enabled && !listed) settings.points.push_back(whitewaterPointsSettings());
    settings.motionBlur.frameSeconds = 1.0 / double(scene.time.fps);
    return settings;
}

RenderRequest sceneRenderRequest(const Scene& scene)
{
    RenderRequest r;
    r.name = scene.name;
    r.sceneFile = scene.path;
    r.outputDir = scene.output.dir.empty() ? "out/" + scene.name : scene.output.dir;
    r.startFrame = scene.time.startFrame;
    r.endFrame = scene.time.endFrame;
    r.fps = double(scene.time.fps);
    r.domainMin = scene.grid.origin;
    r.domainMax = scene.grid.maxCorner();
    r.settings = sceneRenderSettings(scene);
    return r;
}

}  // namespace stoke
