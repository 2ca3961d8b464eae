// The scene's "render" block (docs/render.md, "The render block"): camera, lights, grid names, the
// volume's optical properties, the colliders' and the water's materials and the sampling settings,
// in SI units. parseRenderSettings
// validates it the way the scene loader validates the rest of the scene: every message is
// "FILE: /render/json/pointer: expected ..., got ..." and unknown keys are rejected.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solver/core/vec3.h"

namespace stoke {

struct CameraSettings {
    std::optional<Vec3> position;        // m; default: framing the volume from +z
    std::optional<Vec3> lookAt;          // m; default: the centre of the volume
    Vec3 up{0.f, 1.f, 0.f};
    float fovDeg = 40.f;                 // vertical field of view, degrees
    int width = 960, height = 540;       // pixels
};

struct DirectionalLight {
    Vec3 direction{-0.5f, -1.f, -0.35f}; // the direction the light travels (normalised on parse)
    Vec3 color{1.f, 1.f, 1.f};
    float intensity = 1.f;               // irradiance on a surface facing the light
};

struct PointLight {
    Vec3 position;                       // m
    Vec3 color{1.f, 1.f, 1.f};
    float intensity = 1.f;               // radiant intensity: irradiance intensity / r^2 at r metres
};

// A constant colour (zenith == horizon) or a gradient from the horizon (and below) to the zenith.
struct EnvironmentSettings {
    Vec3 zenith{0.f, 0.f, 0.f}, horizon{0.f, 0.f, 0.f};
    std::optional<Vec3> up;              // the sky's up; default: the camera's up
    bool isBlack() const;
    // Radiance arriving from direction `dir` (unit vector pointing away from the scene).
    Vec3 radiance(const Vec3& dir, const Vec3& skyUp) const;
};

struct LightSettings {
    std::vector<DirectionalLight> directional;
    std::vector<PointLight> point;
    EnvironmentSettings environment;
};

struct GridNames {
    std::string density = "density", temperature = "temperature", flame = "flame";
    std::string collider = "collider";   // a level set (signed distance, m, negative inside)
    std::string surface = "surface";     // the liquid's level set (signed distance, m, negative inside)
    std::string velocity = "vel";        // m/s, read for the volume's motion blur
};

enum class EmissionField { Flame, Temperature };

// Emitted radiance per metre of path: intensity * w * C, with w the flame value (field flame) or
// the blackbody luminance at the voxel's temperature relative to 1500 K (field temperature), and C
// the blackbody colour of that temperature at unit luminance (blackbody) or `color`.
// kelvin = temperature value * temperatureScale + temperatureOffset.
struct EmissionSettings {
    bool enabled = false;                // the block's "emission" key is present
    EmissionField field = EmissionField::Temperature;
    bool blackbody = true;
    float intensity = 1.f;               // 1/m: radiance per metre of path where w = 1
    float temperatureScale = 1.f;        // K per unit of the temperature grid
    float temperatureOffset = 0.f;       // K
    Vec3 color{1.f, 0.45f, 0.12f};       // used when blackbody is false

