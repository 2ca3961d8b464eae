// Reading a frame's role grids with OpenVDB and building the renderer's voxel blocks (see
// volume_grid.h). Grids whose transform differs from the density grid's are resampled onto it with
// OpenVDB's tools::resampleToMatch (trilinear), so caches whose grids sit at other resolutions
// still render. The topology that drives the blocks and the empty-space skipping is the union of
// the role grids' active voxels and tiles, dilated by one voxel (faces, edges and corners).
#include "render/volume_grid.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <mutex>
#include <new>
#include <sstream>

#include <fstream>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/RayIntersector.h>

#include "solver/core/errors.h"
#include "solver/core/parallel.h"
#include "solver/io/openvdb_init.h"
#include "solver/io/vdb_structure.h"
#include "solver/io/vdb_up_axis.h"

namespace stoke {

namespace {

using Intersector = openvdb::tools::VolumeRayIntersector<openvdb::BoolGrid, /*NodeLevel=*/0>;

std::string roleKey(const char* role) { return std::string("grids.") + role; }

}  // namespace

struct VolumeGrid::Impl {
    openvdb::FloatGrid::Ptr density, temperature, flame;
    openvdb::Vec3SGrid::Ptr velocity;           // in the density grid's index space, voxels per second
    openvdb::BoolGrid::Ptr topology;
    std::unique_ptr<Intersector> intersector;  // null when the topology is empty
    openvdb::CoordBBox activeBox;               // union of the role grids' active voxels
};

struct VolumeGrid::SpanMarcher::Impl {
    std::unique_ptr<Intersector> intersector;
};

VolumeGrid::SpanMarcher::SpanMarcher(std::unique_ptr<Impl> impl) : mImpl(std::move(impl)) {}
VolumeGrid::SpanMarcher::~SpanMarcher() = default;
VolumeGrid::SpanMarcher::SpanMarcher(const SpanMarcher& other) : mImpl(std::make_unique<Impl>())
{
    if (other.mImpl->intersector) mImpl->intersector = std::make_unique<Intersector>(*other.mImpl->intersector);
}

bool VolumeGrid::SpanMarcher::start(const Vec3& o, const Vec3& d)
{
    if (!mImpl->intersector) return false;
    const openvdb::math::Ray<double> ray(openvdb::Vec3d(o.x, o.y, o.z), openvdb::Vec3d(d.x, d.y, d.z), 0.0,
                                         std::numeric_limits<double>::max());
    return mImpl->intersector->setIndexRay(ray);
}

bool VolumeGrid::SpanMarcher::next(double* t0, double* t1)
{
    return mImpl->intersector && mImpl->intersector->march(*t0, *t1);
}

VolumeGrid::SpanMarcher VolumeGrid::spanMarcher() const
{
    auto impl = std::make_unique<SpanMarcher::Impl>();
    if (mImpl->intersector) impl->intersector = std::make_unique<Intersector>(*mImpl->intersector);
    return SpanMarcher(std::move(impl));
}

VolumeGrid::~VolumeGrid() = default;

VolumeGrid::VolumeGrid(const std::string& path, const Request& request) : mImpl(std::make_unique<Impl>()), mPath(path)
{
    initializeOpenVdb();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError(path + ": no such VDB file");
    checkVdbStructure(path);
    openvdb::io::File file(path);
    try {
        file.open(/*delayLoad=*/false);
        openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) mMetadata[it->first] = it->second->str();
    } catch (const std::exception& e) {
        throw IoError(path + ": could not read as an OpenVDB file (" + printableMessage(e.what()) + ")");
    }

