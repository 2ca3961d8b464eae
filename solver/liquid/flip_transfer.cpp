#include "solver/liquid/flip_transfer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/parallel.h"
#include "solver/liquid/particle_bins.h"

namespace stoke {
namespace {

// The lattice of component `axis`: its sample (i, j, k) sits at origin + (i + 1/2, j + 1/2, k + 1/2) h
// less h/2 along `axis`. Returns the base index and fractions of a world point, clamped so that
// the 2x2x2 stencil stays inside the component's array.
void stencil(const GridSpec& g, const Array3f& comp, int axis, const Vec3& world, int base[3], float frac[3])
{
    const int n[3] = {comp.nx(), comp.ny(), comp.nz()};
    for (int a = 0; a < 3; ++a) {
        float q = (world[a] - g.origin[a]) / g.dx - (a == axis ? 0.f : 0.5f);
        q = std::clamp(q, 0.f, float(n[a] - 1));
        int b = std::min(int(std::floor(q)), n[a] - 2);
        b = std::max(b, 0);
        base[a] = b;
        frac[a] = n[a] > 1 ? q - float(b) : 0.f;
    }
}

float sampleComponent(const GridSpec& g, const Array3f& comp, int axis, const Vec3& world)
{
    int b[3];
    float f[3];
    stencil(g, comp, axis, world, b, f);
    const int i1 = std::min(b[0] + 1, comp.nx() - 1), j1 = std::min(b[1] + 1, comp.ny() - 1),
              k1 = std::min(b[2] + 1, comp.nz() - 1);
    auto lerp = [](float a, float c, float t) { return a + (c - a) * t; };
    const float c00 = lerp(comp(b[0], b[1], b[2]), comp(i1, b[1], b[2]), f[0]);
    const float c10 = lerp(comp(b[0], j1, b[2]), comp(i1, j1, b[2]), f[0]);
    const float c01 = lerp(comp(b[0], b[1], k1), comp(i1, b[1], k1), f[0]);
    const float c11 = lerp(comp(b[0], j1, k1), comp(i1, j1, k1), f[0]);
    return lerp(lerp(c00, c10, f[1]), lerp(c01, c11, f[1]), f[2]);
}

}  // namespace

void particlesToGrid(const GridSpec& grid, const LiquidParticles& p, const ParticleBins& bins, MacVelocity* vel,
                     MacVelocity* weights, bool affine)
{
    MacVelocity local;
    MacVelocity& w = weights ? *weights : local;
    w.resize(grid);
    w.fill(0.f);
    vel->fill(0.f);
    const std::vector<float>* comps[3] = {&p.vx, &p.vy, &p.vz};
    // A scatter without races, as the device's p2g phases (kernels/flip.cl): a task takes one row
    // of cells (cj, ck) and adds its particles to the faces they reach, which lie in the face rows
    // cj - 1 to cj + 1 and ck - 1 to ck + 1; one pass takes the rows with cj % 3 == py and
    // ck % 3 == pz, so no two tasks of a pass share a face row, and the nine passes go in a fixed
    // order. Each face's sum is then in a fixed order (pass, then particle): the same bytes for any
    // thread count.
    const int rowsY = (grid.ny + 2) / 3, rowsZ = (grid.nz + 2) / 3;
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& sum = vel->component(axis);
        Array3f& wsum = w.component(axis);
        const std::vector<float>& value = *comps[axis];
        for (int pz = 0; pz < 3; ++pz)
            for (int py = 0; py < 3; ++py)
                parallelFor(rowsY * rowsZ, [&](int row) {
                    const int cj = py + 3 * (row % rowsY), ck = pz + 3 * (row / rowsY);
                    if (cj >= grid.ny || ck >= grid.nz) return;
                    for (uint32_t q = bins.rowBegin(0, cj, ck), e = bins.rowEnd(grid.nx - 1, cj, ck); q < e; ++q) {
                        const size_t n = bins.order[q];
                        const Vec3 x(bins.x[q], bins.y[q], bins.z[q]);
                        int b[3];
                        float f[3];
                        stencil(grid, sum, axis, x, b, f);
                        for (int c = 0; c < 8; ++c) {
                            const int i = b[0] + (c & 1), j = b[1] + ((c >> 1) & 1), k = b[2] + ((c >> 2) & 1);
                            if (i >= sum.nx() || j >= sum.ny() || k >= sum.nz()) continue;
                            const float wt = (c & 1 ? f[0] : 1.f - f[0]) * (c & 2 ? f[1] : 1.f - f[1]) *
                                             (c & 4 ? f[2] : 1.f - f[2]);
                            float v = value[n];
                            if (affine) {
                                // The face's offset from the particle, m.
                                const Vec3 face = grid.faceCentreWorld(axis, i, j, k);
                                v += p.c[3 * axis][n] * (face.x - x.x) + p.c[3 * axis + 1][n] * (face.y - x.y) +
                                     p.c[3 * axis + 2][n] * (face.z - x.z);
                            }
                            sum(i, j, k) += wt * v;
                            wsum(i, j, k) += wt;
                        }
                    }
                });
        parallelFor(sum.nz(), [&](int k) {
            for (int j = 0; j < sum.ny(); ++j)
                for (int i = 0; i < sum.nx(); ++i) {
                    float& s0 = sum(i, j, k);
                    const float ws = wsum(i, j, k);
                    s0 = ws > 0.f ? s0 / ws : 0.f;
                }
        });
    }
}

