#include "solver/io/obj_writer.h"

#include <algorithm>
#include <cstdio>
#include <ostream>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"
#include "solver/io/file_writer.h"

namespace stoke {

void writeObjFile(const std::string& path, const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                  const std::string& comment)
{
    writeFileAtomically(path, [&](const std::string& tmp) {
        FileWriter file(tmp);
        std::ostream& out = file.stream();
        char line[160];
        auto put = [&](int n) { out.write(line, std::min<std::streamsize>(n, sizeof line - 1)); };
        if (!comment.empty()) out << "# " << comment << "\n";
        // %.9g keeps every float bit; meshes are in meters.
        for (const Vec3d& p : mesh.positions)
            put(std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x, p.y, p.z));
        const bool withNormals = normals.size() == mesh.positions.size() && !normals.empty();
        if (withNormals)
            for (const Vec3& n : normals) put(std::snprintf(line, sizeof line, "vn %.6g %.6g %.6g\n", n.x, n.y, n.z));
        for (const auto& t : mesh.triangles) {
            if (withNormals)
                put(std::snprintf(line, sizeof line, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1,
                                  t[1] + 1, t[2] + 1, t[2] + 1));
            else
                put(std::snprintf(line, sizeof line, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1));
        }
        file.close();
    });
}

}  // namespace stoke
