// In-place sweeps over z-slabs through a ring of result slabs: a sweep whose slab k reads its
// sources from slabs k - reach .. k + reach cannot write its result over its source until no slab
// that reads it remains to be swept. Slabs are swept in waves of `batch` (in parallel) into ring
// slot k mod slots, and each is committed (copied back over its source) in the first wave that
// starts past k + reach, in parallel with that wave's sweeps. With slots = 2 batch + reach a slot
// is committed before the ring comes round to it again (and nz slots never repeat one). The
// semi-Lagrangian advection in place (advection.cpp) and the up-res sweeps (wavelet_turbulence.cpp)
// run this way, so an in-place sweep costs a ring of a few slabs instead of a copy of the field.
#pragma once

#include <algorithm>

#include "solver/core/parallel.h"

namespace stoke {

// The ring's slabs for a field of nz slabs: never more than nz (k mod nz never repeats).
constexpr int ringSlots(int nz, int reach, int batch) { return std::min(nz, 2 * batch + reach); }

// sweep(k, slot) writes slab k's results into ring slot `slot`; commit(k, slot) copies them back.
// Both run for every k in [0, nz), each commit after every sweep within `reach` of k.
template <typename Sweep, typename Commit>
void ringSweep(int nz, int reach, int batch, const Sweep& sweep, const Commit& commit)
{
    const int slots = ringSlots(nz, reach, batch);
    int a = 0, done = 0;  // slabs swept, slabs committed
    while (done < nz) {
        const int aNew = std::min(nz, a + batch);
        const int doneNew = a == nz ? nz : std::max(done, a - reach);
        const int sweeps = aNew - a;
        parallelFor(sweeps + doneNew - done, [&](int t) {
            if (t < sweeps) {
                sweep(a + t, (a + t) % slots);
            } else {
                const int k = done + t - sweeps;
                commit(k, k % slots);
            }
        });
        a = aNew;
        done = doneNew;
    }
}

}  // namespace stoke
