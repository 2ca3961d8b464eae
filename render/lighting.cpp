// Baking the shading volume (see lighting.h). The sweep is exact for a light along a grid axis and
// otherwise blurs the shadow by at most the bilinear footprint of one voxel per slice, far below
// what a smoke render shows; it costs one pass over the blocks' bounding box per light instead of a
// shadow ray per camera sample. Transmittance integrals use the trapezoid rule between voxel
// centres, the same reconstruction as the camera rays' trilinear samples.
#include "render/lighting.h"

#include <algorithm>
#include <cmath>

#include "render/blackbody.h"
#include "solver/core/parallel.h"

namespace stoke {
namespace {

// The blocks' bounding box in voxel indices: [origin, origin + size).
struct DenseBox {
    std::array<int, 3> origin, size;
};

DenseBox denseBox(const VoxelBlocks& b)
{
    DenseBox box;
    for (int a = 0; a < 3; ++a) {
        box.origin[size_t(a)] = b.blockMin[size_t(a)] * VoxelBlocks::kDim;
        box.size[size_t(a)] = b.blockDims[size_t(a)] * VoxelBlocks::kDim;
    }
    return box;
}

// The channels of voxel p if it is in a block, else null.
float* voxelIn(VoxelBlocks* b, const std::array<int, 3>& p)
{
    const int block = b->blockAt(p[0], p[1], p[2]);
    if (block < 0) return nullptr;
    return b->blockData(block) + size_t(VoxelBlocks::voxelOffset(p[0], p[1], p[2])) * size_t(b->channels);
}

// The six axis directions of the sky bake, in the order +x, -x, +y, -y, +z, -z of index space.
void bakeSky(VoxelBlocks* blocks, const VolumeGrid& grid, const EnvironmentSettings& env, const Vec3& skyUp,
             int channel)
{
    const DenseBox box = denseBox(*blocks);
    const float step = float(grid.voxelSize());
    for (int a = 0; a < 3; ++a) {
        Vec3 axis;
        axis[a] = 1.f;
        const Vec3 worldAxis = normalize(grid.indexToWorldDirection(axis));
        // Each direction carries a sixth of the sphere; the phase function is taken as isotropic
        // for this soft fill (its integral over the sphere is 1).
        const Vec3 fromPlus = env.radiance(worldAxis, skyUp) * (1.f / 6.f);
        const Vec3 fromMinus = env.radiance(-worldAxis, skyUp) * (1.f / 6.f);
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const int n = box.size[size_t(a)], nb = box.size[size_t(b)], nc = box.size[size_t(c)];
        parallelFor(nc, [&](int v) {
            const size_t len = size_t(n);
            std::vector<float> sigma(len + 1, 0.f), towardsPlus(len, 0.f), towardsMinus(len, 0.f);
            std::vector<float*> voxels(len, nullptr);
            for (int u = 0; u < nb; ++u) {
                std::array<int, 3> p;
                p[size_t(b)] = box.origin[size_t(b)] + u;
                p[size_t(c)] = box.origin[size_t(c)] + v;
                bool any = false;
                for (int q = 0; q < n; ++q) {
                    p[size_t(a)] = box.origin[size_t(a)] + q;
                    voxels[size_t(q)] = voxelIn(blocks, p);
                    sigma[size_t(q)] = voxels[size_t(q)] ? voxels[size_t(q)][ShadingVolume::kSigma] : 0.f;
                    any = any || voxels[size_t(q)] != nullptr;
                }
                if (!any) continue;
                float t = 1.f, prev = 0.f;
                for (int q = n - 1; q >= 0; --q) {
                    t *= std::exp(-0.5f * (sigma[size_t(q)] + prev) * step);
                    prev = sigma[size_t(q)];
                    towardsPlus[size_t(q)] = t;
                }
                t = 1.f;
                prev = 0.f;
                for (int q = 0; q < n; ++q) {
                    t *= std::exp(-0.5f * (sigma[size_t(q)] + prev) * step);
                    prev = sigma[size_t(q)];
                    towardsMinus[size_t(q)] = t;
                }
                for (int q = 0; q < n; ++q) {
                    float* vox = voxels[size_t(q)];
                    if (!vox) continue;
                    const Vec3 l = fromPlus * towardsPlus[size_t(q)] + fromMinus * towardsMinus[size_t(q)];
                    vox[channel] += l.x;
                    vox[channel + 1] += l.y;
                    vox[channel + 2] += l.z;
                }
            }
        });
    }
}

}  // namespace

void bakeDirectionalTransmittance(VoxelBlocks* blocks, const Vec3& toLight, double voxelSizeM, int channel)
{
    if (blocks->blockCount() == 0) return;
    const DenseBox box = denseBox(*blocks);
    int a = 0;
    for (int k = 1; k < 3; ++k)
        if (std::fabs(toLight[k]) > std::fabs(toLight[a])) a = k;
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const float da = std::fabs(toLight[a]);
    // Moving one slice towards the light moves (ob, oc) voxels across the slice.
    const float ob = toLight[b] / da, oc = toLight[c] / da;
    const int ib = int(std::floor(ob)), ic = int(std::floor(oc));
    const float fb = ob - float(ib), fc = oc - float(ic);
    const float len = float(voxelSizeM) / da;  // metres between slices along the ray
    const int n = box.size[size_t(a)], nb = box.size[size_t(b)], nc = box.size[size_t(c)];
    const int towards = toLight[a] > 0.f ? 1 : -1;  // the previous slice is q + towards
    std::vector<float> tPrev(size_t(nb) * size_t(nc), 1.f), sPrev(size_t(nb) * size_t(nc), 0.f);
    std::vector<float> tCur(tPrev.size()), sCur(sPrev.size());
    for (int step = 0; step < n; ++step) {
        const int q = towards > 0 ? n - 1 - step : step;
        parallelFor(nc, [&](int v) {
            std::array<int, 3> p;
            p[size_t(a)] = box.origin[size_t(a)] + q;
            p[size_t(c)] = box.origin[size_t(c)] + v;
            // Outside the box the previous slice is empty and lit: T = 1, sigma = 0.
            auto at = [&](const std::vector<float>& s, int uu, int vv, float out) {
                return (uu < 0 || uu >= nb || vv < 0 || vv >= nc) ? out : s[size_t(uu) + size_t(nb) * size_t(vv)];
            };
            for (int u = 0; u < nb; ++u) {
                p[size_t(b)] = box.origin[size_t(b)] + u;
                float* vox = voxelIn(blocks, p);
                const float sigma = vox ? vox[ShadingVolume::kSigma] : 0.f;
                const int u0 = u + ib, v0 = v + ic;
                const float w00 = (1 - fb) * (1 - fc), w10 = fb * (1 - fc), w01 = (1 - fb) * fc, w11 = fb * fc;
                const float tUp = w00 * at(tPrev, u0, v0, 1.f) + w10 * at(tPrev, u0 + 1, v0, 1.f) +
                                  w01 * at(tPrev, u0, v0 + 1, 1.f) + w11 * at(tPrev, u0 + 1, v0 + 1, 1.f);
                const float sUp = w00 * at(sPrev, u0, v0, 0.f) + w10 * at(sPrev, u0 + 1, v0, 0.f) +
                                  w01 * at(sPrev, u0, v0 + 1, 0.f) + w11 * at(sPrev, u0 + 1, v0 + 1, 0.f);
                const float t = tUp * std::exp(-0.5f * (sigma + sUp) * len);
                const size_t idx = size_t(u) + size_t(nb) * size_t(v);
                tCur[idx] = t;
                sCur[idx] = sigma;
                if (vox) vox[channel] = t;
            }
        });
        tPrev.swap(tCur);
        sPrev.swap(sCur);
    }
}

void bakePointTransmittance(VoxelBlocks* blocks, const Vec3& lightIndex, double voxelSizeM, float stepVoxels,
                            int channel)
{
    const DenseBox box = denseBox(*blocks);
    // Extinction is zero beyond one voxel outside the blocks (trilinear support).
    Vec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
        lo[a] = float(box.origin[size_t(a)] - 1);
        hi[a] = float(box.origin[size_t(a)] + box.size[size_t(a)]);
    }
    const float kMaxOpticalDepth = 9.3f;  // T < 1e-4: the light is gone
    parallelFor(blocks->blockCount(), [&](int blk) {
        const auto& o = blocks->origins[size_t(blk)];
        float* data = blocks->blockData(blk);
        for (int k = 0; k < 8; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    const Vec3 p(float(o[0] + i), float(o[1] + j), float(o[2] + k));
                    const Vec3 toLight = lightIndex - p;
                    const float dist = length(toLight);
                    float tau = 0.f;
                    if (dist > 0.f) {
                        const Vec3 dir = toLight / dist;
                        float tEnd = dist;
                        for (int a = 0; a < 3; ++a) {
                            if (dir[a] > 0.f) tEnd = std::min(tEnd, (hi[a] - p[a]) / dir[a]);
                            if (dir[a] < 0.f) tEnd = std::min(tEnd, (lo[a] - p[a]) / dir[a]);
                        }
                        const int steps = std::max(1, int(std::ceil(tEnd / stepVoxels)));
                        const float h = tEnd / float(steps);
                        const float hMetres = h * float(voxelSizeM);
                        for (int s = 0; s < steps && tau < kMaxOpticalDepth; ++s)
                            tau += blocks->sample1(p + dir * ((float(s) + 0.5f) * h), ShadingVolume::kSigma) * hMetres;
                    }
                    data[size_t(VoxelBlocks::voxelOffset(i, j, k)) * size_t(blocks->channels) + size_t(channel)] =
                        std::exp(-tau);
                }
    });
}

