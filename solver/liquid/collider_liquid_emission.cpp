#include "solver/liquid/collider_liquid_emission.h"

#include <algorithm>
#include <cmath>

#include "solver/core/parallel.h"
#include "solver/liquid/liquid_seeding.h"

namespace stoke {
namespace {

// The salt of the emitter of collider c (distinct from the sources' and the reseeding's).
uint32_t emitterSalt(size_t c) { return uint32_t(0x9E3779B9u ^ uint32_t(c * 2654435761u)); }

// The particles `emit` has poured by time t (s) in all.
uint64_t colliderLiquidEmitted(const Scene& scene, const ColliderLiquidEmit& emit, double t)
{
    const double fps = scene.time.fps;
    const double begin = double(emit.startFrame - 1) / fps, end = double(emit.endFrame) / fps;
    const double elapsed = std::clamp(t, begin, end) - begin;
    return uint64_t(std::floor(double(emit.rate) * elapsed / liquidNominalVolumePerParticle(scene)));
}

}  // namespace

size_t emitColliderLiquid(const Scene& scene, const std::vector<std::unique_ptr<Collider>>& colliders,
                          const FlagGrid& flags, int frame, double timeEnd, float dt, uint32_t* nextId,
                          LiquidParticles* out)
{
    const GridSpec& g = scene.grid;
    size_t added = 0;
    for (size_t c = 0; c < colliders.size() && c < scene.colliders.size(); ++c) {
        const std::optional<ColliderEmit>& emit = scene.colliders[c].emit;
        if (!emit || !emit->liquid) continue;
        const ColliderLiquidEmit& e = *emit->liquid;
        if (frame < e.startFrame || frame > e.endFrame) continue;
        const uint64_t first = colliderLiquidEmitted(scene, e, timeEnd - double(dt));
        const uint64_t last = colliderLiquidEmitted(scene, e, timeEnd);
        if (last <= first) continue;
        const Collider& col = *colliders[c];
        int lo[3], hi[3];
        if (!colliderEmissionBox(g, col, lo, hi)) continue;
        // The shell's cells in index order: per slab in parallel, then joined in slab order.
        std::vector<std::vector<uint32_t>> slabs(size_t(hi[2] - lo[2] + 1));
        parallelFor(hi[2] - lo[2] + 1, [&](int kk) {
            const int k = lo[2] + kk;
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const size_t cell = flags.index(i, j, k);
                    if (isSolid(flags[cell])) continue;
                    const float d = col.signedDistance(g.cellCentreWorld(i, j, k));
                    if (d > 0.f && d <= g.dx) slabs[size_t(kk)].push_back(uint32_t(cell));
                }
        });
        std::vector<uint32_t> shell;
        for (const auto& s : slabs) shell.insert(shell.end(), s.begin(), s.end());
        if (shell.empty()) continue;
        // Particle m of the emitter's sequence: a cell of the shell and a point in it from m alone.
        const uint32_t salt = emitterSalt(c), seed = scene.liquid.seed + 2;
        const size_t n0 = out->size(), count = size_t(last - first);
        out->resize(n0 + count);
        parallelForChunks(count, kParticleChunk, [&](size_t b, size_t end) {
            for (size_t q = b; q < end; ++q) {
                const uint32_t m = uint32_t(first + q);
                const size_t pick =
                    std::min(shell.size() - 1, size_t(liquidUniform(m, salt, seed) * float(shell.size())));
                const uint32_t cell = shell[pick];
                const int i = int(cell % uint32_t(g.nx)), j = int(cell / uint32_t(g.nx) % uint32_t(g.ny)),
                          k = int(cell / (uint32_t(g.nx) * uint32_t(g.ny)));
                Vec3 x = g.origin + Vec3(float(i) + liquidUniform(m, salt + 1, seed),
                                         float(j) + liquidUniform(m, salt + 2, seed),
                                         float(k) + liquidUniform(m, salt + 3, seed)) *
                                        g.dx;
                if (col.signedDistance(x) <= 0.f) x = g.cellCentreWorld(i, j, k);  // the jitter fell inside
                out->set(n0 + q, x, col.velocityAt(x) + e.velocity, *nextId + uint32_t(added + q));
            }
        });
        added += count;
    }
    *nextId += uint32_t(added);
    return added;
}

}  // namespace stoke
