// OpenVDB caches: one file per frame, DIR/cache/<scene>.0001.vdb, written to a temporary name and
// renamed so that a killed run never leaves a half file. OpenVDB headers stay in vdb_cache.cpp.
#pragma once

#include <string>
#include <vector>

#include "solver/io/frame_fields.h"
#include "solver/io/output_settings.h"

namespace stoke {

// The frame number zero-padded to 4 digits, as every per-frame file name has it: "0001".
std::string frameDigits(int frame);
// DIR/cache/<sceneName>.<frame padded to 4>.vdb
std::string cacheFramePath(const std::string& outDir, const std::string& sceneName, int frame);
// DIR/mesh/<stem>.<frame padded to 4>.obj (a liquid's surface, a collider's posed mesh).
std::string meshFramePath(const std::string& outDir, const std::string& stem, int frame);

// Writes the frame atomically (temporary file, then rename). Scalars are fog volumes (or half
// floats when `half`), vectors are Vec3s grids; the transform places voxel centres at the cell
// centres of fields.grid. Throws IoError naming the file on failure (a full disk included).
void writeFrameVdb(const std::string& path, const FrameFields& fields, bool half,
                   Compression compression);

// For tests and tools: a grid read back from a VDB file into a dense array over `grid`.
struct VdbGridInfo {
    std::string name;
    std::string valueType;   // "float", "vec3s", ...
    std::string gridClass;   // "fog volume", ...
    double voxelSize = 0.0;  // m
    Vec3 indexToWorldOrigin; // world position of voxel (0,0,0)'s centre
    size_t activeVoxels = 0;
};
std::vector<VdbGridInfo> listVdbGrids(const std::string& path);
// Reads a float grid into a dense cell-centred array over `grid` (inactive voxels read background).
Array3f readVdbFloatGrid(const std::string& path, const std::string& gridName, const GridSpec& grid);
// File-level metadata as strings.
std::map<std::string, std::string> readVdbMetadata(const std::string& path);

}  // namespace stoke