void particlesToGrid(const GridSpec& grid, const LiquidParticles& p, MacVelocity* vel, MacVelocity* weights,
                     bool affine)
{
    ParticleBins bins;
    bins.build(grid, p);
    particlesToGrid(grid, p, bins, vel, weights, affine);
}

Vec3 sampleMac(const GridSpec& grid, const MacVelocity& vel, const Vec3& world)
{
    return Vec3(sampleComponent(grid, vel.u, 0, world), sampleComponent(grid, vel.v, 1, world),
                sampleComponent(grid, vel.w, 2, world));
}

void gridToParticles(const GridSpec& grid, const MacVelocity& before, const MacVelocity& after, float flipRatio,
                     LiquidParticles* p)
{
    const int n = int(p->size());
    constexpr int kChunk = 4096;
    parallelFor((n + kChunk - 1) / kChunk, [&](int c) {
        for (int m = c * kChunk, e = std::min(n, m + kChunk); m < e; ++m) {
            const Vec3 x(p->px[size_t(m)], p->py[size_t(m)], p->pz[size_t(m)]);
            const Vec3 pic = sampleMac(grid, after, x);
            const Vec3 change = pic - sampleMac(grid, before, x);
            const Vec3 own(p->vx[size_t(m)], p->vy[size_t(m)], p->vz[size_t(m)]);
            const Vec3 v = (own + change) * flipRatio + pic * (1.f - flipRatio);
            p->vx[size_t(m)] = v.x;
            p->vy[size_t(m)] = v.y;
            p->vz[size_t(m)] = v.z;
        }
    });
}

void gridToParticlesApic(const GridSpec& grid, const MacVelocity& vel, LiquidParticles* p)
{
    const int n = int(p->size());
    constexpr int kChunk = 4096;
    const float invH = 1.f / grid.dx;
    parallelFor((n + kChunk - 1) / kChunk, [&](int chunk) {
        for (int m = chunk * kChunk, e = std::min(n, m + kChunk); m < e; ++m) {
            const size_t q = size_t(m);
            const Vec3 x(p->px[q], p->py[q], p->pz[q]);
            float* v[3] = {&p->vx[q], &p->vy[q], &p->vz[q]};
            for (int axis = 0; axis < 3; ++axis) {
                const Array3f& comp = vel.component(axis);
                int b[3];
                float f[3];
                stencil(grid, comp, axis, x, b, f);
                float value = 0.f, grad[3] = {0.f, 0.f, 0.f};
                for (int c = 0; c < 8; ++c) {
                    const int i = std::min(b[0] + (c & 1), comp.nx() - 1),
                              j = std::min(b[1] + ((c >> 1) & 1), comp.ny() - 1),
                              k = std::min(b[2] + ((c >> 2) & 1), comp.nz() - 1);
                    const float wx = c & 1 ? f[0] : 1.f - f[0], wy = c & 2 ? f[1] : 1.f - f[1],
                                wz = c & 4 ? f[2] : 1.f - f[2];
                    const float u = comp(i, j, k);
                    value += wx * wy * wz * u;
                    // The gradient of the trilinear weight, per meter.
                    grad[0] += (c & 1 ? 1.f : -1.f) * invH * wy * wz * u;
                    grad[1] += (c & 2 ? 1.f : -1.f) * invH * wx * wz * u;
                    grad[2] += (c & 4 ? 1.f : -1.f) * invH * wx * wy * u;
                }
                *v[axis] = value;
                for (int d = 0; d < 3; ++d) p->c[3 * axis + d][q] = grad[d];
            }
        }
    });
}

void classifyLiquidCells(const GridSpec& g, const ParticleBins& bins, FlagGrid* flags)
{
    FlagGrid& f = *flags;
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t c = f.index(i, j, k);
                if (!isSolid(f[c])) f[c] = bins.count[bins.cell(i, j, k)] ? uint8_t(kCellFluid) : uint8_t(0);
            }
    });
}

}  // namespace stoke