ShadingVolume buildShadingVolume(const VolumeGrid& grid, const RenderSettings& settings, const Vec3& skyUp,
                                 bool fireLightLater)
{
    ShadingVolume sv;
    const VolumeSettings& vol = settings.volume;
    const EmissionSettings& em = vol.emission;
    sv.albedo = vol.albedo;
    sv.anisotropy = vol.anisotropy;
    int channels = 1;
    if (em.enabled && em.intensity > 0.f) {
        sv.emissionChannel = channels;
        channels += 3;
    }
    const EnvironmentSettings& env = settings.lights.environment;
    const bool fireLight = settings.fireLight.enabled && sv.emissionChannel >= 0 && settings.fireLight.scale > 0.f;
    if (!env.isBlack() || fireLight) {
        sv.ambientChannel = channels;
        channels += 3;
    }
    for (const DirectionalLight& d : settings.lights.directional) {
        ShadingLight l;
        l.kind = ShadingLight::Kind::Directional;
        l.radiance = d.color * d.intensity;
        l.travelWorld = normalize(d.direction);
        l.channel = channels++;
        sv.lights.push_back(l);
    }
    for (const PointLight& pt : settings.lights.point) {
        ShadingLight l;
        l.kind = ShadingLight::Kind::Point;
        l.radiance = pt.color * pt.intensity;
        l.positionWorld = pt.position;
        l.positionIndex = grid.worldToIndex(pt.position);
        l.channel = channels++;
        sv.lights.push_back(l);
    }
    // Outside every block: nothing attenuates, emits or scatters, and every light arrives whole.
    std::vector<float> outside(size_t(channels), 0.f);
    for (const ShadingLight& l : sv.lights) outside[size_t(l.channel)] = 1.f;

    const BlackbodyTable& table = BlackbodyTable::instance();
    const int emissionChannel = sv.emissionChannel;
    sv.blocks = grid.buildBlocks(channels, outside, [&](const RoleValues& v, float* out) {
        // Negative densities (overshoots in other tools' caches) would amplify light: they are empty.
        out[ShadingVolume::kSigma] = std::max(0.f, v.density) * vol.densityScale;
        if (emissionChannel < 0) return;
        const float kelvin = v.temperature * em.temperatureScale + em.temperatureOffset;
        const float w = em.field == EmissionField::Flame ? std::max(0.f, v.flame) : table.luminanceRatio(kelvin);
        const Vec3 color = em.blackbody ? table.color(kelvin) : em.color;
        const Vec3 le = color * (em.intensity * w);
        out[emissionChannel] = le.x;
        out[emissionChannel + 1] = le.y;
        out[emissionChannel + 2] = le.z;
    });
    if (grid.hasVelocity()) {
        sv.velocity = grid.buildBlocks(3, {0.f, 0.f, 0.f}, [](const RoleValues& v, float* out) {
            out[0] = v.velocity.x;
            out[1] = v.velocity.y;
            out[2] = v.velocity.z;
        });
    }
    if (!env.isBlack()) bakeSky(&sv.blocks, grid, env, skyUp, sv.ambientChannel);
    if (fireLight) {
        sv.fire = gatherFireLights(sv.blocks, sv.emissionChannel, grid, settings.fireLight.scale,
                                   settings.fireLight.maxLights);
        if (!fireLightLater) bakeFireLight(&sv.blocks, sv.fire, grid, sv.ambientChannel);
    }
    for (const ShadingLight& l : sv.lights) {
        if (l.kind == ShadingLight::Kind::Directional) {
            const Vec3 toLight = normalize(grid.worldToIndexDirection(-l.travelWorld));
            bakeDirectionalTransmittance(&sv.blocks, toLight, grid.voxelSize(), l.channel);
        } else {
            bakePointTransmittance(&sv.blocks, l.positionIndex, grid.voxelSize(), 1.f, l.channel);
        }
    }
    return sv;
}

}  // namespace stoke
