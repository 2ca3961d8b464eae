// The scene's output block: which grids and meshes a run writes, where, and the VDB precision and
// compression vdb_cache.h writes them with.
#pragma once

#include <string>
#include <vector>

namespace stoke {

enum class Compression { Blosc, Zip, None };

struct OutputSettings {
    std::string dir;                      // default: out/<scene name>, relative to the working dir
    std::vector<std::string> fields;      // grids to cache; empty: all the scene produces
    bool half = false;                    // store scalar grids as half float
    Compression compression = Compression::Blosc;
    bool colliderMeshes = false;          // write each mesh collider's posed surface per frame (DIR/mesh/)
    bool liquidMesh = true;               // a liquid scene: its surface meshed per frame (DIR/mesh/)
    bool zUp = false;                     // output.up_axis "z": the caches Z-up (solver/core/up_axis.h)
};

}  // namespace stoke
