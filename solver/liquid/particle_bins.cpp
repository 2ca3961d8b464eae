#include "solver/liquid/particle_bins.h"


#include "solver/core/parallel.h"

namespace stoke {

void ParticleBins::build(const GridSpec& g, const LiquidParticles& p)
{
    nx = g.nx;
    ny = g.ny;
    nz = g.nz;
    const size_t cells = g.cellCount(), n = p.size();
    // Each particle's cell in parallel; the count, the prefix sum and the stable scatter are one
    // pass each over the particles or the cells, serial so their order is fixed.
    std::vector<uint32_t> key(n);
    parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
        for (size_t m = b; m < e; ++m) {
            int at[3];
            p.cellOf(g, m, at);
            key[m] = uint32_t(cell(at[0], at[1], at[2]));
        }
    });
    count.assign(cells, 0);
    for (uint32_t k : key) ++count[k];
    start.resize(cells);
    uint32_t sum = 0;
    for (size_t c = 0; c < cells; ++c) {
        start[c] = sum;
        sum += count[c];
    }
    order.resize(n);
    std::vector<uint32_t> cursor = start;
    for (size_t m = 0; m < n; ++m) order[cursor[key[m]]++] = uint32_t(m);
    x.resize(n);
    y.resize(n);
    z.resize(n);
    parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
        for (size_t m = b; m < e; ++m) {
            x[m] = p.px[order[m]];
            y[m] = p.py[order[m]];
            z[m] = p.pz[order[m]];
        }
    });
}

}  // namespace stoke
