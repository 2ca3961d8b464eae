// Reading a cache in the solver's Y-up world whichever way it was written (output.up_axis,
// solver/core/up_axis.h): a grid stoke wrote Z-up carries the metadata "up_axis" "z", and its
// index-to-world matrix is turned back by fromZUp; any other grid (Y-up, or without the key, as
// Blender's and Houdini's own caches) is read as it is. Includes OpenVDB: for .cpp files only.
#pragma once

#include <openvdb/openvdb.h>

namespace stoke {

// OpenVDB's row-vector convention: world = index * M.
inline openvdb::Mat4d solverIndexToWorld(const openvdb::GridBase& grid)
{
    openvdb::Mat4d m = grid.transform().baseMap()->getAffineMap()->getMat4();
    const openvdb::Metadata::ConstPtr up = grid["up_axis"];
    if (up && up->str() == "z") m = m * openvdb::Mat4d(1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1);
    return m;
}

}  // namespace stoke