    std::string available;
    try {
        for (auto it = file.beginName(); it != file.endName(); ++it)
            available += (available.empty() ? "" : ", ") + it.gridName();
    } catch (const std::exception&) {
    }
    auto readBase = [&](const char* role, const std::string& name) {
        if (!file.hasGrid(name))
            throw IoError(path + ": no grid named '" + name + "' for the " + role + " role (render block " +
                          roleKey(role) + "); the file has: " + (available.empty() ? "no grids" : available));
        openvdb::GridBase::Ptr base;
        try {
            base = file.readGrid(name);
        } catch (const std::bad_alloc&) {
            // OpenVDB allocates a compressed block's stored size before reading it.
            throw IoError(path + ": damaged VDB file: grid '" + name +
                          "' stores a block larger than this machine's memory");
        } catch (const std::exception& e) {
            throw IoError(path + ": could not read grid '" + name + "' (" + printableMessage(e.what()) +
                          "); the file may be truncated");
        }
        if (!base->transform().isLinear() || !base->hasUniformVoxels())
            throw IoError(path + ": grid '" + name + "' has a non-linear or non-uniform transform; the renderer "
                                 "needs cubic voxels");
        return base;
    };
    auto readRole = [&](const char* role, const std::string& name) {
        const openvdb::GridBase::Ptr base = readBase(role, name);
        openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!grid)
            throw IoError(path + ": grid '" + name + "' holds " + base->valueType() + " values; the " + role +
                          " role needs a float grid");
        return grid;
    };
    mImpl->density = readRole("density", request.names.density);
    if (request.temperature) mImpl->temperature = readRole("temperature", request.names.temperature);
    if (request.flame) mImpl->flame = readRole("flame", request.names.flame);
    if (request.halfShutterSeconds > 0.0) {
        const openvdb::GridBase::Ptr base = readBase("velocity", request.names.velocity);
        mImpl->velocity = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
        if (!mImpl->velocity)
            throw IoError(path + ": grid '" + request.names.velocity + "' holds " + base->valueType() +
                          " values; the velocity role (motion blur) needs a vec3s grid");
    }
    file.close();

    // The density grid's index space is the renderer's; other grids are resampled onto it.
    const openvdb::math::Transform& xform = mImpl->density->transform();
    for (openvdb::FloatGrid::Ptr* g : {&mImpl->temperature, &mImpl->flame}) {
        if (!*g || (*g)->transform() == xform) continue;
        openvdb::FloatGrid::Ptr out = openvdb::FloatGrid::create((*g)->background());
        out->setTransform(xform.copy());
        out->setName((*g)->getName());
        openvdb::tools::resampleToMatch<openvdb::tools::BoxSampler>(**g, *out);
        *g = out;
    }

    // In the solver's Y-up world, whichever way the cache was written (solver/io/vdb_up_axis.h).
    const openvdb::Mat4d m = solverIndexToWorld(*mImpl->density);
    const openvdb::Mat4d inv = m.inverse();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            mIndexToWorld[r][c] = m(c, r);  // OpenVDB multiplies row vectors: world = index * m
            mWorldToIndex[r][c] = inv(c, r);
        }
        mIndexToWorld[r][3] = m(3, r);
        mWorldToIndex[r][3] = inv(3, r);
    }
    mVoxelSize = mImpl->density->voxelSize()[0];
    if (mImpl->velocity) readVelocity(request.halfShutterSeconds);

    openvdb::BoolGrid::Ptr topo = openvdb::BoolGrid::create(false);
    topo->setTransform(xform.copy());
    topo->tree().topologyUnion(mImpl->density->tree());
    if (mImpl->flame) topo->tree().topologyUnion(mImpl->flame->tree());
    if (mImpl->temperature && request.temperatureTopology) topo->tree().topologyUnion(mImpl->temperature->tree());
    mImpl->activeBox = topo->evalActiveVoxelBoundingBox();
    if (!topo->empty()) {
        openvdb::tools::dilateActiveValues(topo->tree(), mDilation, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::EXPAND_TILES);
        topo->tree().voxelizeActiveTiles();
        mImpl->intersector = std::make_unique<Intersector>(*topo);
    }
    mImpl->topology = topo;
}

bool VolumeGrid::empty() const { return !mImpl->intersector; }

bool VolumeGrid::hasVelocity() const { return mImpl->velocity != nullptr; }

