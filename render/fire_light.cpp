// Virtual point lights from the fire's emission (see fire_light.h).
#include "render/fire_light.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "render/surface_shader.h"
#include "solver/core/parallel.h"

namespace stoke {
namespace {

constexpr float kPi = 3.14159265358979f;

float luminance(const Vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

// One cluster's sums while gathering.
struct Cluster {
    Vec3 intensity;            // sum of j dV
    double weight = 0.0;       // sum of luminance(j dV)
    double cx = 0.0, cy = 0.0, cz = 0.0;  // luminance-weighted sums of voxel positions
};

}  // namespace

Vec3 FireLights::irradiance(const Vec3& p, const Vec3& n, Occluded occluded, const void* context) const
{
    Vec3 e;
    if (lights.empty()) return e;
    {
        const Vec3 d = centre - p;
        const float r2 = dot(d, d), far = kFarRadii * radius + minDistanceM;
        if (r2 > far * far) {
            const float c = dot(n, d) / std::sqrt(r2);
            if (!(c > 0.f) || (occluded && occluded(context, p, centre))) return e;
            return intensity * (c / r2);
        }
    }
    bool visible[kGroups];
    for (int g = 0; g < kGroups; ++g) visible[g] = groupUsed[g] && !(occluded && occluded(context, p, groupCentre[g]));
    const float r2min = minDistanceM * minDistanceM;
    for (int g = 0; g < kGroups; ++g) {
        if (!visible[g]) continue;
        const Vec3 d = groupCentre[g] - p;
        const float r2 = dot(d, d), far = kFarRadii * groupRadius[g] + minDistanceM;
        if (r2 > far * far) {
            const float c = dot(n, d) / std::sqrt(r2);
            if (c > 0.f) e += groupIntensity[g] * (c / r2);
            continue;
        }
        for (int index : groupLights[g]) {
            const FireLight& l = lights[size_t(index)];
            const Vec3 dl = l.positionWorld - p;
            const float rl2 = dot(dl, dl);
            const float c = dot(n, dl) / std::sqrt(std::max(rl2, 1e-30f));
            if (!(c > 0.f)) continue;
            e += l.intensity * (c / std::max(rl2, r2min));
        }
    }
    return e;
}

FireLights gatherFireLights(const VoxelBlocks& blocks, int em, const VolumeGrid& grid, float scale, int maxLights)
{
    FireLights out;
    if (em < 0 || blocks.blockCount() == 0 || !(scale > 0.f)) return out;
    const double h = grid.voxelSize(), dv = h * h * h;
    // Each block's sums first (in parallel), then the clusters of 2^level blocks a side.
    std::vector<Cluster> perBlock(size_t(blocks.blockCount()));
    parallelFor(blocks.blockCount(), [&](int b) {
        const float* data = blocks.blockData(b);
        const auto& o = blocks.origins[size_t(b)];
        Cluster c;
        for (int k = 0; k < 8; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    const float* v = data + size_t(VoxelBlocks::voxelOffset(i, j, k)) * size_t(blocks.channels);
                    const Vec3 le(v[em], v[em + 1], v[em + 2]);
                    const float w = luminance(le);
                    if (!(w > 0.f)) continue;
                    c.intensity += le;
                    c.weight += double(w);
                    c.cx += double(w) * double(o[0] + i);
                    c.cy += double(w) * double(o[1] + j);
                    c.cz += double(w) * double(o[2] + k);
                }
        perBlock[size_t(b)] = c;
    });
    for (int level = 0;; ++level) {
        std::map<std::tuple<int, int, int>, Cluster> clusters;  // ordered: the same lights every run
        for (int b = 0; b < blocks.blockCount(); ++b) {
            const Cluster& c = perBlock[size_t(b)];
            if (!(c.weight > 0.0)) continue;
            const auto& o = blocks.origins[size_t(b)];
            const int shift = VoxelBlocks::kLog2Dim + level;
            Cluster& into = clusters[{o[0] >> shift, o[1] >> shift, o[2] >> shift}];
            into.intensity += c.intensity;
            into.weight += c.weight;
            into.cx += c.cx;
            into.cy += c.cy;
            into.cz += c.cz;
        }
        if (int(clusters.size()) > maxLights && level < 16) continue;
        out.minDistanceM = float(0.5 * h * double(VoxelBlocks::kDim << level));
        Vec3 centre;
        double total = 0.0;
        for (const auto& entry : clusters) {
            const Cluster& c = entry.second;
            FireLight l;
            l.positionIndex = Vec3(float(c.cx / c.weight), float(c.cy / c.weight), float(c.cz / c.weight));
            l.positionWorld = grid.indexToWorld(l.positionIndex);
            l.intensity = c.intensity * float(dv * double(scale));
            out.lights.push_back(l);
            centre += l.positionWorld * float(c.weight);
            total += c.weight;
        }
        centre = centre * float(1.0 / total);
        // The shadow groups: the four sides of the fire's centre in x and z.
        Vec3 sum[FireLights::kGroups];
        float weight[FireLights::kGroups] = {0.f, 0.f, 0.f, 0.f};
        for (FireLight& l : out.lights) {
            l.group = (l.positionWorld.x >= centre.x ? 1 : 0) + (l.positionWorld.z >= centre.z ? 2 : 0);
            const float w = luminance(l.intensity);
            sum[l.group] += l.positionWorld * w;
            weight[l.group] += w;
        }
        for (int g = 0; g < FireLights::kGroups; ++g) {
            out.groupUsed[g] = weight[g] > 0.f;
            if (out.groupUsed[g]) out.groupCentre[g] = sum[g] * (1.f / weight[g]);
        }
        out.centre = Vec3();
        float all = 0.f;
        for (int g = 0; g < FireLights::kGroups; ++g) {
            out.centre += sum[g];
            all += weight[g];
        }
        out.centre = all > 0.f ? out.centre * (1.f / all) : centre;
        for (size_t k = 0; k < out.lights.size(); ++k) {
            const FireLight& l = out.lights[k];
            out.intensity += l.intensity;
            out.radius = std::max(out.radius, length(l.positionWorld - out.centre));
            out.groupLights[l.group].push_back(int(k));
            out.groupIntensity[l.group] += l.intensity;
            out.groupRadius[l.group] =
                std::max(out.groupRadius[l.group], length(l.positionWorld - out.groupCentre[l.group]));
        }
        return out;
    }
}

void bakeFireLight(VoxelBlocks* blocks, const FireLights& fire, const VolumeGrid& grid, int channel,
                   const SurfaceShader* occluder)
{
    if (fire.empty() || blocks->blockCount() == 0) return;
    const double h = grid.voxelSize();
    // The lattice: every `spacing` voxels over the blocks' box, coarsened until it fits the budget.
    std::array<int, 3> lo, n;
    int spacing = 4;
    for (;;) {
        size_t points = 1;
        for (int a = 0; a < 3; ++a) {
            lo[size_t(a)] = blocks->blockMin[size_t(a)] * VoxelBlocks::kDim;
            const int voxels = blocks->blockDims[size_t(a)] * VoxelBlocks::kDim;
            n[size_t(a)] = (voxels + spacing - 1) / spacing + 1;  // at least 2: the last reaches past the box
            points *= size_t(n[size_t(a)]);
        }
        // Only the points next to a block are computed; the box's count bounds them.
        if (double(points) * double(fire.lights.size()) <= kFireLightPairBudget || spacing >= 64) break;
        spacing *= 2;
    }
    const size_t count = size_t(n[0]) * size_t(n[1]) * size_t(n[2]);
    std::vector<char> needed(count, 0);
    auto latticeIndex = [&](int i, int j, int k) {
        return size_t(i) + size_t(n[0]) * (size_t(j) + size_t(n[1]) * size_t(k));
    };
    for (const auto& o : blocks->origins) {
        int b0[3], b1[3];
        for (int a = 0; a < 3; ++a) {
            b0[a] = (o[size_t(a)] - lo[size_t(a)]) / spacing;
            b1[a] = std::min(n[size_t(a)] - 1, (o[size_t(a)] + VoxelBlocks::kDim - 1 - lo[size_t(a)]) / spacing + 1);
        }
        for (int k = b0[2]; k <= b1[2]; ++k)
            for (int j = b0[1]; j <= b1[1]; ++j)
                for (int i = b0[0]; i <= b1[0]; ++i) needed[latticeIndex(i, j, k)] = 1;
    }
    std::vector<Vec3> lattice(count);
    const float rMinVoxels = float(double(fire.minDistanceM) / h);
    const float metresPerVoxel = float(h);
    parallelFor(n[2], [&](int k) {
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const size_t at = latticeIndex(i, j, k);
                if (!needed[at]) continue;
                const Vec3 x(float(lo[0] + i * spacing), float(lo[1] + j * spacing), float(lo[2] + k * spacing));
                bool visible[FireLights::kGroups];
                const Vec3 xw = grid.indexToWorld(x);
                for (int g = 0; g < FireLights::kGroups; ++g) {
                    visible[g] = fire.groupUsed[g];
                    if (!visible[g] || !occluder) continue;
                    const Vec3 d = fire.groupCentre[g] - xw;
                    const float r = length(d);
                    SurfaceHit hit;
                    visible[g] = !(r > 0.f && occluder->intersect(Ray{xw, d / r}, r, &hit));
                }
                Vec3 sum;
                for (const FireLight& l : fire.lights) {
                    if (!visible[l.group]) continue;
                    const Vec3 d = l.positionIndex - x;
                    const float r = length(d);
                    // The smoke between: midpoint steps of at most two voxels.
                    float tau = 0.f;
                    if (r > 0.f) {
                        const int steps = std::max(1, int(std::ceil(r / 2.f)));
                        const float hs = r / float(steps);
                        for (int s = 0; s < steps && tau < 9.3f; ++s)
                            tau += blocks->sample1(x + d * ((float(s) + 0.5f) / float(steps)), 0) * hs *
                                   metresPerVoxel;
                    }
                    const float rm = std::max(r, rMinVoxels) * metresPerVoxel;
                    sum += l.intensity * (std::exp(-tau) / (rm * rm));
                }
                lattice[at] = sum * (1.f / (4.f * kPi));
            }
    });
    // Trilinear from the lattice into every voxel of every block.
    const float inv = 1.f / float(spacing);
    parallelFor(blocks->blockCount(), [&](int b) {
        float* data = blocks->blockData(b);
        const auto& o = blocks->origins[size_t(b)];
        for (int k = 0; k < 8; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    const float gx = float(o[0] + i - lo[0]) * inv, gy = float(o[1] + j - lo[1]) * inv,
                                gz = float(o[2] + k - lo[2]) * inv;
                    const int ix = std::min(n[0] - 2, int(gx)), iy = std::min(n[1] - 2, int(gy)),
                              iz = std::min(n[2] - 2, int(gz));
                    const float tx = gx - float(ix), ty = gy - float(iy), tz = gz - float(iz);
                    Vec3 v;
                    for (int c = 0; c < 8; ++c) {
                        const int dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
                        const float w = (dx ? tx : 1.f - tx) * (dy ? ty : 1.f - ty) * (dz ? tz : 1.f - tz);
                        if (w > 0.f) v += lattice[latticeIndex(ix + dx, iy + dy, iz + dz)] * w;
                    }
                    float* vox = data + size_t(VoxelBlocks::voxelOffset(i, j, k)) * size_t(blocks->channels);
                    vox[channel] += v.x;
                    vox[channel + 1] += v.y;
                    vox[channel + 2] += v.z;
                }
    });
}

}  // namespace stoke
