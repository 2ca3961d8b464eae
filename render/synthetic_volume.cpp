// Synthetic cache frames (see synthetic_volume.h). Only smooth closed-form functions of the
// position and the frame: the same bytes on every run and thread count.
#include "render/synthetic_volume.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/array3.h"
#include "solver/core/parallel.h"
#include "solver/io/vdb_cache.h"

namespace stoke {
namespace {

constexpr float kAmbientK = 293.15f;

float smoothstep(float e0, float e1, float x)
{
    const float t = std::min(1.f, std::max(0.f, (x - e0) / (e1 - e0)));
    return t * t * (3.f - 2.f * t);
}

GridSpec unitCube(int n) { return GridSpec{n, n, n, 1.f / float(n), Vec3(0.f, 0.f, 0.f)}; }

// The frame's velocity and embers, when it has them.
struct Motion {
    const Array3<Vec3>* velocity = nullptr;
    PointsField embers;
};

void writeFields(const std::string& path, const GridSpec& g, int frame, const char* scene, Array3f* density,
                 Array3f* temperature, Array3f* flame, bool zUp = false, const Motion* motion = nullptr)
{
    FrameFields fields;
    fields.grid = g;
    fields.zUp = zUp;
    fields.scalars = {{"density", density, 0.f, 0.f}, {"temperature", temperature, kAmbientK, 0.5f}};
    if (flame) fields.scalars.push_back({"flame", flame, 0.f, 0.f});
    if (motion) {
        fields.vectors.push_back({"vel", motion->velocity, 0.f});
        fields.points.push_back(motion->embers);
    }
    fields.numberMeta = {{"frame", double(frame)}, {"ambient_temperature_K", double(kAmbientK)},
                         {"voxel_size_m", double(g.dx)}};
    fields.stringMeta = {{"scene", scene}};
    writeFrameVdb(path, fields, false, Compression::Blosc);
}

}  // namespace

void writeSyntheticFireFrame(const std::string& path, int n, int frame, bool zUp, bool motion)
{
    const GridSpec g = unitCube(n);
    Array3f density(n, n, n, 0.f), temperature(n, n, n, kAmbientK), flame(n, n, n, 0.f);
    Array3<Vec3> velocity(motion ? n : 0, motion ? n : 0, motion ? n : 0);
    const float phase = 0.7f * float(frame);
    parallelFor(n, [&](int k) {
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                const float y = p.y;
                // The column sways and its surface is broken by a few travelling sine waves.
                const float cx = 0.5f + 0.04f * std::sin(9.f * y - phase);
                const float cz = 0.5f + 0.03f * std::sin(7.f * y + 1.3f * phase);
                const float dx = p.x - cx, dz = p.z - cz;
                const float r = std::sqrt(dx * dx + dz * dz);
                const float ang = std::atan2(dz, dx);
                const float wave = 0.5f + 0.25f * std::sin(5.f * ang + 14.f * y - 2.f * phase) +
                                   0.25f * std::sin(3.f * ang - 23.f * y + 3.f * phase);
                // Flame: a cone from the burner (y = 0.08 m, radius 0.16 m) to its tip near 0.62 m.
                const float along = (y - 0.08f) / 0.54f;
                const float radius = 0.16f * (1.f - along) * (0.75f + 0.5f * wave);
                float f = 0.f;
                if (along > 0.f && along < 1.f) f = smoothstep(0.f, 0.05f, radius - r) * smoothstep(0.f, 0.08f, along);
                // Soot: a widening plume from the flame's upper half to the top.
                const float plumeR = 0.08f + 0.35f * std::max(0.f, y - 0.35f);
                const float soot = smoothstep(0.3f, 0.55f, y) * std::exp(-(r * r) / (plumeR * plumeR)) *
                                   (0.55f + 0.45f * wave) * (1.f - smoothstep(0.85f, 0.99f, y));
                const float d = 0.9f * soot + 0.15f * f;
                density(i, j, k) = d > 0.003f ? d : 0.f;
                flame(i, j, k) = f > 0.003f ? f : 0.f;
                temperature(i, j, k) = kAmbientK + 1550.f * std::pow(f, 0.6f) + 250.f * soot;
                // Rising fastest in the flame, with the column's sway.
                if (motion) velocity(i, j, k) = Vec3(0.3f * dx, 0.4f + 1.6f * f + 0.8f * soot, 0.3f * dz);
            }
        }
    });
    if (!motion) {
        writeFields(path, g, frame, "synthetic_fire", &density, &temperature, &flame, zUp);
        return;
    }
    // Embers on a spiral up the plume, cooling as they rise, flung outwards a little.
    constexpr int kEmbers = 400;
    std::vector<float> px(kEmbers), py(kEmbers), pz(kEmbers), vx(kEmbers), vy(kEmbers), vz(kEmbers), kelvin(kEmbers);
    for (int e = 0; e < kEmbers; ++e) {
        const float u = (float(e) + 0.5f) / float(kEmbers);
        const float ang = 2.39996f * float(e) + 0.2f * float(frame);  // the golden angle
        const float r = 0.05f + 0.2f * u;
        px[size_t(e)] = 0.5f + r * std::cos(ang);
        py[size_t(e)] = 0.2f + 0.7f * u;
        pz[size_t(e)] = 0.5f + r * std::sin(ang);
        vx[size_t(e)] = 0.4f * std::cos(ang);
        vy[size_t(e)] = 1.2f + 0.8f * (1.f - u);
        vz[size_t(e)] = 0.4f * std::sin(ang);
        kelvin[size_t(e)] = 1500.f - 700.f * u;
    }
    Motion m;
    m.velocity = &velocity;
    m.embers.name = "embers";
    m.embers.count = size_t(kEmbers);
    m.embers.px = px.data();
    m.embers.py = py.data();
    m.embers.pz = pz.data();
    m.embers.vec3Attributes.push_back({"v", {vx.data(), vy.data(), vz.data()}});
    m.embers.floatAttributes.push_back({"temperature", kelvin.data()});
    writeFields(path, g, frame, "synthetic_fire", &density, &temperature, &flame, zUp, &m);
}

