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

// The waves of two passes over z-slabs, the second of slab k once the first has passed k + reach:
// each wave runs first() on the next `batch` slabs [a, a + batch) and, beside it (in parallel),
// second() on the slabs below a - reach not yet done, so that no second() reads a slab a running
// first() still writes, and no first() still to run reads a slab (from a - reach up) that a
// second() changes. Every slab gets first() and then second(); MacCormack's forward and backward
// sweeps in place (advection.cpp, wavelet_sweep.cpp) and ringSweep's sweep and commit run so.
template <typename First, typename Second>
void pipelinedSweep(int nz, int reach, int batch, const First& first, const Second& second)
{
    int a = 0, b = 0;  // slabs through first(), through second()
    while (b < nz) {
        const int aNew = std::min(nz, a + batch);
        const int bNew = a == nz ? nz : std::max(b, a - reach);
        const int firsts = aNew - a;
        parallelFor(firsts + bNew - b, [&](int t) {
            if (t < firsts)
                first(a + t);
            else
                second(b + t - firsts);
        });
        a = aNew;
        b = bNew;
    }
}

// sweep(k, slot) writes slab k's results into ring slot `slot`; commit(k, slot) copies them back.
// Both run for every k in [0, nz), each commit after every sweep within `reach` of k.
template <typename Sweep, typename Commit>
void ringSweep(int nz, int reach, int batch, const Sweep& sweep, const Commit& commit)
{
    const int slots = ringSlots(nz, reach, batch);
    pipelinedSweep(
        nz, reach, batch, [&](int k) { sweep(k, k % slots); }, [&](int k) { commit(k, k % slots); });
}

}  // namespace stoke
