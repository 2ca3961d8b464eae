// The collider part of `stoke bench`: per substep, posing a skinned character (its clip and the
// skinning of every vertex, twice: the substep's start and end), turning it into the narrow-band
// distance field, and voxelising it into solid cells and solid face velocities on an n^3 grid.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace stoke {

// The glTF character at `meshPath` (clip `clip`) fills most of the height of a 1.2 m cube of
// `res`^3 cells; median of `steps` substeps after one warm-up. Throws SceneError for a bad file.
nlohmann::ordered_json colliderRun(const std::string& meshPath, const std::string& clip, int res, int steps);

}  // namespace stoke