void writeSyntheticSmokeFrame(const std::string& path, int n, int frame, bool zUp)
{
    const GridSpec g = unitCube(n);
    Array3f density(n, n, n, 0.f), temperature(n, n, n, kAmbientK);
    const float f = float(frame);
    // The puff's centre rises 4 cm and its radius grows 1.5 cm a frame.
    const Vec3 centre(0.5f + 0.01f * std::sin(0.9f * f), 0.3f + 0.04f * f, 0.5f);
    const float radius = 0.16f + 0.015f * f;
    parallelFor(n, [&](int k) {
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                const Vec3 p = g.cellCentreWorld(i, j, k);
                const Vec3 q = p - centre;
                const float r = length(q);
                const float ang = std::atan2(q.z, q.x), elev = q.y / std::max(r, 1e-6f);
                const float wave = 0.6f * std::sin(6.f * ang + 9.f * elev - 0.8f * f) +
                                   0.4f * std::sin(11.f * elev - 4.f * ang + 1.1f * f);
                const float surface = radius * (1.f + 0.18f * wave);
                // Thicker in the core, a soft edge 3 cm wide, and a curl of wisps inside.
                const float core = smoothstep(-0.03f, 0.03f, surface - r);
                const float wisps = 0.7f + 0.3f * std::sin(31.f * p.x + 17.f * p.y - 23.f * p.z + f);
                const float d = core * wisps * (1.f - 0.5f * r / std::max(surface, 1e-6f));
                density(i, j, k) = d > 0.004f ? d : 0.f;
                temperature(i, j, k) = kAmbientK + 150.f * core;
            }
        }
    });
    writeFields(path, g, frame, "synthetic_smoke", &density, &temperature, nullptr, zUp);
}

}  // namespace stoke