void VolumeGrid::readVelocity(double halfShutterSeconds)
{
    // Onto the density grid's voxels, turned into the solver's Y-up world (a Z-up cache's vectors
    // are turned too, solver/io/vdb_up_axis.h) and then into voxels per second.
    openvdb::Vec3SGrid::Ptr& vel = mImpl->velocity;
    const openvdb::Metadata::ConstPtr up = (*vel)["up_axis"];
    const bool zUp = up && up->str() == "z";
    if (vel->transform() != mImpl->density->transform()) {
        openvdb::Vec3SGrid::Ptr out = openvdb::Vec3SGrid::create(vel->background());
        out->setTransform(mImpl->density->transform().copy());
        openvdb::tools::resampleToMatch<openvdb::tools::BoxSampler>(*vel, *out);
        vel = out;
    }
    float fastest = 0.f;
    for (auto it = vel->tree().beginValueOn(); it; ++it) {
        const openvdb::Vec3s w = *it;
        const Vec3 world = zUp ? Vec3(w[0], w[2], -w[1]) : Vec3(w[0], w[1], w[2]);
        const Vec3 index = worldToIndexDirection(world);
        it.setValue(openvdb::Vec3s(index.x, index.y, index.z));
        fastest = std::max(fastest, length(index));
    }
    // Every voxel's lookups reach |v| x half the shutter away; beyond 16 voxels the blur is cut
    // short at the blocks' edge (docs/render.md).
    mDilation = 1 + std::min(kMaxBlurVoxels, int(std::ceil(double(fastest) * halfShutterSeconds)));
}

Vec3 VolumeGrid::indexToWorld(const Vec3& p) const
{
    Vec3 out;
    for (int r = 0; r < 3; ++r)
        out[r] = float(mIndexToWorld[r][0] * p.x + mIndexToWorld[r][1] * p.y + mIndexToWorld[r][2] * p.z +
                       mIndexToWorld[r][3]);
    return out;
}

Vec3 VolumeGrid::worldToIndex(const Vec3& p) const
{
    Vec3 out;
    for (int r = 0; r < 3; ++r)
        out[r] = float(mWorldToIndex[r][0] * p.x + mWorldToIndex[r][1] * p.y + mWorldToIndex[r][2] * p.z +
                       mWorldToIndex[r][3]);
    return out;
}

Vec3 VolumeGrid::worldToIndexDirection(const Vec3& d) const
{
    Vec3 out;
    for (int r = 0; r < 3; ++r)
        out[r] = float(mWorldToIndex[r][0] * d.x + mWorldToIndex[r][1] * d.y + mWorldToIndex[r][2] * d.z);
    return out;
}

Vec3 VolumeGrid::indexToWorldDirection(const Vec3& d) const
{
    Vec3 out;
    for (int r = 0; r < 3; ++r)
        out[r] = float(mIndexToWorld[r][0] * d.x + mIndexToWorld[r][1] * d.y + mIndexToWorld[r][2] * d.z);
    return out;
}

bool VolumeGrid::worldBounds(Vec3* lo, Vec3* hi) const
{
    if (empty()) return false;
    const openvdb::CoordBBox& b = mImpl->activeBox;
    const float inf = std::numeric_limits<float>::infinity();
    *lo = Vec3(inf, inf, inf);
    *hi = Vec3(-inf, -inf, -inf);
    for (int n = 0; n < 8; ++n) {
        // Voxel cells reach half a voxel beyond the extreme centres.
        const Vec3 corner((n & 1 ? b.max().x() + 0.5f : b.min().x() - 0.5f),
                          (n & 2 ? b.max().y() + 0.5f : b.min().y() - 0.5f),
                          (n & 4 ? b.max().z() + 0.5f : b.min().z() - 0.5f));
        const Vec3 w = indexToWorld(corner);
        *lo = cmin(*lo, w);
        *hi = cmax(*hi, w);
    }
    return true;
}

