// What kind of mesh file a path names, from its extension (case-insensitive): the one rule the
// scene loader, the colliders, `stoke info` and the glTF reader share.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>

namespace stoke {

enum class MeshFileKind { Obj, Gltf, Glb, Unknown };

inline MeshFileKind meshFileKind(const std::string& path)
{
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return MeshFileKind::Unknown;
    std::string ext = path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".obj") return MeshFileKind::Obj;
    if (ext == ".gltf") return MeshFileKind::Gltf;
    if (ext == ".glb") return MeshFileKind::Glb;
    return MeshFileKind::Unknown;
}

}  // namespace stoke
