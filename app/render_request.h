// From a scene to what the renderer needs of it (render/render_job.h's RenderRequest): the render
// block with the defaults the scene's content calls for, its name, frames, frame rate, output folder
// and domain. Here, on the app's side, so that render/ never reads a Scene.
#pragma once

#include "render/render_job.h"
#include "render/render_settings.h"
#include "solver/sim/scene.h"

namespace stoke {

// The scene's render settings: its render block over the defaults, and for a scene with a fire
// block whose render block has no volume.emission, blackbody emission from the temperature grid
// (kFireEmissionIntensity), so that `stoke render` of a fire scene shows its flames; for a liquid
// scene whose render block gives no lights, the liquid sky (liquidSceneEnvironment) in place of the
// default one, so that the water has something to reflect and refract. Throws SceneError for a bad
// render block.
RenderSettings sceneRenderSettings(const Scene& scene);
constexpr float kFireEmissionIntensity = 4.f;  // 1/m

// The request `stoke render` makes of the scene: sceneRenderSettings, the domain box, and the
// output folder (out/<name> when the scene names none). Throws SceneError for a bad render block.
RenderRequest sceneRenderRequest(const Scene& scene);

}  // namespace stoke