VoxelBlocks VolumeGrid::buildBlocks(int channels, const std::vector<float>& outside, const FillFunction& fill) const
{
    VoxelBlocks blocks;
    blocks.channels = channels;
    blocks.outside = outside;
    blocks.outside.resize(size_t(channels), 0.f);
    if (empty()) return blocks;

    const openvdb::BoolTree& tree = mImpl->topology->tree();
    std::array<int, 3> lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                          std::numeric_limits<int>::max()};
    std::array<int, 3> hi{std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
                          std::numeric_limits<int>::min()};
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
        const openvdb::Coord o = leaf->origin();
        blocks.origins.push_back({o.x(), o.y(), o.z()});
        for (int a = 0; a < 3; ++a) {
            lo[size_t(a)] = std::min(lo[size_t(a)], o[a] >> VoxelBlocks::kLog2Dim);
            hi[size_t(a)] = std::max(hi[size_t(a)], o[a] >> VoxelBlocks::kLog2Dim);
        }
    }
    // Sorted by (z, y, x) so that the pool's order, and so every result, is independent of OpenVDB's
    // traversal order.
    std::sort(blocks.origins.begin(), blocks.origins.end(), [](const auto& a, const auto& b) {
        return std::make_tuple(a[2], a[1], a[0]) < std::make_tuple(b[2], b[1], b[0]);
    });
    for (int a = 0; a < 3; ++a) {
        blocks.blockMin[size_t(a)] = lo[size_t(a)];
        blocks.blockDims[size_t(a)] = hi[size_t(a)] - lo[size_t(a)] + 1;
    }
    const size_t tableSize = size_t(blocks.blockDims[0]) * size_t(blocks.blockDims[1]) * size_t(blocks.blockDims[2]);
    blocks.table.assign(tableSize, -1);
    for (int b = 0; b < blocks.blockCount(); ++b) {
        const auto& o = blocks.origins[size_t(b)];
        const size_t bx = size_t((o[0] >> 3) - lo[0]), by = size_t((o[1] >> 3) - lo[1]),
                     bz = size_t((o[2] >> 3) - lo[2]);
        blocks.table[bx + size_t(blocks.blockDims[0]) * (by + size_t(blocks.blockDims[1]) * bz)] = b;
    }
    blocks.pool.assign(size_t(blocks.blockCount()) * VoxelBlocks::kVoxels * size_t(channels), 0.f);

    const Impl& impl = *mImpl;
    parallelFor(blocks.blockCount(), [&](int b) {
        // Accessors cache nodes and are not thread-safe: one set per block.
        using Acc = openvdb::FloatGrid::ConstAccessor;
        Acc density = impl.density->getConstAccessor();
        std::unique_ptr<Acc> temperature, flame;
        if (impl.temperature) temperature = std::make_unique<Acc>(impl.temperature->getConstAccessor());
        if (impl.flame) flame = std::make_unique<Acc>(impl.flame->getConstAccessor());
        std::unique_ptr<openvdb::Vec3SGrid::ConstAccessor> velocity;
        if (impl.velocity)
            velocity = std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(impl.velocity->getConstAccessor());
        const float bgT = impl.temperature ? impl.temperature->background() : 0.f;
        const float bgD = impl.density->background(), bgF = impl.flame ? impl.flame->background() : 0.f;
        const auto& o = blocks.origins[size_t(b)];
        float* out = blocks.blockData(b);
        for (int k = 0; k < 8; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    const openvdb::Coord c(o[0] + i, o[1] + j, o[2] + k);
                    // Inactive voxels read the background, whatever a leaf stores there.
                    RoleValues v;
                    if (!density.probeValue(c, v.density)) v.density = bgD;
                    if (temperature && !temperature->probeValue(c, v.temperature)) v.temperature = bgT;
                    if (flame && !flame->probeValue(c, v.flame)) v.flame = bgF;
                    openvdb::Vec3s w;
                    if (velocity && velocity->probeValue(c, w)) v.velocity = Vec3(w[0], w[1], w[2]);
                    fill(v, out + size_t(VoxelBlocks::voxelOffset(i, j, k)) * size_t(channels));
                }
    });
    return blocks;
}

}  // namespace stoke
