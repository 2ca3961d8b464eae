#include "solver/liquid/liquid_surface.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "solver/core/parallel.h"
#include "solver/liquid/particle_bins.h"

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
    ParticleBins bins;
    bins.build(g, p);
    buildLiquidSurface(g, bins, radiusCells, smoothing, band, phi);
}

void buildLiquidSurface(const GridSpec& g, const ParticleBins& bins, float radiusCells, int smoothing, float band,
                        Array3f* phi)
{
    phi->resize(g.nx, g.ny, g.nz, band);
    const SurfaceKernel sk = surfaceKernel(g, radiusCells, band);
    const float r = sk.radius, kernelR = sk.kernelRadius;
    const int reach = sk.reachCells;
    // A cell that holds particles and whose in-domain 26 neighbours all do is deep in the liquid:
    // well inside the band, and it skips the gather.
    auto deep = [&](int i, int j, int k) {
        for (int c = std::max(0, k - 1); c <= std::min(g.nz - 1, k + 1); ++c)
            for (int b = std::max(0, j - 1); b <= std::min(g.ny - 1, j + 1); ++b)
                for (int a = std::max(0, i - 1); a <= std::min(g.nx - 1, i + 1); ++a)
                    if (bins.count[bins.cell(a, b, c)] == 0) return false;
        return true;
    };
    // Zhu and Bridson 2005: phi = |x - xbar| - r, xbar the particles' positions averaged with the
    // kernel (1 - s^2)^3, s = distance / R, R = max(2 dx, 2 r); smoother than the union of the
    // spheres, which stays the value where no particle is within R. Each cell gathers the
    // particles of the cells within reach, a row of cells at a time, in the order the device's
    // surface_gather (kernels/liquid_surface.cl) reads them.
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                float& out = (*phi)(i, j, k);
                if (deep(i, j, k)) {
                    out = -band;
                    continue;
                }
                const Vec3 c = g.cellCentreWorld(i, j, k);
                float v = band;
                double sw = 0.0, sx = 0.0, sy = 0.0, sz = 0.0;
                const int i0 = std::max(0, i - reach), i1 = std::min(g.nx - 1, i + reach);
                for (int ck = std::max(0, k - reach); ck <= std::min(g.nz - 1, k + reach); ++ck)
                    for (int cj = std::max(0, j - reach); cj <= std::min(g.ny - 1, j + reach); ++cj)
                        for (uint32_t q = bins.rowBegin(i0, cj, ck), e = bins.rowEnd(i1, cj, ck); q < e; ++q) {
                            const float dx = c.x - bins.x[q], dy = c.y - bins.y[q], dz = c.z - bins.z[q];
                            const float dist = std::sqrt(dx * dx + dy * dy + dz * dz);
                            v = std::min(v, dist - r);
                            const float s2 = dist * dist / (kernelR * kernelR);
                            if (s2 >= 1.f) continue;
                            const double w = double(1.f - s2) * double(1.f - s2) * double(1.f - s2);
                            sw += w;
                            sx += w * bins.x[q];
                            sy += w * bins.y[q];
                            sz += w * bins.z[q];
                        }
                if (sw > 0.0) {
                    const Vec3 mean(float(sx / sw), float(sy / sw), float(sz / sw));
                    v = std::min(band, length(c - mean) - r);
                }
                out = v;
            }
    });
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
