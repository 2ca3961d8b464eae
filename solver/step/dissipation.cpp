#include "solver/step/dissipation.h"

#include "solver/core/parallel.h"

namespace stoke {

void dissipate(const GridSpec& g, const FlagGrid& flags, float keepDensity, float keepHeat, float ambient,
               Array3f* density, Array3f* temperature, Array3f* fuel, Array3f* flame)
{
    Array3f& d = *density;
    Array3f& t = *temperature;
    const bool fire = fuel && flame;
    parallelFor(g.nz, [&](int k) {
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const size_t n = d.index(i, j, k);
                const bool solid = isSolid(flags[n]);
                d[n] = solid ? 0.f : d[n] * keepDensity;
                t[n] = solid ? ambient : ambient + (t[n] - ambient) * keepHeat;
                if (fire && solid) (*fuel)[n] = (*flame)[n] = 0.f;
            }
    });
}

}  // namespace stoke
