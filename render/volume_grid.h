// One frame's volume as the renderer sees it: the VDB grids that play the density, temperature
// and flame roles (render block `grids` maps roles to names), read through OpenVDB and copied into
// sparse 8^3 voxel blocks that hold the renderer's per-voxel channels, plus empty-space skipping
// with OpenVDB's VolumeRayIntersector over the blocks' topology (Museth, "VDB", ACM TOG 32(3), 2013).
// Index space is that of the density grid: voxel centres sit at integer coordinates. OpenVDB
// headers stay in volume_grid.cpp.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/render_settings.h"
#include "solver/core/vec3.h"

namespace stoke {

// Sparse 8^3 blocks of `channels` floats per voxel, addressed through a dense table of blocks over
// the bounding box of the occupied ones. Voxels outside every block read `outside`.
struct VoxelBlocks {
    static constexpr int kLog2Dim = 3, kDim = 8, kVoxels = 512;

    int channels = 0;
    std::array<int, 3> blockMin{0, 0, 0};    // block coordinates (voxel index >> 3) of the table's corner
    std::array<int, 3> blockDims{0, 0, 0};   // table size in blocks
    std::vector<int32_t> table;              // block number, or -1 for none
    std::vector<std::array<int, 3>> origins; // voxel index of each block's minimum corner
    std::vector<float> pool;                 // blocks x 512 voxels x channels, x fastest in a block
    std::vector<float> outside;              // the channels' values outside every block

    int blockCount() const { return int(origins.size()); }
    float* blockData(int b) { return pool.data() + size_t(b) * kVoxels * size_t(channels); }
    const float* blockData(int b) const { return pool.data() + size_t(b) * kVoxels * size_t(channels); }
    static int voxelOffset(int i, int j, int k) { return (i & 7) + 8 * (j & 7) + 64 * (k & 7); }

    // Block number holding voxel (i, j, k), or -1.
    int blockAt(int i, int j, int k) const
    {
        const int bx = (i >> kLog2Dim) - blockMin[0], by = (j >> kLog2Dim) - blockMin[1],
                  bz = (k >> kLog2Dim) - blockMin[2];
        if (unsigned(bx) >= unsigned(blockDims[0]) || unsigned(by) >= unsigned(blockDims[1]) ||
            unsigned(bz) >= unsigned(blockDims[2]))
            return -1;
        return table[size_t(bx) + size_t(blockDims[0]) * (size_t(by) + size_t(blockDims[1]) * size_t(bz))];
    }
    // The channels of voxel (i, j, k).
    const float* voxel(int i, int j, int k) const
    {
        const int b = blockAt(i, j, k);
        return b < 0 ? outside.data() : blockData(b) + size_t(voxelOffset(i, j, k)) * size_t(channels);
    }

    // Trilinear interpolation of all channels at index-space point p (voxel centres at integers).
    void sample(const Vec3& p, float* out) const
    {
        const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
        const int i = int(fx), j = int(fy), k = int(fz);
        const float tx = p.x - fx, ty = p.y - fy, tz = p.z - fz;
        const float w[8] = {(1 - tx) * (1 - ty) * (1 - tz), tx * (1 - ty) * (1 - tz), (1 - tx) * ty * (1 - tz),
                            tx * ty * (1 - tz),             (1 - tx) * (1 - ty) * tz, tx * (1 - ty) * tz,
                            (1 - tx) * ty * tz,             tx * ty * tz};
        const int c = channels;
        const float* corner[8];
        if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
            // All eight corners in one block (7 samples in 8 per axis): one table lookup.
            const int b = blockAt(i, j, k);
            if (b < 0) {
                for (int n = 0; n < c; ++n) out[n] = outside[size_t(n)];
                return;
            }
            const float* base = blockData(b) + size_t(voxelOffset(i, j, k)) * size_t(c);
            const int sy = 8 * c, sz = 64 * c;
            corner[0] = base;
            corner[1] = base + c;
            corner[2] = base + sy;
            corner[3] = base + sy + c;
            corner[4] = base + sz;
            corner[5] = base + sz + c;
            corner[6] = base + sz + sy;
            corner[7] = base + sz + sy + c;
        } else {
            for (int n = 0; n < 8; ++n) corner[n] = voxel(i + (n & 1), j + ((n >> 1) & 1), k + (n >> 2));
        }
        for (int n = 0; n < c; ++n) out[n] = 0.f;
        for (int q = 0; q < 8; ++q) {
            const float* v = corner[q];
            const float wq = w[q];
            for (int n = 0; n < c; ++n) out[n] += wq * v[n];
        }
    }
    // Trilinear interpolation of one channel.
    float sample1(const Vec3& p, int ch) const
    {
        const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
        const int i = int(fx), j = int(fy), k = int(fz);
        const float tx = p.x - fx, ty = p.y - fy, tz = p.z - fz;
        auto at = [&](int a, int b, int c) { return voxel(a, b, c)[ch]; };
        const float c00 = at(i, j, k) * (1 - tx) + at(i + 1, j, k) * tx;
        const float c10 = at(i, j + 1, k) * (1 - tx) + at(i + 1, j + 1, k) * tx;
        const float c01 = at(i, j, k + 1) * (1 - tx) + at(i + 1, j, k + 1) * tx;
        const float c11 = at(i, j + 1, k + 1) * (1 - tx) + at(i + 1, j + 1, k + 1) * tx;
        return (c00 * (1 - ty) + c10 * ty) * (1 - tz) + (c01 * (1 - ty) + c11 * ty) * tz;
    }
};

