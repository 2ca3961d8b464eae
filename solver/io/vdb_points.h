// Private to stoke_io: points sets of a frame as OpenVDB PointDataGrids (OpenVDB 10 points API,
// Museth 2013; the layout Houdini and Blender read: a "P" position attribute stored per voxel
// relative to the voxel centre, plus typed attribute arrays). Only vdb_cache.cpp includes this.
#pragma once

#include <string>

#include <openvdb/openvdb.h>

#include "solver/io/frame_fields.h"

namespace stoke {

// Throws IoError naming `path` for points that cannot be written: an empty name or one shared
// with another grid, missing arrays, a non-finite position, an attribute named "P" or twice, a uint
// attribute value above 2^31 - 1 (written as int32).
void checkPointsFields(const std::string& path, const FrameFields& fields);

// The PointDataGrid of one points set on `xform` (positions are world meters), named after it.
// An empty set gives a valid grid with no leaves, so every frame lists the same grids. zUp: the
// positions and vector attributes turned Z-up first (xform is then the Z-up one).
openvdb::GridBase::Ptr buildPointDataGrid(const PointsField& points, const openvdb::math::Transform& xform,
                                          bool zUp = false);

}  // namespace stoke
