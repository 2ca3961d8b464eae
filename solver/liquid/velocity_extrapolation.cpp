#include "solver/liquid/velocity_extrapolation.h"

#include <vector>

#include "solver/core/parallel.h"

namespace stoke {

void extrapolateVelocity(const FlagGrid& flags, int layers, MacVelocity* vel)
{
    const int n[3] = {flags.nx(), flags.ny(), flags.nz()};
    auto liquid = [&](int i, int j, int k) {
        if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
        const uint8_t f = flags(i, j, k);
        return isFluid(f) && !isSolid(f);
    };
    for (int axis = 0; axis < 3; ++axis) {
        Array3f& c = vel->component(axis);
        const int cx = c.nx(), cy = c.ny(), cz = c.nz();
        std::vector<uint8_t> known(c.size(), 0), next;
        parallelFor(cz, [&](int k) {
            for (int j = 0; j < cy; ++j)
                for (int i = 0; i < cx; ++i) {
                    int lo[3] = {i, j, k};
                    lo[axis] -= 1;
                    known[c.index(i, j, k)] = uint8_t(liquid(i, j, k) || liquid(lo[0], lo[1], lo[2]));
                }
        });
        // Each layer reads the previous layer's values and marks only: the same bytes on any threads.
        for (int layer = 0; layer < layers; ++layer) {
            next = known;
            Array3f before = c;
            parallelFor(cz, [&](int k) {
                for (int j = 0; j < cy; ++j)
                    for (int i = 0; i < cx; ++i) {
                        const size_t at = c.index(i, j, k);
                        if (known[at]) continue;
                        float sum = 0.f;
                        int count = 0;
                        const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k},
                                              {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
                        for (const auto& q : nb) {
                            if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= cx || q[1] >= cy || q[2] >= cz) continue;
                            const size_t m = c.index(q[0], q[1], q[2]);
                            if (!known[m]) continue;
                            sum += before[m];
                            ++count;
                        }
                        if (count == 0) continue;
                        c[at] = sum / float(count);
                        next[at] = 1;
                    }
            });
            known.swap(next);
        }
    }
}

}  // namespace stoke
