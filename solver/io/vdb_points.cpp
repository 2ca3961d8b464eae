// Points sets as OpenVDB PointDataGrids (OpenVDB 10, points/PointConversion.h): a PointIndexGrid
// buckets the points by voxel of the frame's transform, the PointDataGrid copies its topology and
// stores "P" per voxel relative to the voxel centre (full float, NullCodec), then each attribute is
// appended and filled in the index grid's order. Attributes keep full precision: `v` as Vec3f,
// floats as float, uints as int32 (Houdini's id type).
#include "solver/io/vdb_points.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <sstream>

#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/tools/PointIndexGrid.h>

#include "solver/core/errors.h"
#include "solver/core/up_axis.h"

namespace stoke {

namespace {

// The position list PointPartitioner and createPointDataGrid read; double, so that the world to
// index conversion adds no rounding of its own.
class PositionList {
public:
    using PosType = openvdb::Vec3R;
    using value_type = openvdb::Vec3R;

    PositionList(const PointsField& p, bool zUp) : mP(p), mZUp(zUp) { }
    size_t size() const { return mP.count; }
    void getPos(size_t n, PosType& xyz) const
    {
        // The quarter turn of toZUp, in double.
        xyz = mZUp ? PosType(double(mP.px[n]), -double(mP.pz[n]), double(mP.py[n]))
                   : PosType(double(mP.px[n]), double(mP.py[n]), double(mP.pz[n]));
    }

private:
    const PointsField& mP;
    bool mZUp;
};

// Attribute lists in populateAttribute's shape: get(value, n) and get(value, n, component).
class Vec3List {
public:
    using value_type = openvdb::Vec3f;
    Vec3List(const std::array<const float*, 3>& c, bool zUp) : mC(c), mZUp(zUp) { }
    void get(value_type& v, size_t n) const
    {
        const Vec3 a(mC[0][n], mC[1][n], mC[2][n]), b = mZUp ? toZUp(a) : a;
        v = value_type(b.x, b.y, b.z);
    }
    void get(value_type& v, size_t n, openvdb::Index) const { get(v, n); }

private:
    std::array<const float*, 3> mC;
    bool mZUp;
};

class FloatList {
public:
    using value_type = float;
    explicit FloatList(const float* d) : mD(d) { }
    void get(value_type& v, size_t n) const { v = mD[n]; }
    void get(value_type& v, size_t n, openvdb::Index) const { v = mD[n]; }

private:
    const float* mD;
};

class Int32List {
public:
    using value_type = int32_t;
    explicit Int32List(const uint32_t* d) : mD(d) { }
    void get(value_type& v, size_t n) const { v = int32_t(mD[n]); }  // checked below 2^31
    void get(value_type& v, size_t n, openvdb::Index) const { get(v, n); }

private:
    const uint32_t* mD;
};

}  // namespace

void checkPointsFields(const std::string& path, const FrameFields& fields)
{
    std::set<std::string> gridNames;
    for (const ScalarField& f : fields.scalars) gridNames.insert(f.name);
    for (const VectorField& f : fields.vectors) gridNames.insert(f.name);
    for (const PointsField& p : fields.points) {
        if (p.name.empty()) throw IoError(path + ": a points set has an empty grid name.");
        if (!gridNames.insert(p.name).second) {
            throw IoError(path + ": two grids are both named '" + p.name + "'.");
        }
        const std::string what = path + ": points '" + p.name + "'";
        if (p.count == 0) continue;
        if (p.px == nullptr || p.py == nullptr || p.pz == nullptr) {
            throw IoError(what + " has no positions.");
        }
        std::set<std::string> attributes = {"P"};
        auto checkAttribute = [&](const std::string& name, bool hasData) {
            if (name.empty()) throw IoError(what + " has an attribute with an empty name.");
            if (!attributes.insert(name).second) {
                throw IoError(what + " has two attributes named '" + name +
                              "' (\"P\" is the position).");
            }
            if (!hasData) throw IoError(what + ": attribute '" + name + "' has no data.");
        };
        for (const auto& a : p.vec3Attributes) {
            checkAttribute(a.first, a.second[0] && a.second[1] && a.second[2]);
        }
        for (const auto& a : p.floatAttributes) checkAttribute(a.first, a.second != nullptr);
        for (const auto& a : p.uintAttributes) {
            checkAttribute(a.first, a.second != nullptr);
            for (size_t n = 0; n < p.count; ++n) {
                if (a.second[n] > uint32_t(std::numeric_limits<int32_t>::max())) {
                    std::ostringstream msg;
                    msg << what << ": attribute '" << a.first << "' of point " << n << " is "
                        << a.second[n] << ", above the int32 range it is written in.";
                    throw IoError(msg.str());
                }
            }
        }
        for (size_t n = 0; n < p.count; ++n) {
            if (!std::isfinite(p.px[n]) || !std::isfinite(p.py[n]) || !std::isfinite(p.pz[n])) {
                std::ostringstream msg;
                msg << what << ": point " << n << " has a non-finite position (" << p.px[n]
                    << ", " << p.py[n] << ", " << p.pz[n] << ").";
                throw IoError(msg.str());
            }
        }
    }
}

openvdb::GridBase::Ptr buildPointDataGrid(const PointsField& points, const openvdb::math::Transform& xform,
                                          bool zUp)
{
    using openvdb::points::NullCodec;
    using openvdb::points::PointDataGrid;
    const PositionList positions(points, zUp);
    const openvdb::tools::PointIndexGrid::Ptr index =
        openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positions, xform);
    PointDataGrid::Ptr grid =
        openvdb::points::createPointDataGrid<NullCodec, PointDataGrid>(*index, positions, xform);
    grid->setName(points.name);

    // Attributes exist per leaf: an empty set has no leaves and keeps only its name.
    if (points.count > 0) {
        openvdb::points::PointDataTree& tree = grid->tree();
        const openvdb::tools::PointIndexTree& indexTree = index->tree();
        for (const auto& a : points.vec3Attributes) {
            openvdb::points::appendAttribute<openvdb::Vec3f>(tree, a.first);
            openvdb::points::populateAttribute(tree, indexTree, a.first, Vec3List(a.second, zUp));
        }
        for (const auto& a : points.floatAttributes) {
            openvdb::points::appendAttribute<float>(tree, a.first);
            openvdb::points::populateAttribute(tree, indexTree, a.first, FloatList(a.second));
        }
        for (const auto& a : points.uintAttributes) {
            openvdb::points::appendAttribute<int32_t>(tree, a.first);
            openvdb::points::populateAttribute(tree, indexTree, a.first, Int32List(a.second));
        }
    }
    return grid;
}

}  // namespace stoke
