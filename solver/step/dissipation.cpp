#include "solver/step/dissipation.h"

#include "solver/core/parallel.h"

namespace stoke {

void dissipateSpan(size_t count, const uint8_t* flags, float keepDensity, float keepHeat, float ambient,
                   float* d, float* t, float* fuel, float* flame)
{
    const bool fire = fuel && flame;
    for (size_t n = 0; n < count; ++n) {
        const bool solid = flags && isSolid(flags[n]);
        d[n] = solid ? 0.f : d[n] * keepDensity;
        t[n] = solid ? ambient : ambient + (t[n] - ambient) * keepHeat;
        if (fire && solid) fuel[n] = flame[n] = 0.f;
    }
}

void dissipate(const GridSpec& g, const FlagGrid& flags, float keepDensity, float keepHeat, float ambient,
               Array3f* density, Array3f* temperature, Array3f* fuel, Array3f* flame)
{
    const size_t slab = size_t(g.nx) * size_t(g.ny);
    const bool fire = fuel && flame;
    parallelFor(g.nz, [&](int k) {
        const size_t o = slab * size_t(k);
        dissipateSpan(slab, flags.size() ? flags.data() + o : nullptr, keepDensity, keepHeat, ambient,
                      density->data() + o, temperature->data() + o, fire ? fuel->data() + o : nullptr,
                      fire ? flame->data() + o : nullptr);
    });
}

}  // namespace stoke
