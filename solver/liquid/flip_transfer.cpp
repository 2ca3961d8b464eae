#include "solver/liquid/flip_transfer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/parallel.h"
#include "solver/liquid/particle_bins.h"

namespace stoke {
namespace {

// The trilinear stencil of one world point on both lattices of each axis at once: the cell
// centres (lattice 0: n samples, offset by half a cell) and the faces normal to the axis (lattice
// 1: n + 1 samples). Component `axis` of the MAC grid uses the face lattice along its own axis and
// the centre lattice along the others, each clamped so that the 2x2x2 stencil stays inside the
// component's array; computed once for the three components (and the two fields FLIP reads).
struct MacStencil {
    int base[2][3];
    float frac[2][3];
    int size[2][3];

    MacStencil(const GridSpec& g, const Vec3& world)
    {
        const int cells[3] = {g.nx, g.ny, g.nz};
        for (int lattice = 0; lattice < 2; ++lattice)
            for (int a = 0; a < 3; ++a) {
                const int n = cells[a] + lattice;
                float q = (world[a] - g.origin[a]) / g.dx - (lattice ? 0.f : 0.5f);
                q = std::clamp(q, 0.f, float(n - 1));
                int b = std::min(int(std::floor(q)), n - 2);
                b = std::max(b, 0);
                base[lattice][a] = b;
                frac[lattice][a] = n > 1 ? q - float(b) : 0.f;
                size[lattice][a] = n;
            }
    }

    // The base corner and fractions of component `axis`'s stencil.
    void corner(int axis, int b[3], float f[3]) const
    {
        for (int a = 0; a < 3; ++a) {
            b[a] = base[a == axis][a];
            f[a] = frac[a == axis][a];
        }
    }

    float sample(const Array3f& comp, int axis) const
    {
        const int lx = axis == 0, ly = axis == 1, lz = axis == 2;
        const int b0 = base[lx][0], b1 = base[ly][1], b2 = base[lz][2];
        const float f0 = frac[lx][0], f1 = frac[ly][1], f2 = frac[lz][2];
        const int i1 = std::min(b0 + 1, size[lx][0] - 1), j1 = std::min(b1 + 1, size[ly][1] - 1),
                  k1 = std::min(b2 + 1, size[lz][2] - 1);
        auto lerp = [](float a, float c, float t) { return a + (c - a) * t; };
        const float c00 = lerp(comp(b0, b1, b2), comp(i1, b1, b2), f0);
        const float c10 = lerp(comp(b0, j1, b2), comp(i1, j1, b2), f0);
        const float c01 = lerp(comp(b0, b1, k1), comp(i1, b1, k1), f0);
        const float c11 = lerp(comp(b0, j1, k1), comp(i1, j1, k1), f0);
        return lerp(lerp(c00, c10, f1), lerp(c01, c11, f1), f2);
    }

    Vec3 sample(const MacVelocity& vel) const { return Vec3(sample(vel.u, 0), sample(vel.v, 1), sample(vel.w, 2)); }
};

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
    // All three components in each pass (each component's faces lie in the same rows), so that a
    // particle's stencil is computed and its data read once.
    for (int pz = 0; pz < 3; ++pz)
        for (int py = 0; py < 3; ++py)
            parallelFor(rowsY * rowsZ, [&](int row) {
                const int cj = py + 3 * (row % rowsY), ck = pz + 3 * (row / rowsY);
                if (cj >= grid.ny || ck >= grid.nz) return;
                for (uint32_t q = bins.rowBegin(0, cj, ck), e = bins.rowEnd(grid.nx - 1, cj, ck); q < e; ++q) {
                    const size_t n = bins.order[q];
                    const Vec3 x(bins.x[q], bins.y[q], bins.z[q]);
                    const MacStencil st(grid, x);
                    for (int axis = 0; axis < 3; ++axis) {
                        Array3f& sum = vel->component(axis);
                        Array3f& wsum = w.component(axis);
                        int b[3];
                        float f[3];
                        st.corner(axis, b, f);
                        for (int c = 0; c < 8; ++c) {
                            const int i = b[0] + (c & 1), j = b[1] + ((c >> 1) & 1), k = b[2] + ((c >> 2) & 1);
                            if (i >= sum.nx() || j >= sum.ny() || k >= sum.nz()) continue;
                            const float wt = (c & 1 ? f[0] : 1.f - f[0]) * (c & 2 ? f[1] : 1.f - f[1]) *
                                             (c & 4 ? f[2] : 1.f - f[2]);
                            float v = (*comps[axis])[n];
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
                }
            });
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& sum = vel->component(axis);
        const Array3f& wsum = w.component(axis);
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
    return MacStencil(grid, world).sample(vel);
}

void gridToParticles(const GridSpec& grid, const MacVelocity& before, const MacVelocity& after, float flipRatio,
                     LiquidParticles* p)
{
    parallelForChunks(p->size(), kParticleChunk, [&](size_t b, size_t e) {
        for (size_t m = b; m < e; ++m) {
            const Vec3 x(p->px[m], p->py[m], p->pz[m]);
            const MacStencil at(grid, x);
            const Vec3 pic = at.sample(after);
            const Vec3 change = pic - at.sample(before);
            const Vec3 own(p->vx[m], p->vy[m], p->vz[m]);
            const Vec3 v = (own + change) * flipRatio + pic * (1.f - flipRatio);
            p->vx[m] = v.x;
            p->vy[m] = v.y;
            p->vz[m] = v.z;
        }
    });
}

void gridToParticlesApic(const GridSpec& grid, const MacVelocity& vel, LiquidParticles* p)
{
    const float invH = 1.f / grid.dx;
    parallelForChunks(p->size(), kParticleChunk, [&](size_t b, size_t e) {
        for (size_t q = b; q < e; ++q) {
            const Vec3 x(p->px[q], p->py[q], p->pz[q]);
            float* v[3] = {&p->vx[q], &p->vy[q], &p->vz[q]};
            const MacStencil st(grid, x);
            for (int axis = 0; axis < 3; ++axis) {
                const Array3f& comp = vel.component(axis);
                int b[3];
                float f[3];
                st.corner(axis, b, f);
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
