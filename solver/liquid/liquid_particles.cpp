#include "solver/liquid/liquid_particles.h"

#include <type_traits>

#include "solver/core/parallel.h"

namespace stoke {

// Out of place, in parallel: each chunk of kParticleChunk particles counts its survivors, a prefix
// sum over the chunks gives where they go, and each chunk copies its own in order.
void LiquidParticles::removeFlagged(const std::vector<uint8_t>& drop)
{
    const size_t n = size();
    const int chunks = int((n + kParticleChunk - 1) / kParticleChunk);
    std::vector<size_t> at(size_t(chunks) + 1, 0);
    parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
        size_t kept = 0;
        for (size_t m = b; m < e; ++m) kept += drop[m] ? 0 : 1;
        at[b / kParticleChunk + 1] = kept;
    });
    for (size_t c = 0; c < size_t(chunks); ++c) at[c + 1] += at[c];
    const size_t out = at[size_t(chunks)];
    if (out == n) return;
    auto compact = [&](auto& a) {
        std::remove_reference_t<decltype(a)> kept(out);
        parallelForChunks(n, kParticleChunk, [&](size_t b, size_t e) {
            size_t to = at[b / kParticleChunk];
            for (size_t m = b; m < e; ++m)
                if (!drop[m]) kept[to++] = a[m];
        });
        a.swap(kept);
    };
    for (std::vector<float>* a : floatArrays()) compact(*a);
    compact(id);
}

}  // namespace stoke
