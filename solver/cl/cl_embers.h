// Ember particles on the device (kernels/embers.cl): the emission, advance and compaction of
// solver/sim/embers.cpp on structure-of-arrays device buffers, so the burned field, temperature
// and velocity never leave the device. Per substep only two counts come back (the particles
// emitted and the survivors); the arrays are read into a host EmberSystem when asked (per frame).
#pragma once

#include <memory>

#include "solver/cl/cl_grid.h"
#include "solver/cl/cl_runtime.h"
#include "solver/sim/embers.h"

namespace stoke {

class ClEmbers {
public:
    ClEmbers(ClRuntime& rt, const GridSpec& grid, const EmberSettings& settings);

    // EmberSystem::emit and ::advance on the device, with the same particles (counts, ids) and
    // positions within a few ulp of the host's (cbrt, sin and cos are the device's).
    void emit(const ClFloats& burned, const ClFloats& temperatureK, const ClMac& vel, uint64_t stepIndex);
    void advance(const ClMac& vel, float ambientK, const Vec3& up, float dt);

    size_t size() const { return mSize; }
    uint64_t droppedCount() const { return mDropped; }
    // The particles into `host` (its arrays, next id); upload() the reverse (restore).
    void download(EmberSystem* host) const;
    void upload(const EmberSystem& host);

private:
    struct Arrays {
        ClFloats f[9];  // px py pz vx vy vz temperatureK age lifetime
        ClBuffer<uint32_t> id;
    };
    void reserve(size_t n);           // capacity for n particles, keeping the first mSize
    void bind(cl::Kernel& k, int first, Arrays& a);
    uint64_t readTotal();

    ClRuntime& mRt;
    GridSpec mGrid;
    EmberSettings mSettings;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mCount, mPrefix, mEmit, mAdvance, mCompact;
    Arrays mA, mB;                    // the particles and the compaction target
    size_t mCapacity = 0, mSize = 0;
    ClBuffer<cl_ulong> mSliceCount, mSliceOffset, mChunkCount, mChunkOffset, mTotal;
    ClBytes mAlive;
    ClBytes mConstants;  // the substep's StokeEmberSubstep
    uint32_t mNextId = 0;
    uint64_t mDropped = 0;
};

}  // namespace stoke
