// The liquid's particles on the device and their bins by cell (kernels/particle_bins.cl). The
// particles are one float buffer of floats() arrays of capacity() floats (px py pz vx vy vz, then
// APIC's nine affine terms) and an id buffer. sort() orders them by cell and, within a cell, by id,
// drops those marked gone and keeps at most a cap per cell; afterwards cellStart() and
// cellCount() give each cell's range, which the transfers and the level set gather from. The
// order is a function of the particles alone, so two runs give the same bytes.
#pragma once

#include <memory>

#include "solver/cl/cl_runtime.h"
#include "solver/core/grid_spec.h"
#include "solver/liquid/liquid_particles.h"

namespace stoke {

class ClLiquidParticles {
public:
    static constexpr uint32_t kGone = 0xFFFFFFFFu;  // a key that sort() drops
    static constexpr size_t kScanBlock = 256;

    ClLiquidParticles(ClRuntime& rt, const GridSpec& grid, bool apic);

    size_t size() const { return mSize; }
    size_t capacity() const { return mCapacity; }
    int floats() const { return mFloats; }
    // The bytes of the per-particle arrays (both float sets, ids, keys, order) at this capacity.
    size_t particleBytes() const
    {
        return mF.bytes() + mF2.bytes() + mId.bytes() + mId2.bytes() + mKey.bytes() + mOrder.bytes();
    }
    ClFloats& data() { return mF; }
    ClBuffer<uint32_t>& ids() { return mId; }
    // Per particle: 0, or kGone once a stage marks it (sort() resets them).
    ClBuffer<uint32_t>& keys() { return mKey; }

    // Room for n particles, the first size() kept; the new slots' keys are 0.
    void reserve(size_t n);
    // Particles [size(), n) were written by a kernel.
    void grow(size_t n) { mSize = n; }

    struct SortResult {
        size_t binned = 0;  // particles not gone
        size_t kept = 0;    // of those, within the cap of their cell
    };
    SortResult sort(uint32_t keepCap);
    const ClBuffer<uint32_t>& cellStart() const { return mKeptStart; }
    const ClBuffer<uint32_t>& cellCount() const { return mKeep; }

    // Exclusive prefix sum of in[0, n) into out (n at most the cell count); returns the total.
    uint32_t scan(const ClBuffer<uint32_t>& in, size_t n, ClBuffer<uint32_t>* out);

    void upload(const LiquidParticles& host);
    // Adds `host`'s particles after the device's (the colliders' emission, made on the host).
    void append(const LiquidParticles& host);
    // Into `host`, in the device's order; the affine arrays are zeros for FLIP, as on the CPU.
    void download(LiquidParticles* host) const;

    // A launch over n items in fixed work-groups of 64, so that PoCL compiles each kernel once
    // whatever the particle count.
    template <typename... Args>
    void launchItems(cl::Kernel& k, size_t n, const Args&... args)
    {
        const size_t g = std::max<size_t>(64, (n + 63) / 64 * 64);
        launchLocal(mRt, k, cl::NDRange(g), cl::NDRange(64), args...);
    }

private:
    ClRuntime& mRt;
    GridSpec mGrid;
    int mFloats;
    size_t mCapacity = 0, mSize = 0;
    std::unique_ptr<ClProgram> mProgram;
    cl::Kernel mCount, mScanBlocks, mScanSums, mScanAdd, mScatter, mSortCells, mGather;
    ClFloats mF, mF2;
    ClBuffer<uint32_t> mId, mId2, mKey, mOrder;
    ClBuffer<uint32_t> mCount_, mStart, mCursor, mKeep, mKeptStart, mBlockSums, mTotal;
};

}  // namespace stoke
