#include "solver/liquid/liquid_seeding.h"

#include <algorithm>
#include <cmath>

namespace stoke {
namespace {

bool inside(const std::vector<Shape>& shapes, const Vec3& p)
{
    for (const Shape& s : shapes)
        if (s.signedDistance(p) < 0.f) return true;
    return false;
}

}  // namespace

void liquidSourceCells(const GridSpec& g, const Shape& shape, int lo[3], int hi[3])
{
    Vec3 bmin, bmax;
    shape.bounds(&bmin, &bmax);
    const Vec3 a = g.worldToCellIndex(bmin), b = g.worldToCellIndex(bmax);
    for (int d = 0; d < 3; ++d) {
        lo[d] = std::max(0, int(std::floor(a[d])));
        hi[d] = std::min(g.count(d) - 1, int(std::ceil(b[d])));
    }
}

uint32_t seedLiquidRegions(const Scene& scene, const FlagGrid& flags, LiquidParticles* particles)
{
    // Stratified seeding: n^3 sub-cells of each liquid cell (n^3 the nearest cube to
    // particles_per_cell, the rest at random), jittered within their sub-cell; only points inside
    // a region and outside solids are kept, so the liquid's edge follows the shapes.
    const GridSpec& g = scene.grid;
    const int ppc = scene.liquid.particlesPerCell;
    const int side = std::max(1, int(std::floor(std::cbrt(double(ppc)) + 1e-9)));
    const uint32_t seed = scene.liquid.seed;
    uint32_t nextId = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                if (isSolid(flags(i, j, k))) continue;
                const uint32_t cell = uint32_t(flags.index(i, j, k));
                for (int m = 0; m < ppc; ++m) {
                    float f[3];
                    for (int a = 0; a < 3; ++a) {
                        const float r = liquidUniform(cell, uint32_t(m * 3 + a), seed);
                        if (m < side * side * side) {
                            const int sub = a == 0 ? m % side : (a == 1 ? (m / side) % side : m / (side * side));
                            f[a] = (float(sub) + r) / float(side);
                        } else {
                            f[a] = r;
                        }
                    }
                    const Vec3 p = g.origin + Vec3(float(i) + f[0], float(j) + f[1], float(k) + f[2]) * g.dx;
                    if (!inside(scene.liquid.regions, p)) continue;
                    particles->push(p.x, p.y, p.z, 0.f, 0.f, 0.f, nextId++);
                }
            }
    return nextId;
}

}  // namespace stoke
