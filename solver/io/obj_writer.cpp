#include "solver/io/obj_writer.h"

#include <cstdio>
#include <memory>

#include "solver/core/errors.h"
#include "solver/io/atomic_file.h"

namespace stoke {

void writeObjFile(const std::string& path, const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                  const std::string& comment)
{
    writeFileAtomically(path, [&](const std::string& tmp) {
        std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(tmp.c_str(), "w"), &std::fclose);
        if (!f) throw IoError(path + ": cannot create the mesh file");
        FILE* out = f.get();
        if (!comment.empty()) std::fprintf(out, "# %s\n", comment.c_str());
        // %.9g keeps every float bit; meshes are in meters.
        for (const Vec3d& p : mesh.positions) std::fprintf(out, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
        const bool withNormals = normals.size() == mesh.positions.size() && !normals.empty();
        if (withNormals)
            for (const Vec3& n : normals) std::fprintf(out, "vn %.6g %.6g %.6g\n", n.x, n.y, n.z);
        for (const auto& t : mesh.triangles) {
            if (withNormals)
                std::fprintf(out, "f %u//%u %u//%u %u//%u\n", t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1, t[2] + 1,
                             t[2] + 1);
            else
                std::fprintf(out, "f %u %u %u\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        if (std::ferror(out) || std::fflush(out) != 0) throw IoError(path + ": write failed (disk full?)");
    });
}

}  // namespace stoke
