// Device scratch fields one solver's stages borrow in turn. A stage's temporaries are dead once it
// returns (the step drains the queue between stages, solver/sim/stage.h), so advection's backtrace
// fields, the forces' vorticity and the projection's CG vectors can be the same memory: the
// CPU's vorticity stage borrows the velocity copy the same way. A slot is made on first use; on a
// CPU device its pages become resident only where a kernel writes them.
#pragma once

#include <vector>

#include "solver/cl/cl_runtime.h"

namespace stoke {

class ClScratch {
public:
    // Slots of `floats` floats each.
    ClScratch(ClRuntime& rt, size_t floats) : mRt(rt), mFloats(floats) {}

    // Slot `i` seen as `count` floats (count <= floats()): a handle on the same memory, so every
    // borrower of slot i shares it.
    ClFloats slot(size_t i, size_t count)
    {
        if (i >= mSlots.size()) mSlots.resize(i + 1);
        if (mSlots[i].count() == 0) mSlots[i] = ClFloats(mRt, mFloats);
        return mSlots[i].view(count);
    }
    size_t floats() const { return mFloats; }

private:
    ClRuntime& mRt;
    size_t mFloats;
    std::vector<ClFloats> mSlots;
};

}  // namespace stoke
