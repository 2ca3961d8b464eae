#include "solver/anim/obj_mesh.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "solver/core/errors.h"

namespace stoke {

TriangleMesh readObjMesh(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw SceneError(path + ": cannot open the mesh file (" + std::strerror(errno) + ")");
    TriangleMesh mesh;
    std::string line;
    for (size_t lineNo = 1; std::getline(in, line); ++lineNo) {
        auto bad = [&](const std::string& what) {
            throw SceneError(path + ":" + std::to_string(lineNo) + ": " + what);
        };
        std::istringstream ls(line);
        std::string tag;
        if (!(ls >> tag) || tag[0] == '#') continue;
        if (tag == "v") {
            Vec3d p;
            if (!(ls >> p.x >> p.y >> p.z) || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                bad("expected a vertex \"v x y z\" with three finite numbers");
            mesh.positions.push_back(p);
        } else if (tag == "f") {
            std::vector<uint32_t> face;
            std::string item;
            while (ls >> item) {
                // "i", "i/t", "i//n" or "i/t/n": only the position index matters.
                char* end = nullptr;
                const long i = std::strtol(item.c_str(), &end, 10);
                if (end == item.c_str() || (*end != '\0' && *end != '/'))
                    bad("expected a vertex index, got \"" + item + "\"");
                const long n = long(mesh.positions.size());
                const long at = i > 0 ? i - 1 : n + i;
                if (i == 0 || at < 0 || at >= n)
                    bad("vertex index " + std::to_string(i) + " is out of range (" + std::to_string(n) +
                        " vertices so far)");
                face.push_back(uint32_t(at));
            }
            if (face.size() < 3) bad("a face needs at least 3 vertices");
            for (size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.push_back({face[0], face[k], face[k + 1]});
        }
    }
    if (in.bad()) throw SceneError(path + ": read error");
    if (mesh.triangles.empty()) throw SceneError(path + ": the mesh has no faces");
    return mesh;
}

}  // namespace stoke