// A voxel's values of the three roles (a role not read holds 0).
struct RoleValues {
    float density = 0.f, temperature = 0.f, flame = 0.f;
    Vec3 velocity;  // index units (voxels) per second; read only for motion blur
};

class VolumeGrid {
public:
    struct Request {
        GridNames names;
        bool temperature = false;          // read the temperature role (fails if it is missing)
        bool flame = false;                // read the flame role (fails if it is missing)
        bool temperatureTopology = false;  // the temperature grid's active voxels can glow
        // Motion blur: read the velocity role (fails if it is missing) and widen the blocks by the
        // farthest any voxel moves in this many seconds, so that the displaced lookups find it.
        double halfShutterSeconds = 0.0;
    };

    // Opens `path` and reads the role grids. Throws IoError naming the file, and the grid and its
    // role where one is missing or unusable.
    VolumeGrid(const std::string& path, const Request& request);
    ~VolumeGrid();
    VolumeGrid(const VolumeGrid&) = delete;
    VolumeGrid& operator=(const VolumeGrid&) = delete;

    const std::string& path() const { return mPath; }
    // No active voxel in any grid that was read.
    bool empty() const;
    double voxelSize() const { return mVoxelSize; }
    Vec3 indexToWorld(const Vec3& p) const;
    Vec3 worldToIndex(const Vec3& p) const;
    // The linear part of worldToIndex (directions; not normalised).
    Vec3 worldToIndexDirection(const Vec3& d) const;
    Vec3 indexToWorldDirection(const Vec3& d) const;
    // World-space box around the active voxels (voxel cells, not centres); false when empty.
    bool worldBounds(Vec3* lo, Vec3* hi) const;
    // Whether the velocity role was read (motion blur).
    bool hasVelocity() const;
    // The blocks' dilation around the active voxels, in voxels (1, more under motion blur).
    int dilation() const { return mDilation; }
    // File-level metadata as text.
    const std::map<std::string, std::string>& metadata() const { return mMetadata; }

    // Blocks over the active voxels of the grids read (density and flame, temperature too with
    // temperatureTopology), dilated by one voxel so that every trilinear sample with a non-zero
    // corner finds all eight corners inside. fill(values, out) writes a voxel's channels; it runs
    // in parallel, once per voxel, in no particular order.
    using FillFunction = std::function<void(const RoleValues& values, float* channels)>;
    VoxelBlocks buildBlocks(int channels, const std::vector<float>& outside, const FillFunction& fill) const;

    // Empty-space skipping: the spans of a ray (index space, unit direction) that cross occupied
    // 8^3 blocks, in order. One per thread (copies are cheap and share the topology).
    class SpanMarcher {
    public:
        SpanMarcher(const SpanMarcher& other);
        ~SpanMarcher();
        // Starts a ray; false when it misses every block.
        bool start(const Vec3& originIndex, const Vec3& unitDirIndex);
        // The next span [t0, t1] in index units along the ray; false when there is none.
        bool next(double* t0, double* t1);

    private:
        friend class VolumeGrid;
        struct Impl;
        explicit SpanMarcher(std::unique_ptr<Impl> impl);
        std::unique_ptr<Impl> mImpl;
    };
    SpanMarcher spanMarcher() const;

    // The farthest a lookup is displaced under motion blur, in voxels.
    static constexpr int kMaxBlurVoxels = 16;

private:
    void readVelocity(double halfShutterSeconds);

    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::string mPath;
    double mVoxelSize = 0.0;
    int mDilation = 1;
    double mIndexToWorld[3][4] = {};  // world = A index + b
    double mWorldToIndex[3][4] = {};
    std::map<std::string, std::string> mMetadata;
};

}  // namespace stoke
