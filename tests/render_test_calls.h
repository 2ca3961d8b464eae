// Calls into the renderer that its tests share: the message parseRenderSettings gives for a render
// block, and the one pixel a camera with a field of view of 0.001 degrees sees (a single ray
// through renderVdbFile, as `stoke render` builds a frame).
#pragma once

#include <cmath>
#include <string>

#include "render/camera.h"
#include "render/render_job.h"
#include "render/render_settings.h"
#include "solver/core/errors.h"

namespace stoke_test {

// The error for a render block (JSON text); "no error" when it parses.
inline std::string renderBlockError(const std::string& block)
{
    try {
        stoke::parseRenderSettings(block, "s.json");
    } catch (const stoke::SceneError& e) {
        return std::string(e.what());
    }
    return std::string("no error");
}

// The pixel of a one-pixel camera at `eye` looking at `at` (the sky's up is +y).
inline stoke::PixelValue lookOnePixel(const std::string& file, const stoke::RenderSettings& s, const stoke::Vec3& eye,
                                      const stoke::Vec3& at)
{
    const stoke::Vec3 y(0.f, 1.f, 0.f);
    const stoke::Vec3 up = std::fabs(normalize(at - eye).y) > 0.9f ? stoke::Vec3(0.f, 0.f, -1.f) : y;
    stoke::RenderSettings settings = s;
    settings.camera.up = up;
    settings.lights.environment.up = y;
    return stoke::renderVdbFile(file, settings, stoke::Camera(eye, at, up, 0.001f, 1, 1), 1).at(0, 0);
}

}  // namespace stoke_test
