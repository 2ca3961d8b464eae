#include "solver/liquid/velocity_extrapolation.h"

#include <vector>

#include "solver/core/parallel.h"

namespace stoke {
namespace {

// known[]: 0 unknown, 1 known before this layer, 2 filled by this layer (read as unknown until the
// layer ends). A row of faces (j, k) can gain values only if it or one of its four neighbour rows
// holds a known face, so rows far from the liquid are skipped whole.
constexpr uint8_t kKnown = 1, kFilled = 2;

}  // namespace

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
        const size_t sy = size_t(cx), sz = size_t(cx) * size_t(cy);
        std::vector<uint8_t> known(c.size(), 0), rowHas(size_t(cy) * size_t(cz), 0);
        parallelFor(cz, [&](int k) {
            for (int j = 0; j < cy; ++j) {
                uint8_t any = 0;
                for (int i = 0; i < cx; ++i) {
                    int lo[3] = {i, j, k};
                    lo[axis] -= 1;
                    const uint8_t v = uint8_t(liquid(i, j, k) || liquid(lo[0], lo[1], lo[2]));
                    known[c.index(i, j, k)] = v;
                    any |= v;
                }
                rowHas[size_t(j) + size_t(cy) * size_t(k)] = any;
            }
        });
        auto rowNear = [&](int j, int k) {
            auto has = [&](int b, int d) {
                return b >= 0 && d >= 0 && b < cy && d < cz && rowHas[size_t(b) + size_t(cy) * size_t(d)];
            };
            return has(j, k) || has(j - 1, k) || has(j + 1, k) || has(j, k - 1) || has(j, k + 1);
        };
        // Each layer reads only the faces known before it (the filled ones are marked apart until
        // it ends), each face's average over its neighbours in a fixed order: the same bytes for
        // any thread count.
        for (int layer = 0; layer < layers; ++layer) {
            std::vector<uint8_t> near(rowHas.size(), 0);
            parallelFor(cz, [&](int k) {
                for (int j = 0; j < cy; ++j) near[size_t(j) + size_t(cy) * size_t(k)] = uint8_t(rowNear(j, k));
            });
            parallelFor(cz, [&](int k) {
                for (int j = 0; j < cy; ++j) {
                    if (!near[size_t(j) + size_t(cy) * size_t(k)]) continue;
                    for (int i = 0; i < cx; ++i) {
                        const size_t at = c.index(i, j, k);
                        if (known[at]) continue;
                        float sum = 0.f;
                        int count = 0;
                        auto add = [&](bool inside, size_t m) {
                            if (inside && known[m] == kKnown) {
                                sum += c[m];
                                ++count;
                            }
                        };
                        add(i > 0, at - 1);
                        add(i + 1 < cx, at + 1);
                        add(j > 0, at - sy);
                        add(j + 1 < cy, at + sy);
                        add(k > 0, at - sz);
                        add(k + 1 < cz, at + sz);
                        if (count == 0) continue;
                        c[at] = sum / float(count);
                        known[at] = kFilled;
                    }
                }
            });
            parallelFor(cz, [&](int k) {
                for (int j = 0; j < cy; ++j) {
                    const size_t row = size_t(j) + size_t(cy) * size_t(k);
                    if (!near[row]) continue;
                    uint8_t any = 0;
                    for (int i = 0; i < cx; ++i) {
                        uint8_t& v = known[c.index(i, j, k)];
                        if (v == kFilled) v = kKnown;
                        any |= v;
                    }
                    rowHas[row] = any;
                }
            });
        }
    }
}

}  // namespace stoke
