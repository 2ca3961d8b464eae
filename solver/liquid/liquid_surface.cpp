#include "solver/liquid/liquid_surface.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/parallel.h"

namespace stoke {

SurfaceKernel surfaceKernel(const GridSpec& g, float radiusCells, float band)
{
    SurfaceKernel k;
    k.radius = radiusCells * g.dx;
    k.kernelRadius = std::max(2.f * g.dx, 2.f * k.radius);
    const int reach = int(std::ceil(radiusCells + band / g.dx));
    k.reachCells = std::max(reach, int(std::ceil(k.kernelRadius / g.dx)));
    return k;
}

void buildLiquidSurface(const GridSpec& g, const LiquidParticles& p, float radiusCells, int smoothing, float band,
                        Array3f* phi)
{
    phi->resize(g.nx, g.ny, g.nz, band);
    const SurfaceKernel sk = surfaceKernel(g, radiusCells, band);
    const float r = sk.radius, kernelR = sk.kernelRadius;
    const int reachK = sk.reachCells;
    // Particles binned by z slab, so that each slab's cells are written by one task (the minimum
    // over particles does not depend on their order).
    std::vector<std::vector<uint32_t>> bins(static_cast<size_t>(g.nz));
    std::vector<uint32_t> perCell(g.cellCount(), 0);
    for (size_t n = 0; n < p.size(); ++n) {
        int c[3];
        p.cellOf(g, n, c);
        bins[size_t(c[2])].push_back(uint32_t(n));
        ++perCell[phi->index(c[0], c[1], c[2])];
    }
    // Zhu and Bridson 2005: phi = |x - xbar| - r, xbar the particles' positions averaged with the
    // kernel (1 - s^2)^3, s = distance / R, R = max(2 dx, 2 r); smoother than the union of the
    // spheres, which stays the value where no particle is within R.
    parallelFor(g.nz, [&](int k) {
        const size_t slab = size_t(g.nx) * size_t(g.ny);
        std::vector<double> sw(slab, 0.0), sx(slab, 0.0), sy(slab, 0.0), sz(slab, 0.0);
        for (int kk = std::max(0, k - reachK); kk <= std::min(g.nz - 1, k + reachK); ++kk)
            for (uint32_t n : bins[size_t(kk)]) {
                const Vec3 x(p.px[n], p.py[n], p.pz[n]);
                const Vec3 q = g.worldToCellIndex(x);
                const int ci = int(std::lround(q.x)), cj = int(std::lround(q.y));
                for (int j = std::max(0, cj - reachK); j <= std::min(g.ny - 1, cj + reachK); ++j)
                    for (int i = std::max(0, ci - reachK); i <= std::min(g.nx - 1, ci + reachK); ++i) {
                        const Vec3 c = g.cellCentreWorld(i, j, k);
                        const float dist = length(c - x);
                        float& v = (*phi)(i, j, k);
                        v = std::min(v, dist - r);
                        const float s2 = dist * dist / (kernelR * kernelR);
                        if (s2 >= 1.f) continue;
                        const double w = double(1.f - s2) * double(1.f - s2) * double(1.f - s2);
                        const size_t at = size_t(i) + size_t(g.nx) * size_t(j);
                        sw[at] += w;
                        sx[at] += w * x.x;
                        sy[at] += w * x.y;
                        sz[at] += w * x.z;
                    }
            }
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t at = size_t(i) + size_t(g.nx) * size_t(j);
                if (!(sw[at] > 0.0)) continue;
                const Vec3 c = g.cellCentreWorld(i, j, k);
                const Vec3 mean(float(sx[at] / sw[at]), float(sy[at] / sw[at]), float(sz[at] / sw[at]));
                (*phi)(i, j, k) = std::min(band, length(c - mean) - r);
            }
    });
    // A cell whose 26 neighbours all hold particles is deep in the liquid: well inside the band.
    Array3f deep = *phi;
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                bool all = true;
                for (int dk = -1; dk <= 1 && all; ++dk)
                    for (int dj = -1; dj <= 1 && all; ++dj)
                        for (int di = -1; di <= 1 && all; ++di) {
                            const int a = i + di, b = j + dj, c = k + dk;
                            if (a < 0 || b < 0 || c < 0 || a >= g.nx || b >= g.ny || c >= g.nz) continue;  // a wall
                            all = perCell[phi->index(a, b, c)] > 0;
                        }
                if (all && perCell[phi->index(i, j, k)] > 0) deep(i, j, k) = -band;
            }
    });
    *phi = deep;
    for (int pass = 0; pass < smoothing; ++pass) {
        const Array3f src = *phi;
        parallelFor(g.nz, [&](int k) {
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const float c = src(i, j, k);
                    if (std::fabs(c) >= band) continue;
                    float sum = 0.f;
                    int count = 0;
                    const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                          {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
                    for (const auto& q : nb) {
                        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= g.nx || q[1] >= g.ny || q[2] >= g.nz) continue;
                        sum += src(q[0], q[1], q[2]);
                        ++count;
                    }
                    (*phi)(i, j, k) = 0.5f * c + 0.5f * sum / float(count);
                }
        });
    }
    for (size_t n = 0; n < phi->size(); ++n) (*phi)[n] = std::clamp((*phi)[n], -band, band);
}

double liquidVolume(const GridSpec& g, const Array3f& phi)
{
    const double cell = double(g.dx) * g.dx * g.dx;
    return deterministicSum(g.nz, [&](int k) {
               double s = 0.0;
               for (int j = 0; j < g.ny; ++j)
                   for (int i = 0; i < g.nx; ++i) s += std::clamp(0.5 - double(phi(i, j, k)) / g.dx, 0.0, 1.0);
               return s;
           }) * cell;
}

}  // namespace stoke