    bool needsTemperature() const { return enabled && (blackbody || field == EmissionField::Temperature); }
    bool needsFlame() const { return enabled && field == EmissionField::Flame; }
};

struct VolumeSettings {
    float densityScale = 8.f;            // 1/m: extinction per unit density
    Vec3 albedo{0.85f, 0.85f, 0.85f};    // single-scattering albedo of the smoke
    float anisotropy = 0.2f;             // Henyey-Greenstein g, in (-1, 1)
    EmissionSettings emission;
};

// Colliders drawn as opaque diffuse (Lambertian) surfaces from the frame's collider level set.
struct ColliderSettings {
    bool enabled = true;                 // shade the collider grid of every frame that has one
    Vec3 albedo{0.6f, 0.6f, 0.6f};       // diffuse reflectance, in [0, 1] per channel
};

// The liquid surface of a liquid scene's cache, drawn as a smooth dielectric (render/liquid_surface.h).
struct WaterSettings {
    bool enabled = true;                 // shade the surface grid of every frame that has one
    Vec3 absorption{0.45f, 0.09f, 0.06f};  // Beer-Lambert absorption coefficient inside, 1/m per channel
    float ior = 1.33f;                   // index of refraction (the air around it is 1)
};

// An infinite ground plane under the scene (render/ground_surface.h): a Lambertian surface lit by
// the lights and the sky, receiving the smoke's and the colliders' shadows. A shadow catcher is not
// drawn: it only darkens what is composited under the image, through the EXR's alpha.
struct GroundSettings {
    bool enabled = false;                // the block has a "ground" key (null turns it off)
    float height = 0.f;                  // m, along the sky's up (render/ground_surface.h)
    Vec3 albedo{0.5f, 0.5f, 0.5f};       // diffuse reflectance, in [0, 1] per channel
    float checkerSize = 0.f;             // m, the side of a checker square; 0: no checker
    Vec3 albedo2{0.25f, 0.25f, 0.25f};   // the checker's other squares
    bool shadowCatcher = false;
};

// A points grid of the frame (the embers, or foam and spray) drawn as small spheres
// (render/points_surface.h): emitting (blackbody at their temperature, or a colour) and, with a
// scatter albedo, lit by the lights and the sky.
struct PointsSettings {
    std::string grid = "embers";         // the PointDataGrid's name
    bool enabled = true;
    float radius = 0.004f;               // m
    float intensity = 1.f;               // emitted radiance where w = 1 (as the volume's emission)
    bool blackbody = true;               // colour and brightness from the "temperature" attribute
    Vec3 color{1.f, 0.45f, 0.12f};       // when blackbody is false
    std::optional<Vec3> scatter;         // diffuse albedo lit by the lights and the sky; none: not lit
};

// The whitewater's defaults (a liquid scene with liquid.whitewater): white points 2.5 mm across
// that only scatter.
PointsSettings whitewaterPointsSettings();

// Motion blur over a shutter centred on the frame's time (render/points_surface.h for points,
// render/raymarcher.h for the volume).
struct MotionBlurSettings {
    float shutter = 0.f;                 // the shutter's length, a fraction of a frame; 0: off
    double frameSeconds = 1.0 / 24.0;    // one frame's length, s: set from the scene's fps
    double seconds() const { return double(shutter) * frameSeconds; }
};

// The volume's emission lighting its smoke and the surfaces (render/fire_light.h).
struct FireLightSettings {
    bool enabled = true;                 // when the volume emits
    float scale = 1.f;                   // multiplies the gathered lights' intensity
    int maxLights = 256;
};

struct RenderSettings {
    CameraSettings camera;
    LightSettings lights;
    GridNames grids;
    VolumeSettings volume;
    ColliderSettings colliders;
    WaterSettings water;
    GroundSettings ground;
    // Drawn where the frame has them; "embers" is listed by default.
    std::vector<PointsSettings> points{PointsSettings{}};
    MotionBlurSettings motionBlur;
    FireLightSettings fireLight;
    int samples = 4;                     // per pixel
    float stepVoxels = 0.5f;             // ray step, in voxels of the density grid
    uint32_t seed = 0;
    float exposure = 0.f;                // stops: images are scaled by 2^exposure
    bool lightsGiven = false;            // the block has a "lights" key (it replaced the defaults)
};

// The sky of a liquid scene whose render block gives no lights: water shows what it reflects and
// refracts, so the sky runs from a dark ground (the horizon and below) to a bright zenith.
EnvironmentSettings liquidSceneEnvironment();

// The defaults of a scene without a render block: a key light from the upper right front, and a
// soft blue-grey sky.
RenderSettings defaultRenderSettings();

// Parses the render block (JSON text of the object, as Scene::renderJson holds it; empty text
// gives the defaults). `file` names the scene in messages. Throws SceneError.
RenderSettings parseRenderSettings(const std::string& jsonText, const std::string& file);

}  // namespace stoke
